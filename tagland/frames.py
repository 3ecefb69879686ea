"""Rotations between tagland's frames, the one definition of each.

world NED; body FRD (ZYX Euler angles roll, pitch, yaw of body in world); heading frame: level,
x forward along a yaw, y right (a vehicle's or the deck's); camera OpenCV (x right, y down, z
out of the lens), mounted nadir on a gimbal that turns with the vehicle's heading.
"""

from __future__ import annotations

import math

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for two 3-vectors (np.cross is slow for one pair, and this runs at 500 Hz)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def euler_to_R(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """ZYX Euler angles -> rotation world NED <- body FRD."""
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def R_to_euler(R: np.ndarray) -> tuple[float, float, float]:
    """Rotation world NED <- body FRD -> ZYX Euler angles (roll, pitch, yaw), radians."""
    return (
        math.atan2(R[2, 1], R[2, 2]),
        -math.asin(max(-1.0, min(1.0, R[2, 0]))),
        math.atan2(R[1, 0], R[0, 0]),
    )


def yaw_matrix(yaw: float) -> np.ndarray:
    """Rotation about world down (NED z) by `yaw` radians: world NED <- heading frame."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def heading_to_ned(forward: float, right: float, yaw: float) -> tuple[float, float]:
    """A horizontal vector in the heading frame of `yaw` -> (north, east)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return forward * c - right * s, forward * s + right * c


def ned_to_heading(north: float, east: float, yaw: float) -> tuple[float, float]:
    """(north, east) -> (forward, right) in the heading frame of `yaw`."""
    c, s = math.cos(yaw), math.sin(yaw)
    return north * c + east * s, -north * s + east * c


# The camera mount: camera axes in the heading frame of a nadir gimbal camera whose image top
# points forward: camera x (image right) = right, camera y (image down) = backward, z = down.
LEVEL_FROM_CAMERA = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def nadir_camera_rotation(yaw: float) -> np.ndarray:
    """R_world_from_camera of the nadir gimbal camera on a vehicle heading `yaw` (world NED)."""
    return yaw_matrix(yaw) @ LEVEL_FROM_CAMERA
