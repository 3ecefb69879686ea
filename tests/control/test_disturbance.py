"""The gust observer (tagland.control.disturbance): the push of the air from the vehicle's own tilt and velocity.

A point mass with linear drag k in world NED, dv/dt = g tan(tilt) - k (v - w(t)), sampled at the pilot's
10 Hz: the observer should return the tilt acceleration that cancels the push, k w, with the sign of the
wind fit (pointing where the wind blows from... i.e. upwind tilt is needed when w > 0 points downwind).
"""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.control.disturbance import DisturbanceObserver
from tagland.control.planar import G

K = 1.3


def _fly(wind, tilt_ne=(0.0, 0.0), t_end=3.0, yaw=0.0, tau=0.3):
    """Integrate the point mass finely; feed the observer at 10 Hz. wind(t) -> (wn, we) m/s, tilt fixed (accel NE)."""
    obs = DisturbanceObserver(tau, 8.0)
    v = [0.0, 0.0]
    dt, t, nxt = 0.002, 0.0, 0.0
    an, ae = tilt_ne
    pitch = -math.atan((an * math.cos(yaw) + ae * math.sin(yaw)) / G)
    roll = math.atan((-an * math.sin(yaw) + ae * math.cos(yaw)) / G * math.cos(pitch))
    while t < t_end:
        if t >= nxt - 1e-9:
            obs.update(t, v[0], v[1], roll, pitch, yaw, K)
            nxt += 0.1
        wn, we = wind(t)
        v[0] += dt * (an - K * (v[0] - wn))
        v[1] += dt * (ae - K * (v[1] - we))
        t += dt
    return obs.value, v


def test_a_steady_push_is_the_drag_times_the_wind_with_the_wind_fits_sign():
    # the wind blows towards the north-east at 2 m/s: the vehicle is carried downwind, the cancelling tilt points south-west
    value, _ = _fly(lambda t: (2.0, 1.0), t_end=4.0)
    assert value is not None
    assert math.isclose(value[0], -K * 2.0, abs_tol=0.05)
    assert math.isclose(value[1], -K * 1.0, abs_tol=0.05)


def test_a_tilt_that_holds_the_push_reads_the_same_push():
    # leaning into it, the vehicle stays: the observer still sees the push, not the (zero) acceleration
    value, v = _fly(lambda t: (0.0, 3.0), tilt_ne=(0.0, -K * 3.0), t_end=2.0, yaw=0.7)
    assert abs(v[1]) < 1e-6
    assert math.isclose(value[1], -K * 3.0, abs_tol=0.05) and abs(value[0]) < 0.05


def test_a_gust_is_followed_within_a_second():
    gust = lambda t: (0.0, 0.0) if t < 2.0 else (2.0, 0.0)  # noqa: E731
    before, _ = _fly(gust, t_end=1.9)
    after, _ = _fly(gust, t_end=3.0)
    assert abs(before[0]) < 0.05
    assert after[0] < -0.9 * K * 2.0


def test_a_gap_restarts_it():
    obs = DisturbanceObserver(0.3, 8.0)
    obs.update(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, K)
    obs.update(0.1, 0.1, 0.0, 0.0, 0.0, 0.0, K)
    assert obs.value is not None
    obs.update(2.0, 0.1, 0.0, 0.0, 0.0, 0.0, K)
    assert obs.value is None


finite = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.floats(0.0, 0.5), finite, finite, finite, finite, finite), min_size=1, max_size=30))
def test_any_input_gives_a_finite_bounded_push(steps):
    obs = DisturbanceObserver(0.4, 8.0)
    t = 0.0
    for dt, vn, ve, roll, pitch, yaw in steps:
        t += dt
        obs.update(t, vn, ve, roll, pitch, yaw, K)
        if obs.value is not None:
            assert all(math.isfinite(x) for x in obs.value)
            assert math.hypot(*obs.value) <= 8.0 + 1e-9
