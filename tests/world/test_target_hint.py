"""The rover's own position reports (scenario.target_hint): rate, delay, error spread, seed, boundary."""

import math

import numpy as np
import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.config.target_hint import TargetHintConfig
from tagland.errors import UserError
from tagland.sim.rover import RoverPath
from tagland.sim.target_hint import TargetHints

PATH = RoverPath(kind="line", speed=8.0, radius=10.0)


def _reports(cfg, seed=1, t_end=600.0, step=0.1):
    hints = TargetHints(cfg, seed, PATH.state)
    seen = {}
    for i in range(int(t_end / step) + 1):
        t = i * step
        h = hints.latest(t)
        if h is not None:
            assert h.time_s + cfg.latency_s <= t + 1e-9  # never before it arrived
            seen[h.time_s] = h
    return hints, [seen[k] for k in sorted(seen)]


def test_off_by_default_and_the_paper_flies_without_it():
    assert ScenarioConfig().target_hint is None


def test_reports_come_at_the_rate_arrive_after_the_latency_and_err_by_sigma():
    cfg = TargetHintConfig(rate_hz=5.0, sigma_m=1.5, sigma_m_s=0.3, latency_s=0.4, error_tau_s=5.0)
    hints, reps = _reports(cfg)
    times = np.array([h.time_s for h in reps])
    assert np.allclose(np.diff(times), 0.2) or np.diff(times).min() >= 0.2 - 1e-9
    truth = [PATH.state(h.time_s) for h in reps]
    dp = np.array([(h.position_ne[0] - s.north, h.position_ne[1] - s.east) for h, s in zip(reps, truth)])
    dv = np.array([(h.velocity_ne[0] - s.v_north, h.velocity_ne[1] - s.v_east) for h, s in zip(reps, truth)])
    assert dp.std(axis=0) == pytest.approx([1.5, 1.5], rel=0.2)
    assert dv.std(axis=0) == pytest.approx([0.3, 0.3], rel=0.1)
    lag = 1  # the position error wanders: neighbours are correlated as exp(-period / tau)
    r = np.corrcoef(dp[:-lag, 0], dp[lag:, 0])[0, 1]
    assert r == pytest.approx(math.exp(-0.2 / 5.0), abs=0.03)
    assert reps[0].sigma_m == 1.5 and reps[0].sigma_m_s == 0.3
    assert hints.summary()["reports"] == len(reps)


def test_zero_sigma_is_the_truth_and_the_same_seed_the_same_reports():
    cfg = TargetHintConfig(sigma_m=0.0, sigma_m_s=0.0, latency_s=0.0)
    _, reps = _reports(cfg, t_end=5.0)
    for h in reps:
        s = PATH.state(h.time_s)
        assert h.position_ne == (s.north, s.east) and h.velocity_ne == (s.v_north, s.v_east)
    cfg = TargetHintConfig()
    assert _reports(cfg, seed=3, t_end=20.0)[1] == _reports(cfg, seed=3, t_end=20.0, step=0.05)[1]
    assert _reports(cfg, seed=3, t_end=20.0)[1] != _reports(cfg, seed=4, t_end=20.0)[1]


@pytest.mark.parametrize("bad", [{"rate_hz": 0}, {"sigma_m": -1}, {"latency_s": float("nan")}, {"speed": 1}])
def test_bad_hint_keys_are_refused_at_the_boundary(bad):
    with pytest.raises((UserError, ValueError)):
        ScenarioConfig(target_hint=bad)
