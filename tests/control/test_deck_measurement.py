"""Board poses into world NED with the vehicle's state at the frame's time; the latency estimate."""

from __future__ import annotations

import math

import numpy as np

from tagland.config.deck import EstimatorConfig
from tagland.control.deck_measurement import LEVEL_FROM_CAMERA, VehicleTrack, board_in_world
from tagland.control.latency import LatencyEstimator
from tagland.frames import yaw_matrix
from tagland.types import TagPose, VehicleState

CFG = EstimatorConfig(camera_offset_frd_m=(0.0, 0.0, 0.0))


def state(t, n=0.0, e=0.0, d=-8.0, yaw=0.0, vn=0.0, ve=0.0, roll=0.0, pitch=0.0):
    return VehicleState(roll=roll, pitch=pitch, yaw=yaw, velocity_ned=(vn, ve, 0.0), altitude_m=-d, armed=True,
                        landed=False, position_ned=(n, e, d), time_s=t)


def test_signs_board_ahead_of_a_vehicle_facing_east():
    track = VehicleTrack(3.0)
    track.add([state(0.0, n=1.0, e=2.0, yaw=math.pi / 2)])
    # 1 m ahead of the vehicle = up in the image (camera -y), 8 m below; the board's x (forward) along camera -x
    pose = TagPose(R=np.array([[-1.0, 0, 0], [0, -1.0, 0], [0, 0, 1.0]]), t=np.array([0.0, -1.0, 7.7]))
    p, heading = board_in_world(pose, track.at(0.0), CFG)
    assert np.allclose(p, (1.0, 3.0, -0.3))  # 1 m east of the vehicle, 0.3 m above the ground
    # board x = camera -x = the vehicle's left = north for a vehicle facing east
    assert abs(heading - 0.0) < 1e-9


def test_track_interpolates_at_the_frames_time():
    track = VehicleTrack(3.0)
    track.add([state(0.0, n=0.0, vn=2.0), state(0.1, n=0.2, vn=2.0), state(0.2, n=0.4, vn=2.0, yaw=0.2)])
    mid = track.at(0.15)
    assert abs(mid.position_ned[0] - 0.3) < 1e-12 and abs(mid.yaw - 0.1) < 1e-12
    assert abs(track.at(0.3).position_ned[0] - 0.6) < 1e-12  # briefly extrapolated
    assert track.at(1.0) is None and track.at(-0.1) is None
    track.add([state(0.1, n=5.0)])  # not newer: ignored
    assert abs(track.at(0.1).position_ned[0] - 0.2) < 1e-12


def _fly(latency: float, jitter: float, seed: int, seconds: float = 25.0):
    """A deck on a circle, a vehicle chasing it with a wobble; frames at 10 Hz stamped on arrival."""
    rng = np.random.default_rng(seed)
    est = LatencyEstimator(EstimatorConfig(camera_offset_frd_m=(0.0, 0.0, 0.0)))
    track = VehicleTrack(3.0)

    def deck(t):
        return np.array([5 * math.sin(0.2 * t), 5 * (1 - math.cos(0.2 * t)), -0.3])

    def veh(t):  # lags the deck, wobbles by 0.4 m at 0.5 Hz and 0.3 m at 0.23 Hz
        d = deck(t - 0.5)
        return d + np.array([0.4 * math.sin(3.1 * t), 0.3 * math.cos(1.45 * t), -6.0]), 0.1 * math.sin(0.7 * t)

    for k in range(int(seconds * 50)):
        t = 0.02 * k
        p, yaw = veh(t)
        v = (veh(t + 1e-3)[0] - p) / 1e-3
        track.add([state(t, *p, yaw=yaw, vn=v[0], ve=v[1])])
        if k % 5 == 0 and t > latency + 1.0:
            cap = t - latency - abs(rng.normal(0, jitter))
            pc, yc = veh(cap)
            t_cam = (yaw_matrix(yc) @ LEVEL_FROM_CAMERA).T @ (deck(cap) - pc) + rng.normal(0, 0.02, 3)
            est.add(t, t_cam, track.arrays())
    return est.estimate_s


def test_latency_estimated_from_the_vehicle_motion():
    for lat in (0.05, 0.2, 0.4):
        got = _fly(lat, 0.0, seed=int(lat * 100))
        assert got is not None and abs(got - lat) < 0.01, (lat, got)


def test_latency_with_jitter_is_its_mean_within_20_ms():
    got = _fly(0.15, 0.02, seed=9)
    assert abs(got - (0.15 + 0.016)) < 0.02  # the mean of |N(0, 0.02)| is 0.016 s


def test_smoothed_track_keeps_true_motion_and_drops_the_autopilots_position_jitter():
    rng = np.random.default_rng(3)
    raw, smooth = VehicleTrack(30.0), VehicleTrack(30.0, smooth_s=2.0)
    jitter = 0.0
    for k in range(500):  # 10 s at 50 Hz, flying north at 2 m/s; the position wanders (Gauss-Markov, 0.05 m)
        t = 0.02 * k
        jitter = 0.99 * jitter + 0.14 * 0.05 * rng.normal()
        s = state(t, n=2.0 * t + jitter, vn=2.0)
        raw.add([s])
        smooth.add([s])
    assert abs(smooth.at(0.0).position_ned[0] - raw.at(0.0).position_ned[0]) < 1e-12  # it starts at the autopilot's

    def steps(track):
        n = np.array([track.at(5.0 + 0.1 * i).position_ned[0] - 2.0 * (5.0 + 0.1 * i) for i in range(40)])
        return np.abs(np.diff(n)).mean()

    assert steps(smooth) < 0.3 * steps(raw)  # the jitter between frames 0.1 s apart
    assert abs(smooth.at(9.0).position_ned[0] - 18.0) < 0.15  # and it stays with the autopilot's frame
    assert abs(smooth.at(9.0).velocity_ned[0] - 2.0) < 0.1
    # a jump of the autopilot's position (a GNSS glitch) is taken at once, not eased in
    smooth.add([state(10.0, n=23.0, vn=2.0)])
    assert smooth.at(10.0).position_ned[0] == 23.0
