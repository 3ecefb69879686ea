"""Rover paths and wind: speed, heading, velocity = d(position)/dt, determinism."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.sim.rover import RoverPath
from tagland.sim.wind import Wind


@settings(max_examples=60, deadline=None)
@given(kind=st.sampled_from(["circle", "line", "figure8"]), speed=st.floats(0.1, 8.0), radius=st.floats(1.0, 30.0),
       phase=st.floats(-180, 180), t=st.floats(0.0, 300.0))
def test_velocity_is_the_derivative_and_speed_is_kept(kind, speed, radius, phase, t):
    p = RoverPath(kind, speed, radius, 1.0, -2.0, phase)
    a, b, h = p.state(t), p.state(t + 1e-5), 1e-5
    if kind == "figure8" and (speed * t) % (2 * math.pi * radius) > 2 * math.pi * radius - 2 * speed * h:
        return  # lobe switch inside the difference step
    assert math.hypot(a.v_north, a.v_east) == __import__("pytest").approx(speed, rel=1e-9)
    assert (b.north - a.north) / h == __import__("pytest").approx(a.v_north, abs=1e-3 * (1 + speed))
    assert (b.east - a.east) / h == __import__("pytest").approx(a.v_east, abs=1e-3 * (1 + speed))
    assert math.isclose(math.atan2(a.v_east, a.v_north), a.yaw, abs_tol=1e-9) or abs(
        abs(math.atan2(a.v_east, a.v_north) - a.yaw) - 2 * math.pi) < 1e-9


def test_paper_circle_radius_5_at_1_m_s_clockwise():
    p = RoverPath("circle", 1.0, 5.0)
    for t in (0.0, 7.0, 20.0):
        s = p.state(t)
        assert math.hypot(s.north, s.east) == __import__("pytest").approx(5.0)
    assert p.state(1.0).east > 0  # starts north, drives towards east: clockwise seen from above
    assert p.state(0.0).yaw_rate == __import__("pytest").approx(0.2)


def test_wind_steady_direction_and_seeded_gusts():
    w = Wind(5.0, 90.0)  # from the east
    assert np.allclose([w.step(0.01) for _ in range(100)], [0.0, -5.0, 0.0])  # no gust: steady
    g1, g2, g3 = Wind(2.0, 0.0, 1.0, seed=3), Wind(2.0, 0.0, 1.0, seed=3), Wind(2.0, 0.0, 1.0, seed=4)
    s1 = np.array([g1.step(0.01) for _ in range(3000)])
    s2 = np.array([g2.step(0.01) for _ in range(3000)])
    s3 = np.array([g3.step(0.01) for _ in range(3000)])
    assert np.array_equal(s1, s2) and not np.array_equal(s1, s3)
    assert 0.4 < s1[:, 1].std() < 2.0 and abs(s1[:, 0].mean() + 2.0) < 1.0
