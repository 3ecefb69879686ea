"""Pinhole camera with OpenCV's distortion model: intrinsics, projection, unprojection.

Frames: points are in the camera's OpenCV frame (x right, y down, z out of the lens), pixels in
OpenCV convention (the centre of the top-left pixel is (0, 0)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

# The simulator's camera (PX4 Typhoon H480 gimbal camera: horizontal_fov 2.0 rad; the paper's
# frame 640x480): fx = fy = (W/2) / tan(HFOV/2) = 320 / tan(1.0) = 205.46 px.
DEFAULT_WIDTH = 640
DEFAULT_HEIGHT = 480
DEFAULT_HFOV_RAD = 2.0


@dataclass(frozen=True, eq=False)
class CameraModel:
    """width x height pixels, K (3x3), dist = OpenCV (k1, k2, p1, p2[, k3, ...]) or empty."""

    width: int
    height: int
    K: np.ndarray
    dist: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        K = np.array(self.K, dtype=np.float64).reshape(3, 3)
        d = np.array(self.dist, dtype=np.float64).reshape(-1)
        K.setflags(write=False)
        d.setflags(write=False)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "dist", d)

    # cached: read on every pose and projection, and K and dist are read-only
    @cached_property
    def fx(self) -> float:
        return float(self.K[0, 0])

    @cached_property
    def fy(self) -> float:
        return float(self.K[1, 1])

    @cached_property
    def cx(self) -> float:
        return float(self.K[0, 2])

    @cached_property
    def cy(self) -> float:
        return float(self.K[1, 2])

    @property
    def size(self) -> tuple[int, int]:
        return self.width, self.height

    @cached_property
    def has_distortion(self) -> bool:
        return bool(np.any(self.dist != 0.0))

    @property
    def hfov_rad(self) -> float:
        return 2.0 * math.atan(self.width / 2.0 / self.fx)

    def project(self, points_camera: np.ndarray) -> np.ndarray:
        """Nx3 points (camera frame, z > 0 in front) -> Nx2 pixels. Points behind give NaN."""
        P = np.asarray(points_camera, dtype=np.float64).reshape(-1, 3)
        out = np.full((len(P), 2), np.nan)
        front = P[:, 2] > 1e-12
        if not np.any(front):
            return out
        if self.has_distortion:
            import cv2

            pts, _ = cv2.projectPoints(P[front].reshape(-1, 1, 3), np.zeros(3), np.zeros(3), self.K, self.dist)
            out[front] = pts.reshape(-1, 2)
        else:
            Q = P[front]
            out[front, 0] = self.fx * Q[:, 0] / Q[:, 2] + self.K[0, 1] * Q[:, 1] / Q[:, 2] + self.cx
            out[front, 1] = self.fy * Q[:, 1] / Q[:, 2] + self.cy
        return out

    def unproject(self, pixels: np.ndarray) -> np.ndarray:
        """Nx2 pixels -> Nx3 unit rays in the camera frame (distortion removed)."""
        px = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
        if self.has_distortion:
            import cv2

            crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)  # default 5 iterations: 0.1 px off
            xy = cv2.undistortPoints(px.reshape(-1, 1, 2), self.K, self.dist, None, None, None, crit).reshape(-1, 2)
        else:
            y = (px[:, 1] - self.cy) / self.fy
            x = (px[:, 0] - self.cx - self.K[0, 1] * y) / self.fx
            xy = np.stack([x, y], axis=1)
        rays = np.concatenate([xy, np.ones((len(xy), 1))], axis=1)
        return rays / np.linalg.norm(rays, axis=1, keepdims=True)

    def scaled(self, width: int, height: int) -> "CameraModel":
        """The same lens at another resolution (e.g. a calibration at 1280x960 used at 640x480)."""
        sx, sy = width / self.width, height / self.height
        K = self.K.copy()
        K[0, :] *= sx
        K[1, :] *= sy
        # pixel-centre convention: the (0,0) pixel centre moves with the half-pixel offset
        K[0, 2] = (self.cx + 0.5) * sx - 0.5
        K[1, 2] = (self.cy + 0.5) * sy - 0.5
        return CameraModel(width, height, K, self.dist)


def camera_from_hfov(width: int, height: int, hfov_rad: float) -> CameraModel:
    """Square-pixel pinhole camera with the principal point at the image centre, no distortion."""
    f = (width / 2.0) / math.tan(hfov_rad / 2.0)
    K = np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])
    return CameraModel(width, height, K)


def default_camera() -> CameraModel:
    """640x480, HFOV 2.0 rad: fx = fy = 205.46, cx = 319.5, cy = 239.5, no distortion."""
    return camera_from_hfov(DEFAULT_WIDTH, DEFAULT_HEIGHT, DEFAULT_HFOV_RAD)

