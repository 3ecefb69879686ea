"""Vertical speed -> thrust: sign, tilt compensation, limits, slow hover adaptation."""

import math

import pytest

from tagland.config.pilot import ThrustConfig
from tagland.control.thrust import VerticalSpeedController


def test_hover_when_speed_matches():
    c = VerticalSpeedController(ThrustConfig())
    assert c.thrust(0.5, 0.5, 0.0, 0.0, 0.0) == pytest.approx(0.5)


def test_sinking_too_fast_adds_thrust_and_tilt_compensates():
    c = VerticalSpeedController(ThrustConfig())
    assert c.thrust(0.2, 1.0, 0.0, 0.0, 0.0) > 0.5  # NED: vz 1.0 down, asked 0.2 down
    c.reset()
    assert c.thrust(1.0, 0.2, 0.0, 0.0, 0.0) < 0.5
    c.reset()
    tilted = c.thrust(0.0, 0.0, math.radians(20), math.radians(20), 0.0)
    assert tilted == pytest.approx(0.5 / math.cos(math.radians(20)) ** 2)


def test_limits_and_nan():
    cfg = ThrustConfig()
    c = VerticalSpeedController(cfg)
    assert c.thrust(0.0, 100.0, 0.0, 0.0, 0.0) == cfg.max_thrust
    assert c.thrust(0.0, -100.0, 0.0, 0.0, 0.1) == cfg.min_thrust
    assert cfg.min_thrust <= c.thrust(math.nan, math.inf, math.nan, 1e300, 0.2) <= cfg.max_thrust


def test_hover_estimate_adapts_slowly_and_stays_bounded():
    cfg = ThrustConfig()
    c = VerticalSpeedController(cfg)
    # a heavier vehicle keeps sinking 0.3 m/s more than asked: the hover estimate rises
    for k in range(100):
        c.thrust(0.0, 0.3, 0.0, 0.0, k * 0.1)
    assert c.hover == pytest.approx(0.5 + cfg.ki_per_m * 0.3 * 9.9)
    for k in range(100, 100000, 10):
        c.thrust(0.0, 0.3, 0.0, 0.0, k * 0.1)
    assert c.hover == cfg.hover_max
