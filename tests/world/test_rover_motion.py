"""Rover motion: random manoeuvres within their limits, recorded tracks, acceleration from rest."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.config import validate
from tagland.config.scenario import ScenarioConfig
from tagland.errors import UserError
from tagland.sim.rover import RoverPath
from tagland.sim.rover_paths import path_from_scenario

DT = 0.004


def _sample(path, t_end, dt=DT):
    ts = np.arange(0.0, t_end, dt)
    st_ = [path.state(t) for t in ts]
    pos = np.array([[s.north, s.east] for s in st_])
    vel = np.array([[s.v_north, s.v_east] for s in st_])
    return ts, st_, pos, vel


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 10_000), vmax=st.floats(1.0, 8.0), vmin_frac=st.sampled_from([0.0, 0.3]),
       accel=st.floats(0.5, 3.0), turn=st.floats(10.0, 60.0))
def test_random_rover_speed_turn_rate_and_acceleration_stay_within_the_limits(seed, vmax, vmin_frac, accel, turn):
    sc = ScenarioConfig(rover_path="random", rover_speed=vmax, rover_speed_min=vmin_frac * vmax, rover_max_accel=accel,
                        rover_max_turn_rate=turn, seed=seed, max_duration=40.0)
    ts, st_, pos, vel = _sample(path_from_scenario(sc), 40.0, dt=0.01)
    speed = np.hypot(*vel.T)
    acc = np.hypot(*(np.diff(vel, axis=0) / 0.01).T)
    assert speed.max() <= vmax + 1e-6
    assert acc.max() <= accel * 1.01  # continuous velocity, bounded acceleration (braking included)
    assert max(abs(s.yaw_rate) for s in st_) <= math.radians(turn) * 1.001
    assert np.abs(np.diff(pos, axis=0) / 0.01 - vel[:-1]).max() < 0.01 * (1 + vmax)  # velocity = d(position)/dt
    if vmin_frac > 0:  # no stop-and-go with a minimum speed, once up to speed
        assert speed[ts > vmax / accel + 1.0].min() >= vmin_frac * vmax * 0.99


def test_random_rover_changes_speed_and_curvature_and_stops_and_goes():
    sc = ScenarioConfig(rover_path="random", rover_speed=5.0, rover_radius=15.0, rover_max_accel=1.5, seed=3,
                        max_duration=150.0)
    ts, st_, pos, vel = _sample(path_from_scenario(sc), 150.0, dt=0.02)
    speed = np.hypot(*vel.T)
    curv = np.array([s.yaw_rate for s in st_]) / np.maximum(speed, 0.1)
    assert speed[0] == 0.0 and speed.max() > 3.0
    assert np.sum((speed[1:] < 0.01) & (speed[:-1] >= 0.01)) >= 1  # it stopped (after starting)
    assert (curv > 0.02).mean() > 0.05 and (curv < -0.02).mean() > 0.05  # turns of both signs
    assert np.std(speed[ts > 10]) > 0.5
    again = path_from_scenario(sc).state(77.7)
    assert again == path_from_scenario(sc).state(77.7)  # seeded
    assert again != path_from_scenario(sc.model_copy(update={"seed": 5})).state(77.7)


@pytest.mark.parametrize("kind", ["circle", "line", "figure8"])
def test_acceleration_from_rest_on_the_paths(kind):
    p = RoverPath(kind, 2.0, 5.0, max_accel=0.5)
    const = RoverPath(kind, 2.0, 5.0)
    ts, st_, pos, vel = _sample(p, 10.0)
    speed = np.hypot(*vel.T)
    assert speed[0] == 0.0
    assert speed[ts < 4.0] == pytest.approx(0.5 * ts[ts < 4.0], abs=1e-6)  # a = 0.5 m/s^2 up to 2 m/s
    assert speed[ts > 4.0] == pytest.approx(2.0)
    assert np.abs(np.diff(pos, axis=0) / DT - vel[:-1]).max() < 0.01
    # the same path, driven later: 2 s behind the constant-speed rover once at speed
    a, b = p.state(20.0), const.state(18.0)
    assert (a.north, a.east) == pytest.approx((b.north, b.east))


def _csv(tmp_path, text):
    f = tmp_path / "track.csv"
    f.write_text(text)
    return str(f)


def test_waypoints_pass_through_the_rows_smoothly(tmp_path):
    f = _csv(tmp_path, "t,north,east\n0,10,0\n5,10,5\n10,15,10\n20,15,20\n")
    sc = ScenarioConfig(rover_path="waypoints", rover_waypoints=f)
    path = path_from_scenario(sc)
    for t, n, e in [(0, 10, 0), (5, 10, 5), (10, 15, 10), (20, 15, 20)]:
        s = path.state(t)
        assert (s.north, s.east) == pytest.approx((n, e))
    ts, st_, pos, vel = _sample(path, 25.0)
    assert np.hypot(*vel[0]) == 0.0 and np.hypot(*vel[-1]) == 0.0  # from rest, to rest
    assert np.abs(np.diff(vel, axis=0)).max() < 0.01  # continuous velocity
    assert np.abs(np.diff(pos, axis=0) / DT - vel[:-1]).max() < 0.01
    heading = math.degrees(path.state(15.0).yaw)
    assert heading == pytest.approx(90.0, abs=20.0)  # facing where it drives (east)


def test_waypoint_yaw_column_is_followed(tmp_path):
    f = _csv(tmp_path, "t,north,east,yaw_deg\n0,10,0,0\n10,10,10,170\n20,10,20,-170\n")
    path = path_from_scenario(ScenarioConfig(rover_path="waypoints", rover_waypoints=f))
    assert math.degrees(path.state(5.0).yaw) == pytest.approx(85.0)
    assert abs(math.degrees(path.state(15.0).yaw)) == pytest.approx(180.0)  # through 180, not back through 0


@pytest.mark.parametrize("text, needle", [
    (None, "no such file"),
    ("t,north,east\n0,10,0\n", "at least two"),
    ("t,north,east\n0,10,0\n5,1,1\n3,1,2\n", "not sorted"),
    ("t,north,east\n0,10,0\n0,1,1\n", "not sorted"),
    ("time,n,e\n0,10,0\n5,1,1\n", "t,north,east"),
    ("t,north,east\n0,10,0\n5,x,1\n", "line 3"),
    ("t,north,east\n0,10,0\n5,nan,1\n", "not finite"),
    ("", "empty"),
    ("t,north,east\n0,10,0\n1,1e308,1e308\n", "beyond 1000 m of home"),  # MuJoCo went unstable: a "crash"
    ("t,north,east\n0,10,0\n1,10,0\n1.01,10.5,0\n", "line 4: the rover would move at 50 m/s"),
    ("t,north,east\n0,10,0\n1e-300,20,0\n", "m/s from the row before"),
])
def test_bad_waypoint_files_are_one_line_errors(tmp_path, text, needle):
    f = str(tmp_path / "missing.csv") if text is None else _csv(tmp_path, text)
    with pytest.raises(UserError) as e:
        validate(ScenarioConfig, {"rover_path": "waypoints", "rover_waypoints": f}, "s.toml")
    assert needle in str(e.value) and "\n" not in str(e.value) and "rover_waypoints" in str(e.value)


def test_waypoints_path_needs_a_file():
    with pytest.raises(UserError, match="needs rover_waypoints"):
        validate(ScenarioConfig, {"rover_path": "waypoints"}, "s.toml")


@pytest.mark.parametrize("key, value", [("rover_max_accel", -1.0), ("rover_max_accel", 0.0), ("rover_speed_min", -0.5),
                                        ("rover_max_turn_rate", -10.0), ("deck_heave_m", -0.1), ("deck_roll_deg", -2),
                                        ("latency_jitter", -0.01), ("dropout_burst_s", -1), ("decoy_tags", -1)])
def test_negative_limits_are_rejected(key, value):
    with pytest.raises(UserError, match=key):
        validate(ScenarioConfig, {key: value}, "s.toml")


def test_speed_max_below_min_is_rejected():
    with pytest.raises(UserError, match="rover_speed_max"):
        validate(ScenarioConfig, {"rover_speed_min": 3.0, "rover_speed_max": 2.0}, "s.toml")
