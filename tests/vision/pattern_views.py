"""Calibration views rendered with a known camera (lens distortion included) from seeded poses.

Every pixel is the mean of 2 x 2 sub-pixel rays (`CameraModel.unproject` removes the distortion
exactly), each intersected with the board plane and looked up in the pattern's texture, so the
corners sit where the true camera puts them, anti-aliased. Board frame: x along the columns, y
along the rows, z = 0 on the board (the frames `vision.calibrate` gives its object points in);
camera frame OpenCV.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from tagland.vision.calibrate import Pattern
from tagland.vision.camera import CameraModel

SUPERSAMPLE = 2
BACKGROUND = 150
PX_PER_M = 4000.0  # texture resolution: 0.25 mm texels


def true_camera() -> CameraModel:
    """640x480 with unequal focal lengths, an off-centre principal point and barrel distortion."""
    K = np.array([[430.0, 0.0, 327.0], [0.0, 426.0, 233.0], [0.0, 0.0, 1.0]])
    return CameraModel(640, 480, K, np.array([-0.28, 0.09, 0.0012, -0.0008, -0.012]))


@lru_cache(maxsize=4)
def _rays(camera: CameraModel) -> np.ndarray:
    s = SUPERSAMPLE
    offs = (np.arange(s) + 0.5) / s - 0.5
    xs, ys = np.meshgrid(np.arange(camera.width, dtype=np.float64), np.arange(camera.height, dtype=np.float64))
    px = np.concatenate([np.stack([xs.ravel() + dx, ys.ravel() + dy], axis=1) for dy in offs for dx in offs])
    return camera.unproject(px).astype(np.float32)


def texture(pattern: Pattern, px_per_m: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(grey texture, board-frame position in metres of its texel (0, 0)) with a white margin."""
    px_per_m = px_per_m or PX_PER_M
    sq = pattern.square_m
    if pattern.kind == "charuco":
        import cv2

        w, h = int(round(pattern.cols * sq * px_per_m)), int(round(pattern.rows * sq * px_per_m))
        margin = int(round(sq * px_per_m))
        img = pattern.charuco_board().generateImage((w + 2 * margin, h + 2 * margin), marginSize=margin)
        return img, np.array([-margin / px_per_m, -margin / px_per_m])  # origin: the board's outer corner
    n = int(round(sq * px_per_m))
    cells = (np.add.outer(np.arange(pattern.rows + 2), np.arange(pattern.cols + 2)) % 2).astype(np.uint8)
    cells[0, :] = cells[-1, :] = cells[:, 0] = cells[:, -1] = 1  # a white square of margin all round
    img = np.kron(cells, np.ones((n, n), np.uint8)) * 255
    return img, np.array([-2 * sq, -2 * sq])  # origin: the first inner corner, one square in


def render_view(camera: CameraModel, pattern: Pattern, R_cam_board: np.ndarray, t_cam_board: np.ndarray,
                rng: np.random.Generator | None = None, noise_std: float = 1.5) -> np.ndarray:
    """Grey uint8 view of the pattern with camera-frame point = R_cam_board @ board point + t."""
    tex, origin = _cached_texture(pattern)
    ppm = PX_PER_M
    d = _rays(camera) @ R_cam_board.astype(np.float32)  # rays in the board frame (R^T d)
    o = (-R_cam_board.T @ t_cam_board).astype(np.float32)  # camera centre in the board frame
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = -o[2] / d[:, 2]
    hit = lam > 0
    x = o[0] + lam * d[:, 0]
    y = o[1] + lam * d[:, 1]
    u = np.floor((x - origin[0]) * ppm).astype(np.int64, copy=False)
    v = np.floor((y - origin[1]) * ppm).astype(np.int64, copy=False)
    inside = hit & (u >= 0) & (v >= 0) & (u < tex.shape[1]) & (v < tex.shape[0])
    val = np.full(len(d), BACKGROUND, np.float32)
    val[inside] = tex[v[inside], u[inside]]
    img = val.reshape(SUPERSAMPLE * SUPERSAMPLE, camera.height, camera.width).mean(axis=0)
    if rng is not None and noise_std > 0:
        img = img + rng.normal(0.0, noise_std, img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


@lru_cache(maxsize=4)
def _cached_texture(pattern: Pattern):
    return texture(pattern)


def _rotation(rx: float, ry: float, rz: float) -> np.ndarray:
    import cv2

    return cv2.Rodrigues(np.array([rx, ry, rz]))[0]


def poses(camera: CameraModel, pattern: Pattern, n: int, seed: int, fill=(0.3, 0.6), max_tilt_deg: float = 40.0):
    """n seeded (R, t) whose whole board lies in the image: centres spread over a 3 x 3 grid of the
    image, the board covering `fill` of the image width, tilted up to `max_tilt_deg`."""
    rng = np.random.default_rng(seed)
    tex, origin = _cached_texture(pattern)
    x0, y0 = origin
    x1, y1 = origin + np.array([tex.shape[1], tex.shape[0]]) / PX_PER_M
    outline = np.array([[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]], np.float64)  # with its margin
    centre = outline.mean(axis=0)
    width_m = x1 - x0
    out = []
    k = 0
    while len(out) < n:
        k += 1
        assert k < 100 * n, "no pose fits the image"
        gx, gy = (len(out) % 3, (len(out) // 3) % 3)
        u = camera.width * (0.2 + 0.3 * gx + rng.uniform(-0.08, 0.08))
        v = camera.height * (0.2 + 0.3 * gy + rng.uniform(-0.08, 0.08))
        tilt = math.radians(max_tilt_deg)
        R = _rotation(rng.uniform(-tilt, tilt), rng.uniform(-tilt, tilt), rng.uniform(-math.pi, math.pi))
        z = camera.fx * width_m / (camera.width * rng.uniform(*fill))
        ray = np.array([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0])
        t = z * ray - R @ centre
        px = camera.project((R @ outline.T).T + t)
        margin = 6
        if np.all(np.isfinite(px)) and np.all(px >= margin) and np.all(px[:, 0] <= camera.width - 1 - margin) \
                and np.all(px[:, 1] <= camera.height - 1 - margin):
            out.append((R, t))
    return out
