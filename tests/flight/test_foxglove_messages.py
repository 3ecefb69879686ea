"""The flight log's plain-float shortcuts give the very bits of the array code they replace."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from tagland.flight.foxglove_messages import _nadir_camera
from tagland.frames import nadir_camera_rotation, quaternion_xyzw, yaw_matrix

SPECIAL_YAWS = [0.0, -0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi, 2 * math.pi, 1e-300, -1e-300]


def _bits(a) -> bytes:
    return np.asarray(a, dtype=np.float64).tobytes()  # +0.0 and -0.0 differ here, as in a protobuf double


@given(st.one_of(st.sampled_from(SPECIAL_YAWS), st.floats(-10.0, 10.0, allow_nan=False)))
def test_nadir_camera_is_nadir_camera_rotation_bit_for_bit(yaw):
    assert _bits(_nadir_camera(yaw)) == _bits(nadir_camera_rotation(yaw))


@given(st.one_of(st.sampled_from(SPECIAL_YAWS), st.floats(-10.0, 10.0, allow_nan=False)))
def test_yaw_rows_give_the_quaternion_of_yaw_matrix(yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    rows = ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))
    assert _bits(quaternion_xyzw(rows)) == _bits(quaternion_xyzw(yaw_matrix(yaw)))
