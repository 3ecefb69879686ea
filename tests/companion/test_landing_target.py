"""LANDING_TARGET frames and signs (camera OpenCV, nadir, image up = body forward)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tagland.types import Observation, TagPose, VehicleState
from tagland.companion.landing_target import MAV_FRAME_BODY_FRD, MAV_FRAME_LOCAL_NED, landing_target_fields


def _obs(c):
    return Observation(vehicle=VehicleState(), board_pose=TagPose(np.eye(3), np.array(c, float)))


def test_target_ahead_px4_local_ned():
    # 2 m ahead (up in the image: camera y < 0), 5 m below; vehicle at (10, 20, -5) facing north
    f = landing_target_fields(_obs([0.0, -2.0, 5.0]), (10.0, 20.0, -5.0), 0.0, "px4", 1)
    assert f["frame"] == MAV_FRAME_LOCAL_NED and f["position_valid"] == 1
    assert (f["x"], f["y"], f["z"]) == pytest.approx((12.0, 20.0, 0.0))


def test_target_right_while_facing_east():
    # 1 m to the right of a vehicle facing east is 1 m south
    f = landing_target_fields(_obs([1.0, 0.0, 4.0]), (0.0, 0.0, -4.0), math.pi / 2, "px4", 1)
    assert (f["x"], f["y"], f["z"]) == pytest.approx((-1.0, 0.0, 0.0), abs=1e-9)


def test_ardupilot_body_frd_angles():
    f = landing_target_fields(_obs([1.0, -2.0, 4.0]), (0.0, 0.0, -4.0), 0.0, "ardupilot", 1)
    assert f["frame"] == MAV_FRAME_BODY_FRD and f["position_valid"] == 0
    assert f["angle_x"] == pytest.approx(math.atan(1 / 4))  # right
    assert f["angle_y"] == pytest.approx(math.atan(-2 / 4))  # ahead = up the image = negative
    assert f["distance"] == pytest.approx(math.sqrt(21))


def test_no_target_no_message():
    assert landing_target_fields(Observation(vehicle=VehicleState()), (0, 0, 0), 0.0, "px4", 1) is None
    assert landing_target_fields(_obs([0.0, 0.0, -1.0]), (0, 0, 0), 0.0, "px4", 1) is None  # behind the lens
