"""Camera calibration from views of a chessboard or a ChArUco board (OpenCV), and its YAML file.

A pattern is counted in squares, as printed (a chessboard of 10 x 7 squares has 9 x 6 inner
corners). Object points are in the pattern's own frame (x along the columns, y along the rows,
z = 0 on the board, metres); image points in OpenCV pixel convention.

Views are kept when the pattern is found and the view is not a near-duplicate of one already
kept (the same four numbers ROS's camera_calibration compares: the pattern's centre x and y and
its size in the image, and its skew). The calibration is `cv2.calibrateCameraExtended` with the
plumb_bob model (k1, k2, p1, p2, k3); views whose error is far above the others' are dropped once
and the camera re-solved. `write_calibration` writes what `vision.calibration.load_calibration`
(and so every `--calibration` flag) reads.
"""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tagland.errors import UserError
from tagland.vision.camera import CameraModel

DUPLICATE_DISTANCE = 0.2  # L1 distance of (x, y, size, skew) below which a view adds nothing (ROS: 0.2)
OUTLIER_FACTOR = 3.0  # a view whose RMS error is above this times the median is dropped once
COVERAGE_CELLS = 4  # the image is cut into 4 x 4 cells for the coverage warning
COVERAGE_MIN = 0.75  # warn when the pattern's corners touched fewer cells than this fraction
MIN_CHARUCO_CORNERS = 8


@dataclass(frozen=True)
class Pattern:
    """`kind` chessboard or charuco; `cols` x `rows` squares of `square_m`; ChArUco markers `marker_m`."""

    kind: str
    cols: int
    rows: int
    square_m: float
    marker_m: float | None = None
    dictionary: str = "DICT_6X6_250"

    def __post_init__(self) -> None:
        if self.kind not in ("chessboard", "charuco"):
            raise UserError(f"--pattern {self.kind}: must be chessboard or charuco")
        if self.cols < 3 or self.rows < 3:
            raise UserError(f"--cols/--rows {self.cols}x{self.rows}: a pattern needs at least 3 x 3 squares")
        if not self.square_m > 0:
            raise UserError(f"--square {self.square_m}: must be > 0 (metres)")
        if self.kind == "charuco":
            if self.marker_m is None:
                raise UserError("--pattern charuco needs --marker (the marker side, metres)")
            if not 0 < self.marker_m < self.square_m:
                raise UserError(f"--marker {self.marker_m}: must be > 0 and smaller than --square {self.square_m}")
            import cv2

            if not self.dictionary.startswith("DICT_") or not hasattr(cv2.aruco, self.dictionary):
                raise UserError(f"--dictionary {self.dictionary}: not an OpenCV ArUco dictionary (e.g. DICT_6X6_250)")

    @property
    def inner_corners(self) -> tuple[int, int]:
        return self.cols - 1, self.rows - 1

    def charuco_board(self):
        import cv2

        d = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, self.dictionary))
        return cv2.aruco.CharucoBoard((self.cols, self.rows), self.square_m, self.marker_m, d)


@dataclass
class View:
    """One usable frame: where the pattern's corners are in it and on the board."""

    name: str
    image_points: np.ndarray  # N x 2 pixels
    object_points: np.ndarray  # N x 3 metres, pattern frame

    def signature(self, width: int, height: int, pattern: Pattern) -> np.ndarray:
        """(x, y, size, skew) in 0..1: centre of the corners, sqrt of their hull's area, skew."""
        import cv2

        p = self.image_points.astype(np.float32)
        hull = cv2.convexHull(p)
        size = math.sqrt(max(cv2.contourArea(hull), 0.0) / (width * height))
        x = float(p[:, 0].mean()) / width
        y = float(p[:, 1].mean()) / height
        return np.array([x, y, size, _skew(self.object_points, self.image_points)])


def _skew(obj: np.ndarray, img: np.ndarray) -> float:
    """How far from a right angle the board's x and y axes look at its centre (0 .. 1, as ROS)."""
    import cv2

    H, _ = cv2.findHomography(obj[:, :2].astype(np.float64), img.astype(np.float64))
    if H is None:
        return 0.0
    c = obj[:, :2].mean(axis=0)
    step = 0.05 * float(np.ptp(obj[:, :2], axis=0).max())
    q = np.array([[c[0], c[1], 1.0], [c[0] + step, c[1], 1.0], [c[0], c[1] + step, 1.0]]) @ H.T
    q = q[:, :2] / q[:, 2:3]
    a, b = q[1] - q[0], q[2] - q[0]
    cos = float(a @ b) / max(float(np.linalg.norm(a) * np.linalg.norm(b)), 1e-12)
    return min(1.0, 2.0 * abs(math.pi / 2 - math.acos(max(-1.0, min(cos, 1.0)))))


def find_pattern(gray: np.ndarray, pattern: Pattern, name: str = "") -> View | None:
    """The pattern's corners in a grey frame, or None when it is not (completely enough) seen."""
    import cv2

    if pattern.kind == "chessboard":
        nx, ny = pattern.inner_corners
        # the classic detector (FAST_CHECK rejects a frame without the pattern in ~1 ms) refined
        # to sub-pixel in a window a quarter of the corner spacing; FAST_CHECK also rejects some
        # steep views, which the slower sector-based detector then gets
        flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_FAST_CHECK
        found, corners = cv2.findChessboardCorners(gray, (nx, ny), flags=flags)
        if found:
            grid = corners.reshape(ny, nx, 2)
            spacing = min(np.linalg.norm(np.diff(grid, axis=0), axis=2).min(),
                          np.linalg.norm(np.diff(grid, axis=1), axis=2).min())
            win = int(max(2, min(11, spacing // 4)))
            crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-3)
            corners = cv2.cornerSubPix(gray, corners, (win, win), (-1, -1), crit)
        else:
            found, corners = cv2.findChessboardCornersSB(gray, (nx, ny), flags=cv2.CALIB_CB_NORMALIZE_IMAGE)
            if not found:
                return None
        obj = np.zeros((nx * ny, 3), np.float64)
        obj[:, :2] = np.mgrid[0:nx, 0:ny].T.reshape(-1, 2) * pattern.square_m
        return View(name, corners.reshape(-1, 2).astype(np.float64), obj)
    board = pattern.charuco_board()
    corners, ids, _, _ = cv2.aruco.CharucoDetector(board).detectBoard(gray)
    if ids is None or len(ids) < MIN_CHARUCO_CORNERS:
        return None
    obj, img = board.matchImagePoints(corners, ids)
    if obj is None or len(obj) < MIN_CHARUCO_CORNERS:
        return None
    obj = obj.reshape(-1, 3).astype(np.float64)
    if np.linalg.matrix_rank(obj[:, :2] - obj[:, :2].mean(axis=0)) < 2:
        return None  # corners on one line say nothing about the plane
    return View(name, img.reshape(-1, 2).astype(np.float64), obj)


@dataclass
class ViewPicker:
    """Keeps the usable, non-duplicate views of a stream of frames; counts what it skipped."""

    pattern: Pattern
    max_views: int = 40
    views: list[View] = field(default_factory=list)
    size: tuple[int, int] | None = None
    frames: int = 0
    no_pattern: int = 0
    duplicates: int = 0
    _signatures: list[np.ndarray] = field(default_factory=list)

    @property
    def full(self) -> bool:
        return len(self.views) >= self.max_views

    def add(self, gray: np.ndarray, name: str) -> str:
        """'kept', 'no pattern', 'duplicate' or 'full'. Frames of another size are a UserError."""
        h, w = gray.shape[:2]
        if self.size is None:
            self.size = (w, h)
        elif self.size != (w, h):
            raise UserError(f"{name}: {w}x{h}, but the first view was {self.size[0]}x{self.size[1]} "
                            "(calibrate one camera at one resolution)")
        self.frames += 1
        if self.full:
            return "full"
        view = find_pattern(gray, self.pattern, name)
        if view is None:
            self.no_pattern += 1
            return "no pattern"
        sig = view.signature(w, h, self.pattern)
        if any(float(np.abs(sig - s).sum()) < DUPLICATE_DISTANCE for s in self._signatures):
            self.duplicates += 1
            return "duplicate"
        self._signatures.append(sig)
        self.views.append(view)
        return "kept"


@dataclass
class Calibration:
    """The solved camera, how well it fits, and how sure each intrinsic is (1 sigma)."""

    camera: CameraModel
    rms_px: float
    view_errors_px: dict[str, float]
    dropped: list[str]
    std_fx_fy_cx_cy: np.ndarray  # 4
    std_dist: np.ndarray  # k1, k2, p1, p2, k3
    coverage: float  # fraction of the 4 x 4 image cells the corners touched
    uncovered: list[str]  # names of those cells, e.g. "top-left"


def _solve(views: list[View], size: tuple[int, int]):
    import cv2

    obj = [v.object_points.astype(np.float32) for v in views]
    img = [v.image_points.astype(np.float32).reshape(-1, 1, 2) for v in views]
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)
    try:
        rms, K, dist, _, _, std_in, _, per_view = cv2.calibrateCameraExtended(
            obj, img, size, None, None, flags=0, criteria=crit)
    except cv2.error as exc:
        raise UserError(f"the calibration did not converge ({' '.join(str(exc).split())[:100]})") from None
    return float(rms), K, dist.reshape(-1), std_in.reshape(-1), per_view.reshape(-1)


def calibrate(views: list[View], size: tuple[int, int], min_views: int = 6) -> Calibration:
    """Solve K and plumb_bob distortion; drop outlier views once. UserError when too few views."""
    if len(views) < min_views:
        raise UserError(f"only {len(views)} usable view(s) of the pattern, need at least {min_views} "
                        "(move the board through the whole image, tilted, near and far)")
    rms, K, dist, std, per_view = _solve(views, size)
    limit = OUTLIER_FACTOR * float(np.median(per_view))
    dropped = [v.name for v, e in zip(views, per_view) if e > limit]
    if dropped and len(views) - len(dropped) >= min_views:
        views = [v for v, e in zip(views, per_view) if e <= limit]
        rms, K, dist, std, per_view = _solve(views, size)
    else:
        dropped = []
    coverage, uncovered = _coverage(views, size)
    W, H = size
    return Calibration(CameraModel(W, H, K, dist[:5]), rms, {v.name: float(e) for v, e in zip(views, per_view)},
                       dropped, std[:4], std[4:9], coverage, uncovered)


def _coverage(views: list[View], size: tuple[int, int]) -> tuple[float, list[str]]:
    n = COVERAGE_CELLS
    W, H = size
    hit = np.zeros((n, n), bool)
    for v in views:
        ix = np.clip((v.image_points[:, 0] / W * n).astype(int), 0, n - 1)
        iy = np.clip((v.image_points[:, 1] / H * n).astype(int), 0, n - 1)
        hit[iy, ix] = True
    rows = ["top", "upper-middle", "lower-middle", "bottom"]
    cols = ["left", "centre-left", "centre-right", "right"]
    return float(hit.mean()), [f"{rows[j]}-{cols[i]}" for j in range(n) for i in range(n) if not hit[j, i]]


def write_calibration(path: str | Path, result: Calibration, pattern: Pattern) -> Path:
    """OpenCV FileStorage YAML (or JSON for a .json name), written whole or not at all."""
    import cv2

    path = Path(path)
    suffix = path.suffix.lower() if path.suffix.lower() in (".yaml", ".yml", ".json") else ".yaml"
    parent = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=parent)
        os.close(fd)
    except OSError as exc:
        raise UserError(f"--out {path}: cannot write in {parent} ({exc.strerror})") from None
    try:
        cam = result.camera
        fs = cv2.FileStorage(tmp, cv2.FILE_STORAGE_WRITE)
        fs.write("image_width", cam.width)
        fs.write("image_height", cam.height)
        fs.write("camera_matrix", np.asarray(cam.K))
        fs.write("distortion_model", "plumb_bob")
        fs.write("distortion_coefficients", np.asarray(cam.dist).reshape(1, -1))
        fs.write("avg_reprojection_error", result.rms_px)
        fs.write("nr_of_frames", len(result.view_errors_px))
        fs.write("pattern", f"{pattern.kind} {pattern.cols}x{pattern.rows} squares of {pattern.square_m:g} m")
        fs.release()
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
