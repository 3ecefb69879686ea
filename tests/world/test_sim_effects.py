"""Each world effect is visible in telemetry.csv of a real (short) simulated flight; same seed, same summary."""

import csv
import math

import numpy as np
import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.sim.runner import simulate

pytestmark = pytest.mark.slow  # closed-loop flights (~2-4 s of CPU each)

_VOLATILE = ("wall_time_s", "real_time_factor", "cpu_time_s", "files")


def _rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def _col(rows, name):
    return np.array([float(r[name]) if r[name] != "" else np.nan for r in rows])


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    out = tmp_path_factory.mktemp("fx") / "run"
    sc = ScenarioConfig(
        seed=3, max_duration=14.0, start_altitude=3.0, deck_heave_m=0.3, deck_roll_deg=5.0, deck_pitch_deg=2.0,
        deck_period_s=3.0, latency=0.1, latency_jitter=0.02, dropout=0.2, dropout_burst_s=0.3, decoy_tags=2,
        faults=[{"kind": "camera_freeze", "at_s": 6.0, "duration_s": 1.0},
                {"kind": "gps_glitch", "at_s": 8.0, "duration_s": 2.0, "magnitude_m": 2.0},
                {"kind": "link_loss", "at_s": 10.5, "duration_s": 1.5}])
    summary = simulate(sc, out, video=False)
    return sc, summary, _rows(out / "telemetry.csv")


def test_deck_heaves_and_tilts_by_the_configured_amount(flight):
    sc, s, rows = flight
    # the peaks need the whole 14 s (several periods): a flight that ends early must fail, not skip
    assert s["sim_time_s"] >= sc.max_duration - 0.1, f"the flight ended early ({s['outcome']}): change its seed"
    assert np.nanmax(np.abs(_col(rows, "deck_heave_m"))) == pytest.approx(0.3, rel=0.03)
    assert np.nanmax(np.abs(_col(rows, "deck_roll_deg"))) == pytest.approx(5.0, rel=0.03)
    assert np.nanmax(np.abs(_col(rows, "deck_pitch_deg"))) == pytest.approx(2.0, rel=0.03)
    assert -_col(rows, "deck_down") == pytest.approx(0.4 + _col(rows, "deck_heave_m"), abs=1e-3)


def test_frame_latencies_have_the_configured_spread_and_lost_frames_are_counted(flight):
    sc, s, rows = flight
    k, lat = _col(rows, "frame_k"), _col(rows, "frame_latency_s")
    stamp, cap = _col(rows, "frame_stamp"), _col(rows, "frame_capture_t")
    # a frozen camera's frame carries an older frame's content; a fresh one is captured on the first
    # physics step at or after k / 30 s (Gazebo stamps sensors with the step's time: 4 ms at 250 Hz)
    frozen = np.abs(cap - k / 30.0) > 0.5 / 30.0
    first = np.r_[True, k[1:] != k[:-1]] & ~np.isnan(k) & ~frozen
    assert first.sum() > 200
    assert lat[first].std() == pytest.approx(0.02, rel=0.3) and lat[first].mean() == pytest.approx(0.1, abs=0.01)
    assert np.all(stamp[first] >= cap[first]) and np.all(np.diff(stamp[~np.isnan(stamp)]) >= 0)
    assert s["vision_link"]["frames_lost"] == int(_col(rows, "frames_lost")[-1]) > 0
    assert 0.1 < s["vision_link"]["frames_lost"] / s["vision_link"]["frames_delivered"] < 0.3


def test_faults_fire_at_at_s_for_duration_s_and_the_summary_says_so(flight):
    sc, s, rows = flight
    t = _col(rows, "t")
    for f in sc.faults:
        on = t[np.array([f.kind in r["faults"] for r in rows])]
        assert on.min() == pytest.approx(f.at_s, abs=0.021) and on.max() == pytest.approx(f.end_s, abs=0.021)
    fired = {f["kind"]: f for f in s["faults"]}
    assert all(fired[k]["fired"] for k in ("camera_freeze", "gps_glitch", "link_loss"))
    assert fired["gps_glitch"]["fired_s"] == pytest.approx(8.0, abs=0.003)
    frozen = [r for r in rows if "camera_freeze" in r["faults"] and r["frame_k"]]
    assert len({r["frame_capture_t"] for r in frozen}) <= 2 and len({r["frame_k"] for r in frozen}) > 10
    assert s["vision_link"]["frames_frozen"] == 30
    assert s["outcome"] in ("landed", "missed", "aborted", "crashed", "timeout")
    assert len(s["decoys"]) == 2 and s["decoys"][1]["id"] == 0


def test_a_link_loss_longer_than_com_of_loss_t_makes_the_autopilot_fail_safe(tmp_path):
    # a flight of its own, made to be tracking in OFFBOARD when the link is cut: the rover drives a
    # line under the take-off point, found at ~4.6 s from 6 m (the shared flight above searches in
    # HOLD until the cut, so its check could only skip)
    sc = ScenarioConfig(seed=2, max_duration=10.0, start_altitude=6.0, rover_path="line", rover_radius=6.0,
                        faults=[{"kind": "link_loss", "at_s": 7.0, "duration_s": 1.5}])
    s = simulate(sc, tmp_path / "run", video=False)
    rows = _rows(tmp_path / "run" / "telemetry.csv")
    assert [r["fc_mode"] for r in rows if 6.8 <= float(r["t"]) < 7.0] and all(
        r["fc_mode"] == "offboard" for r in rows if 6.8 <= float(r["t"]) < 7.0)
    events = [(e["t"], e["event"]) for e in s["autopilot_events"]]
    lost = [t for t, e in events if e.startswith("offboard lost")]
    assert lost and 7.0 + 0.8 <= lost[0] <= 7.0 + 1.2, events  # PX4's COM_OF_LOSS_T = 1 s after the last setpoint
    assert any(t == lost[0] and e == "mode offboard -> rtl" for t, e in events), events  # COM_OBL_RC_ACT 0, no RC: NAV_RCL_ACT 2


def test_same_seed_same_summary():
    sc = ScenarioConfig(preset="city", seed=5, max_duration=9.0, start_altitude=2.5, latency_jitter=0.03, dropout=0.1,
                        dropout_burst_s=0.2, deck_roll_deg=3.0, faults=[{"kind": "gps_glitch", "at_s": 4, "duration_s": 1}])
    a, b = (simulate(sc, video=False) for _ in range(2))
    for k in _VOLATILE:
        a.pop(k, None)
        b.pop(k, None)
    assert a == b
    assert math.isfinite(a["max_tilt_deg"])
