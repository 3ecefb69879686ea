"""NaN/inf in the physics ends the trial as `crashed` with a reason, never an exception or a silent reset."""

import math

from tagland.config.scenario import ScenarioConfig
from tagland.sim import world as world_mod
from tagland.sim.runner import simulate

BAD_T = 2.0


def test_a_nan_force_ends_the_flight_as_crashed_with_the_reason(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warning to ./MUJOCO_LOG.TXT
    real = world_mod.SimWorld._rotor_wrench

    def poisoned(self):
        w = real(self)
        return w if self.time < BAD_T else tuple(math.nan for _ in w)

    monkeypatch.setattr(world_mod.SimWorld, "_rotor_wrench", poisoned)
    s = simulate(ScenarioConfig(max_duration=6.0, seed=1), None, video=False)
    assert s["outcome"] == "crashed"
    assert "diverged" in s["outcome_reason"]
    assert BAD_T <= s["sim_time_s"] < BAD_T + 0.1  # ended at once, not reset to home and flown on


def test_a_healthy_flight_never_diverges():
    w = world_mod.SimWorld(ScenarioConfig())
    w.advance(0.5)
    assert w.diverged is None and w.truth().diverged is None
