"""`tagland bench sim`: the stage clock's exclusive attribution, and the command's report."""

import json
import time

import pytest

from tagland.cli.main import main
from tagland.sim.stage_clock import StageClock


class _Work:
    def outer(self):
        _spin(0.02)
        return self.inner() + 1

    def inner(self):
        _spin(0.03)
        return 1


def _spin(s):
    t0 = time.thread_time()
    while time.thread_time() - t0 < s:
        pass


def test_nested_calls_count_for_their_own_stage_only():
    clock = StageClock()
    original = _Work.__dict__["outer"]
    targets = {f"{__name__}:_Work.outer": "outer", f"{__name__}:_Work.inner": "inner", f"{__name__}:_Work.absent": "x",
               "tagland.no_such_module:f": "y"}
    with clock.patched(targets):
        assert _Work().outer() == 2
    assert clock.calls == {"outer": 1, "inner": 1}  # a target that does not exist is skipped, and listed
    assert clock.unmatched == [f"{__name__}:_Work.absent", "tagland.no_such_module:f"]
    assert 0.02 <= clock.seconds["outer"] < 0.03 and 0.03 <= clock.seconds["inner"] < 0.04
    assert clock.total_s >= 0.05
    assert _Work.__dict__["outer"] is original  # unpatched after the block


@pytest.mark.slow  # two short flights with start-up and figures: ~10 s
def test_bench_sim_reports_every_stage_for_both_runs(capsys):
    assert main(["bench", "sim", "--seconds", "1", "--controller", "tagland", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["controller"] == "tagland"
    no_video, video = out["runs"]
    assert (no_video["video"], video["video"]) == (False, True)
    for run in out["runs"]:
        assert run["unmatched"] == []  # every stage's functions still exist under these names
        assert set(run["stages_ms_per_sim_s"]) == {"physics", "flight_controller", "render", "detect", "observe",
                                                  "pilot", "telemetry", "flight_log", "setup", "jit", "video",
                                                  "files", "other"}
        assert run["stages_ms_per_sim_s"]["flight_log"] > 0 and run["stages_ms_per_sim_s"]["setup"] > 0
        assert run["sim_time_s"] == 1.0 and run["stages_ms_per_sim_s"]["physics"] > 0
        assert sum(run["stages_ms_per_sim_s"].values()) <= run["cpu_ms_per_sim_s"] + 0.1
    assert no_video["stages_ms_per_sim_s"]["video"] == 0 and video["stages_ms_per_sim_s"]["video"] > 0
    assert video["calls"]["render"] > no_video["calls"]["render"]  # every video frame is rendered


def test_bench_sim_refuses_an_unknown_pilot_in_one_line(capsys):
    assert main(["bench", "sim", "--controller", "nope", "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1 and "unknown pilot preset 'nope'" in captured.err
