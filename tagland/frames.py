"""Rotations between tagland's frames, the one definition of each.

world NED; body FRD (ZYX Euler angles roll, pitch, yaw of body in world); heading frame: level,
x forward along a yaw, y right (a vehicle's or the deck's); camera OpenCV (x right, y down, z
out of the lens), mounted nadir on a gimbal that turns with the vehicle's heading; geodetic
(latitude, longitude deg, AMSL m) <-> NED metres from an origin (PX4's EKF origin).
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
    return euler_of_rows(np.asarray(R, dtype=np.float64).ravel().tolist())


def euler_of_rows(R) -> tuple[float, float, float]:
    """`R_to_euler` of a rotation given as its 9 entries row-major (plain floats: the 250 Hz path)."""
    return math.atan2(R[7], R[8]), -math.asin(max(-1.0, min(1.0, R[6]))), math.atan2(R[3], R[0])


def tilt_deg(roll: float, pitch: float) -> float:
    """The angle between body down and world down, degrees, of a ZYX Euler attitude (rad)."""
    return math.degrees(math.acos(max(-1.0, min(1.0, math.cos(roll) * math.cos(pitch)))))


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
    """R_world_from_camera of the nadir gimbal camera on a vehicle heading `yaw` (world NED):
    yaw_matrix(yaw) @ LEVEL_FROM_CAMERA, written out because every frame and telemetry row builds it
    (the product only moves and negates entries; each `+ 0.0` is the product's sum, so its zeros are
    +0.0 as well: tests/test_frames.py holds the two equal bit for bit)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[-s + 0.0, -c + 0.0, 0.0], [c + 0.0, -s + 0.0, 0.0], [0.0, 0.0, 1.0]])


EARTH_RADIUS_M = 6378137.0


def ned_to_geodetic(origin: tuple[float, float, float], n: float, e: float, d: float) -> tuple[float, float, float]:
    """NED metres from `origin` (lat deg, lon deg, AMSL m) -> (lat deg, lon deg, AMSL m), flat earth
    (PX4's MapProjection is azimuthal equidistant; the two differ by millimetres over a kilometre)."""
    lat0, lon0, alt0 = origin
    lat = lat0 + math.degrees(n / EARTH_RADIUS_M)
    lon = lon0 + math.degrees(e / (EARTH_RADIUS_M * math.cos(math.radians(lat0))))
    return lat, lon, alt0 - d


def geodetic_to_ned(origin: tuple[float, float, float], lat: float, lon: float, alt: float) -> tuple[float, float, float]:
    """The inverse of `ned_to_geodetic`: NED metres of (lat deg, lon deg, AMSL m) from `origin`."""
    lat0, lon0, alt0 = origin
    n = math.radians(lat - lat0) * EARTH_RADIUS_M
    e = math.radians(lon - lon0) * EARTH_RADIUS_M * math.cos(math.radians(lat0))
    return n, e, alt0 - alt

def quaternion_xyzw(R: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method, w >= 0); plain floats,
    as it runs for every transform of the flight log. R: a 3x3 array or nested rows of floats."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist() if isinstance(R, np.ndarray) else R
    tr = r00 + r11 + r22
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = ((r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s, 0.25 * s)
    elif r00 > r11 and r00 > r22:
        s = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        q = (0.25 * s, (r01 + r10) / s, (r02 + r20) / s, (r21 - r12) / s)
    elif r11 > r22:
        s = 2.0 * math.sqrt(1.0 + r11 - r00 - r22)
        q = ((r01 + r10) / s, 0.25 * s, (r12 + r21) / s, (r02 - r20) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + r22 - r00 - r11)
        q = ((r02 + r20) / s, (r12 + r21) / s, 0.25 * s, (r10 - r01) / s)
    k = (1.0 if q[3] >= 0 else -1.0) / math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
    return (q[0] * k, q[1] * k, q[2] * k, q[3] * k)


def euler_to_quaternion_wxyz(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """ZYX Euler angles -> unit quaternion (w, x, y, z) of body FRD in world NED, MAVLink's order;
    plain floats (the served vehicle's ATTITUDE_TARGET)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def quaternion_wxyz_to_euler(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Quaternion (w, x, y, z) of body FRD in world NED, any non-zero norm -> ZYX Euler angles
    (roll, pitch, yaw), radians (a SET_ATTITUDE_TARGET's q)."""
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    return (math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
            math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x)))),
            math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
