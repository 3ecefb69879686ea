"""Load a camera calibration file into a CameraModel.

Accepted formats (recognised by content, not by file name):
- OpenCV `cv2.FileStorage` YAML or JSON as written by OpenCV's calibration tools:
  `camera_matrix` and `distortion_coefficients` as opencv-matrix nodes, `image_width`, `image_height`;
- ROS `camera_info` YAML (`camera_calibration` / `camera_info_manager`): `image_width`,
  `image_height`, `camera_matrix: {rows, cols, data}`, `distortion_coefficients: {rows, cols, data}`.
Any problem becomes one UserError line naming the file and the problem.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tagland.errors import UserError
from tagland.quiet import quiet_stderr
from tagland.vision.camera import CameraModel

# Bounds of a real camera, so that no later projection overflows (fx = 1e308 did):
MAX_FOCAL_PX = 1e6  # fx, fy, cx, cy, px (a 640 px camera with a 1e6 px focal length sees 0.04 deg)
MAX_DISTORTION = 1e4  # |k1..k6, p1, p2, s1..s4, tx, ty|; OpenCV's rational model fits stay far below
MAX_IMAGE_PX = 65536  # image_width, image_height


def _numbers(node, name: str, where: str) -> np.ndarray:
    data = node.getNode("data")
    if data.empty() or not data.isSeq():
        raise UserError(f"{where}: '{name}' has no 'data' list")
    vals = []
    for i in range(data.size()):
        item = data.at(i)
        if not item.isReal() and not item.isInt():
            raise UserError(f"{where}: '{name}' data item {i} is not a number")
        vals.append(item.real())
    arr = np.array(vals, dtype=np.float64)
    if not np.all(np.isfinite(arr)):
        raise UserError(f"{where}: '{name}' has a non-finite value")
    return arr


def _integer(fs, name: str, where: str) -> int:
    node = fs.getNode(name)
    if node.empty():
        raise UserError(f"{where}: no {name}")
    if not (node.isInt() or node.isReal()) or not 1 <= node.real() <= MAX_IMAGE_PX or node.real() != int(node.real()):
        raise UserError(f"{where}: {name} must be an integer 1..{MAX_IMAGE_PX}")
    return int(node.real())


def _well_formed(text: str) -> bool:
    """Whether `text` is well-formed JSON or YAML, read by parsers that end on any input.

    OpenCV's own YAML parser never returns on some malformed text (an indented key, then a `""---` line, then a
    key: hypothesis found it, and cv2 4.x spun until killed), so nothing reaches it that a spec-following parser
    cannot read. Only the structure is read (`yaml.compose_all`: OpenCV's `!!opencv-matrix` tags need no
    constructor); OpenCV's `%YAML:1.0` header is not a YAML directive, so it is skipped."""
    import json

    import yaml

    body = text.lstrip()
    try:
        if body.startswith("{"):
            json.loads(body)
        else:
            if body.startswith("%YAML"):
                body = body.split("\n", 1)[1] if "\n" in body else ""
            for _ in yaml.compose_all(body, Loader=yaml.SafeLoader):
                pass
    except (ValueError, yaml.YAMLError, RecursionError):
        return False
    return True


def load_calibration(path: str | Path) -> CameraModel:
    """Read an OpenCV FileStorage (YAML/JSON) or ROS camera_info YAML calibration file."""
    import cv2

    from tagland.config.files import read_user_text

    p = Path(path)
    where = str(p)
    text = read_user_text(p, "calibration file")  # bounded, never a FIFO or a device
    if p.suffix.lower() == ".json" and not text.lstrip().startswith("{"):
        text = "{}"  # in memory OpenCV tells the format by content; a .json file must be JSON
    if not _well_formed(text):
        raise UserError(f"{where}: not an OpenCV YAML/JSON or ROS camera_info file")
    try:
        with quiet_stderr():  # OpenCV's parser prints its own complaints on stderr
            fs = cv2.FileStorage(text, cv2.FILE_STORAGE_READ | cv2.FILE_STORAGE_MEMORY)
            opened = fs.isOpened()
    except (cv2.error, SystemError):  # cv2's parser raises SystemError on some malformed files
        opened = False
    if not opened:
        raise UserError(f"{where}: not an OpenCV YAML/JSON or ROS camera_info file")
    try:
        km = fs.getNode("camera_matrix")
        if km.empty():
            raise UserError(f"{where}: no camera_matrix")
        K = _numbers(km, "camera_matrix", where)
        if K.size != 9:
            raise UserError(f"{where}: camera_matrix must have 9 values, has {K.size}")
        K = K.reshape(3, 3)
        if K[0, 0] <= 0 or K[1, 1] <= 0 or K[2, 2] != 1.0 or np.any(K[2, :2] != 0) or K[1, 0] != 0:
            raise UserError(f"{where}: camera_matrix is not a pinhole intrinsic matrix (fx, fy > 0, last row 0 0 1)")
        if np.max(np.abs(K)) > MAX_FOCAL_PX:
            raise UserError(f"{where}: camera_matrix values beyond {MAX_FOCAL_PX:g} px (fx, fy, cx, cy of a real camera)")
        dn = fs.getNode("distortion_coefficients")
        dist = np.zeros(0) if dn.empty() else _numbers(dn, "distortion_coefficients", where)
        if np.any(np.abs(dist) > MAX_DISTORTION):
            raise UserError(f"{where}: distortion_coefficients beyond +-{MAX_DISTORTION:g}")
        if dist.size not in (0, 4, 5, 8, 12, 14):
            raise UserError(f"{where}: distortion_coefficients must have 4, 5, 8, 12 or 14 values, has {dist.size}")
        model = fs.getNode("distortion_model")
        if not model.empty() and model.isString() and model.string() not in ("plumb_bob", "rational_polynomial"):
            raise UserError(f"{where}: distortion_model '{model.string()}' is not supported (plumb_bob, rational_polynomial)")
        width = _integer(fs, "image_width", where)
        height = _integer(fs, "image_height", where)
    except (cv2.error, SystemError) as exc:
        raise UserError(f"{where}: unreadable calibration ({' '.join(str(exc).split())[:120]})") from None
    finally:
        fs.release()
    return CameraModel(width, height, K, dist)
