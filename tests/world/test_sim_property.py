"""Property: the whole simulator takes any scenario within the documented bounds, faults included,
without an exception, with finite state and an honest outcome (short flights, bounded examples)."""

import csv
import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, reject, settings
from hypothesis import strategies as st

from tagland.config.scenario import ScenarioConfig
from tagland.errors import UserError
from tagland.sim.runner import simulate

pytestmark = pytest.mark.slow

OUTCOMES = {"landed", "missed", "aborted", "crashed", "timeout"}
_TRACK = Path(tempfile.mkdtemp(prefix="tagland-prop-")) / "track.csv"
_TRACK.write_text("t,north,east\n0,6,0\n4,6,3\n8,9,6\n30,9,20\n")


@st.composite
def scenarios(draw):
    dur = draw(st.floats(3.0, 7.0))
    kinds = st.sampled_from(["camera_freeze", "camera_blackout", "link_loss", "gps_glitch", "pilot_stall"])

    @st.composite
    def fault(d):
        at = d(st.floats(0.0, dur - 0.2))
        f = {"kind": d(kinds), "at_s": at, "duration_s": d(st.floats(0.05, dur - at))}
        if f["kind"] == "gps_glitch":
            f["magnitude_m"] = d(st.floats(0.1, 50.0))
            f["direction_deg"] = d(st.floats(-360, 360))
        return f

    path = draw(st.sampled_from(["circle", "line", "figure8", "random", "waypoints"]))
    keys = dict(
        rover_path=path, rover_speed=draw(st.floats(0.0, 10.0)), rover_radius=draw(st.floats(3.0, 30.0)),
        rover_phase_deg=draw(st.floats(-180, 180)), rover_max_accel=draw(st.one_of(st.none(), st.floats(0.1, 20.0))),
        rover_speed_min=0.0, rover_max_turn_rate=draw(st.floats(1.0, 360.0)),
        deck_heave_m=draw(st.floats(0.0, 1.0)), deck_roll_deg=draw(st.floats(0.0, 20.0)),
        deck_pitch_deg=draw(st.floats(0.0, 20.0)), deck_period_s=draw(st.floats(1.0, 60.0)),
        start_altitude=draw(st.floats(1.0, 4.0)), wind=draw(st.floats(0.0, 8.0)), gust=draw(st.floats(0.0, 3.0)),
        image_noise=draw(st.floats(0.0, 20.0)), latency=draw(st.floats(0.0, 0.5)),
        latency_jitter=draw(st.floats(0.0, 0.2)), dropout=draw(st.floats(0.0, 0.9)),
        dropout_burst_s=draw(st.floats(0.0, 3.0)), decoy_tags=draw(st.integers(0, 6)),
        controller=draw(st.sampled_from(["paper", "tagland", "pursuit", "deck"])), seed=draw(st.integers(0, 2**31)),
        max_duration=dur, faults=draw(st.lists(fault(), max_size=4)),
        target_hint=draw(st.one_of(st.none(), st.fixed_dictionaries(dict(
            rate_hz=st.floats(0.1, 50.0), sigma_m=st.floats(0.0, 50.0), sigma_m_s=st.floats(0.0, 10.0),
            latency_s=st.floats(0.0, 5.0), error_tau_s=st.floats(0.1, 3600.0))))),
    )
    if path == "waypoints":
        keys["rover_waypoints"] = str(_TRACK)
    if path == "random":
        keys["rover_radius"] = max(keys["rover_radius"], 5.0)
    return ScenarioConfig(**keys)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sc=scenarios())
@example(sc=ScenarioConfig(  # found by this test: a camera frozen from t = 0 through the take-off repeated a
    # frame whose pose had been forgotten 64 frames later, before the pilot's first look (KeyError)
    rover_radius=3.0, rover_speed=0.0, start_altitude=2.77, controller="paper", max_duration=4.18,
    faults=[{"kind": "camera_freeze", "at_s": 0.0, "duration_s": 3.04}]))
def test_any_scenario_flies_without_exception_with_finite_state(sc, tmp_path_factory):
    out = tmp_path_factory.mktemp("prop") / "run"
    try:
        s = simulate(sc, out, video=False)
    except UserError as exc:  # the one cross-field refusal: a deck on the take-off point during the take-off
        assert "take-off point" in str(exc) or "rover starts" in str(exc), exc
        assert not out.exists()
        reject()
    assert s["outcome"] in OUTCOMES
    assert math.isfinite(s["max_tilt_deg"]) and s["sim_time_s"] <= sc.max_duration + 0.01
    for f, spec in zip(s["faults"], sc.faults):
        assert f["fired"] == (spec.at_s <= s["sim_time_s"])
    with open(out / "telemetry.csv") as fh:
        for row in csv.DictReader(fh):
            for key in ("n", "e", "d", "vn", "ve", "vd", "roll_deg", "pitch_deg", "rover_n", "rover_e", "deck_down"):
                assert math.isfinite(float(row[key])), (key, row)
