"""The whole loop: renderer -> tracking detector -> observation -> Pilot -> FlightController -> MuJoCo.

Shortened flights (search altitude 4 m instead of 8) so the suite stays quick; the full
scenario is `tagland sim` itself.
"""

import json

import av
import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.sim.runner import simulate

pytestmark = pytest.mark.slow

_VOLATILE = {"wall_time_s", "real_time_factor", "cpu_time_s", "files"}


def _stable(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in _VOLATILE}


def test_short_closed_loop_lands_on_the_moving_deck():
    s = simulate(ScenarioConfig(start_altitude=4.0, max_duration=40.0, seed=3), None, video=False)
    assert s["outcome"] == "landed", s["outcome_reason"]
    assert s["landed_on_deck"] is True and s["touchdown_on_deck"] is True
    assert s["touchdown_offset_m"] < 0.5
    assert 0 < s["time_to_land_s"] < 30 and s["first_detection_s"] is not None
    assert s["max_tilt_deg"] <= 45.0


def test_a_rover_too_fast_to_follow_is_missed_or_aborted_not_a_crash():
    s = simulate(ScenarioConfig(start_altitude=4.0, rover_speed=5.0, max_duration=30.0), None, video=False)
    assert s["outcome"] in ("missed", "aborted"), s["outcome_reason"]
    assert s["landed_on_deck"] is False
    assert s["first_detection_s"] is not None  # it did see the board, it just could not keep it


def test_same_seed_same_summary_with_or_without_video(tmp_path, monkeypatch):
    sc = ScenarioConfig(max_duration=9.0, seed=5, image_noise=3.0, gust=0.5, wind=1.0)
    monkeypatch.chdir(tmp_path)
    a = simulate(sc, None, video=False)
    assert not list(tmp_path.iterdir())  # out_dir=None writes nothing
    b = simulate(sc, tmp_path / "run", video=True)
    assert _stable(a) == _stable(b)
    c = simulate(sc.model_copy(update={"seed": 6}), None, video=False)
    assert _stable(c) != _stable(a)
    out = tmp_path / "run"
    names = sorted(p.name for p in out.iterdir())
    assert names == ["fig10_height.png", "fig11_attitude.png", "fig9_plan.png", "flight.mcap", "onboard.mp4", "summary.json",
                     "telemetry.csv"]
    assert json.loads((out / "summary.json").read_text())["seed"] == 5
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp dir left
    with av.open(str(out / "onboard.mp4")) as f:
        v = f.streams.video[0]
        assert v.codec_context.name == "h264" and v.codec_context.pix_fmt == "yuv420p"
        assert (v.width, v.height) == (640, 480)
        n = sum(1 for _ in f.decode(v))
    assert abs(n - 30 * a["sim_time_s"]) <= 2
    rows = (out / "telemetry.csv").read_text().splitlines()
    assert rows[0].startswith("t,n,e,d,") and len(rows) > 9 * 50 * 0.9
