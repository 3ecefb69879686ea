"""The one definition of each rotation and of the camera mount: signs and round trips."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tagland.frames import (
    LEVEL_FROM_CAMERA,
    R_to_euler,
    euler_to_R,
    euler_to_quaternion_wxyz,
    heading_to_ned,
    nadir_camera_rotation,
    ned_to_heading,
    quaternion_wxyz_to_euler,
    quaternion_xyzw,
    tilt_deg,
    yaw_matrix,
)

angle = st.floats(-math.pi, math.pi)
coord = st.floats(-100.0, 100.0)


def test_heading_frame_signs():
    assert np.allclose(heading_to_ned(1.0, 0.0, math.pi / 2), (0.0, 1.0))  # facing east: forward is east
    assert np.allclose(heading_to_ned(0.0, 1.0, math.pi / 2), (-1.0, 0.0))  # ... and right is south
    assert np.allclose(ned_to_heading(0.0, 1.0, math.pi / 2), (1.0, 0.0))
    assert np.allclose(yaw_matrix(math.pi / 2) @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])


@given(coord, coord, angle)
def test_heading_round_trip_and_the_matrix_agree(n, e, yaw):
    f, r = ned_to_heading(n, e, yaw)
    assert np.allclose(heading_to_ned(f, r, yaw), (n, e), atol=1e-9)
    assert np.allclose(yaw_matrix(yaw) @ [f, r, 0.0], [n, e, 0.0], atol=1e-9)


def test_nadir_camera_mount():
    R = nadir_camera_rotation(0.0)  # world NED <- camera, heading north
    assert np.allclose(R @ [1, 0, 0], [0, 1, 0])  # image right = east (the body's right)
    assert np.allclose(R @ [0, 1, 0], [-1, 0, 0])  # image down = south (image up = forward)
    assert np.allclose(R @ [0, 0, 1], [0, 0, 1])  # looking down
    assert np.allclose(nadir_camera_rotation(math.pi / 2) @ [0, -1, 0], [0, 1, 0])  # image up = heading east
    assert np.allclose(LEVEL_FROM_CAMERA @ LEVEL_FROM_CAMERA.T, np.eye(3)) and np.linalg.det(LEVEL_FROM_CAMERA) == 1


@given(st.one_of(st.sampled_from([0.0, -0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi, 1e-300, -1e-300]),
                st.floats(-10.0, 10.0, allow_nan=False)))
def test_the_written_out_nadir_mount_is_the_product_bit_for_bit(yaw):
    """Signed zeros too: a flight log stores the rotation's quaternion as protobuf doubles."""
    assert nadir_camera_rotation(yaw).tobytes() == (yaw_matrix(yaw) @ LEVEL_FROM_CAMERA).tobytes()


@given(st.floats(-1.4, 1.4), st.floats(-1.4, 1.4), angle)
def test_euler_round_trip(roll, pitch, yaw):
    R = euler_to_R(roll, pitch, yaw)
    assert np.allclose(euler_to_R(*R_to_euler(R)), R, atol=1e-9)
    assert euler_to_R(0.0, 0.3, 0.0)[2, 0] < 0  # nose up: body forward points up (negative down)


def _R_of_quaternion(x, y, z, w):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@given(angle, st.floats(-1.5, 1.5), angle)
def test_quaternion_round_trip(roll, pitch, yaw):
    """The flight log's quaternions (x, y, z, w): unit, w >= 0, the same rotation (every branch of
    Shepperd's method: half turns included)."""
    for R in (euler_to_R(roll, pitch, yaw), euler_to_R(roll, pitch, yaw) @ np.diag([1.0, -1.0, -1.0]),
              euler_to_R(roll, pitch, yaw) @ np.diag([-1.0, 1.0, -1.0]), np.diag([-1.0, -1.0, 1.0])):
        q = quaternion_xyzw(R)
        assert math.isclose(sum(v * v for v in q), 1.0, abs_tol=1e-12) and q[3] >= 0
        assert np.allclose(_R_of_quaternion(*q), R, atol=1e-9)
    assert quaternion_xyzw(yaw_matrix(0.5))[2] > 0  # yaw right (about world down) is +z


@given(angle, st.floats(-1.5, 1.5), angle, st.floats(0.5, 2.0))
def test_mavlink_quaternion_is_the_same_rotation_and_round_trips(roll, pitch, yaw, scale):
    """MAVLink's (w, x, y, z): the rotation of euler_to_R; back to the angles at any norm."""
    w, x, y, z = euler_to_quaternion_wxyz(roll, pitch, yaw)
    assert np.allclose(_R_of_quaternion(x, y, z, w), euler_to_R(roll, pitch, yaw), atol=1e-9)
    back = quaternion_wxyz_to_euler(w * scale, x * scale, y * scale, z * scale)
    assert np.allclose(euler_to_R(*back), euler_to_R(roll, pitch, yaw), atol=1e-9)
    assert euler_to_quaternion_wxyz(0.3, 0.0, 0.0)[1] > 0  # roll right is +x (about body forward)


@given(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5), angle)
def test_tilt_is_the_angle_between_body_down_and_world_down(roll, pitch, yaw):
    body_down_in_world = euler_to_R(roll, pitch, yaw) @ [0.0, 0.0, 1.0]
    expected = math.degrees(math.acos(np.clip(body_down_in_world[2], -1.0, 1.0)))
    assert math.isclose(tilt_deg(roll, pitch), expected, abs_tol=1e-6)
    assert tilt_deg(math.radians(30.0), 0.0) == pytest.approx(30.0) and tilt_deg(0.0, 0.0) == 0.0
