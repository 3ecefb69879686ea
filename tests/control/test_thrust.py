"""Vertical speed -> thrust: sign, tilt compensation, limits, slow hover adaptation."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tagland.config.pilot import ThrustConfig
from tagland.control.planar import G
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
    assert c.thrust(0.0, -100.0, 0.0, 0.0, 0.1) == cfg.flight_floor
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


def test_the_flight_floor_is_px4s_thr_min_not_the_touchdown_thrust():
    """PX4 (MC_AIRMODE 0) steers by taking thrust from rotors: at 0.08 a 39 deg pitch could not be stopped."""
    cfg = ThrustConfig()
    assert cfg.min_thrust == 0.08 and cfg.flight_floor == 0.12  # MPC_MANTHR_MIN on the deck, MPC_THR_MIN in flight
    assert VerticalSpeedController(cfg).thrust(1.0, -5.0, 0.0, 0.0, 0.0) == pytest.approx(0.12)
    assert ThrustConfig(min_thrust=0.15).flight_floor == 0.15  # never below the touchdown thrust


def test_bounded_accelerations_keep_thrust_about_hover():
    cfg = ThrustConfig(max_accel_down_m_s2=3.0, max_accel_up_m_s2=4.0)
    c = VerticalSpeedController(cfg)
    # a climb of 1 m/s turned into a 1 m/s descent: 2 m/s of error, 0.1 thrust unbounded
    assert c.thrust(1.0, -1.0, 0.0, 0.0, 0.0) == pytest.approx(0.5 * math.sqrt(1.0 - 3.0 / 9.81))
    c.reset()
    tilted = c.thrust(1.0, -1.0, math.radians(30.0), 0.0, 0.0)
    assert tilted == pytest.approx(0.5 * math.sqrt(1.0 - 3.0 / 9.81) / math.cos(math.radians(30.0)))
    c.reset()
    assert c.thrust(-1.0, 2.0, 0.0, 0.0, 0.0) == pytest.approx(0.5 * (1.0 + 4.0 / 9.81))
    c.reset()
    assert c.thrust(0.3, 0.3, 0.0, 0.0, 0.0) == pytest.approx(0.5)  # inside the bounds: unchanged


@given(st.floats(-5, 5), st.floats(-20, 20), st.floats(-0.7, 0.7), st.floats(-0.7, 0.7))
def test_a_bounded_loop_never_asks_to_fall_faster_than_its_bound(vz_des, vz, roll, pitch):
    """Held through a 1 s link loss (COM_OF_LOSS_T), no setpoint drops the vehicle faster than 3 m/s^2, whether its
    thrust grows with the setpoint (THR_MDL_FAC tuned) or with its square (a rotor's speed squared, THR_MDL_FAC 0)."""
    cfg = ThrustConfig(max_accel_down_m_s2=3.0, max_accel_up_m_s2=4.0)
    c = VerticalSpeedController(cfg)
    thrust = c.thrust(vz_des, vz, roll, pitch, 0.0)
    share = thrust * math.cos(roll) * math.cos(pitch) / 0.5  # of the hover estimate's thrust, 0.5
    for lift in (share, share * share):  # the lift's share of the weight, linear and square thrust laws
        assert G * (1.0 - lift) <= 3.0 + 1e-9
    assert share <= 1.0 + 4.0 / G + 1e-9 or thrust == cfg.max_thrust


def test_a_bounded_loop_still_learns_its_hover_thrust():
    """Asked to descend and climbing instead (the hover estimate 0.5, the airframe's 0.41): the estimate must fall."""
    c = VerticalSpeedController(ThrustConfig(max_accel_down_m_s2=3.0, max_accel_up_m_s2=4.0))
    for k in range(20):
        c.thrust(1.0, -2.0, 0.0, 0.0, k * 0.1)
    assert c.hover < 0.45
