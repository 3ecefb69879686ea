"""AprilTag detection (pyapriltags, the AprilTag 3 core) in tagland's conventions.

AprilTag reports corners in its own pixel convention (pixel centre at +0.5) and in the order
BL, BR, TR, TL of the official (upright) tag image. Detections here are in OpenCV pixel
convention (top-left pixel centre = (0, 0)) with corners TL, TR, BR, BL as printed, which is the
order IPPE_SQUARE / `Board.corners_board` use.
"""

from __future__ import annotations

import functools
import threading

import numpy as np

from tagland.config.vision import DECODE_SHARPENING
from tagland.types import Detection
from tagland.vision.board import Board

APRILTAG_PIXEL_OFFSET = 0.5  # AprilTag coordinate = OpenCV coordinate + 0.5
APRILTAG_TO_PRINTED = [3, 2, 1, 0]  # BL, BR, TR, TL -> TL, TR, BR, BL


def pixel_width(corners: np.ndarray) -> float:
    """Mean side length of a 4x2 quad, pixels (the paper's Pw)."""
    c = np.asarray(corners, dtype=np.float64)
    return float(np.mean(np.linalg.norm(c - c[[1, 2, 3, 0]], axis=1)))


def from_apriltag(r, offset_xy: tuple[float, float] = (0.0, 0.0), scale: float = 1.0,
                  board: Board | None = None, family: str = "tag36h11") -> Detection:
    """Convert one pyapriltags result found in a (possibly cropped/scaled) image to a Detection."""
    ox, oy = offset_xy
    c = (np.asarray(r.corners, dtype=np.float64)[APRILTAG_TO_PRINTED] - APRILTAG_PIXEL_OFFSET)
    c = (c + 0.5) / scale - 0.5 + np.array([ox, oy])
    ctr = (np.asarray(r.center, dtype=np.float64) - APRILTAG_PIXEL_OFFSET + 0.5) / scale - 0.5 + np.array([ox, oy])
    c.setflags(write=False)
    size = board.tag(int(r.tag_id)).size_m if board is not None and board.has(int(r.tag_id)) else None
    return Detection(
        tag_id=int(r.tag_id),
        corners=c,
        center=(float(ctr[0]), float(ctr[1])),
        pixel_width=pixel_width(c),
        decision_margin=float(r.decision_margin),
        hamming=int(r.hamming),
        family=family,
        tag_size_m=size,
    )


class TagDetector:
    """Full-frame detector. With a board, only the board's ids are reported (with their size)."""

    def __init__(self, board: Board | None = None, decimate: float = 2.0, refine_edges: bool = True,
                 nthreads: int = 1, decode_sharpening: float = DECODE_SHARPENING, max_hamming: int = 2) -> None:
        self.board = board
        self.family = board.family if board is not None else "tag36h11"
        self.decimate = float(decimate)
        self.refine_edges = bool(refine_edges)
        self.max_hamming = int(max_hamming)
        self._det, self._lock = _shared_detector(self.family, int(nthreads), int(self.refine_edges),
                                                 float(decode_sharpening))

    def detect_raw(self, gray: np.ndarray, offset_xy: tuple[float, float] = (0.0, 0.0)) -> list[Detection]:
        """Detect in `gray` (a crop whose top-left pixel is at `offset_xy` of the full frame)."""
        img = np.ascontiguousarray(gray, dtype=np.uint8)
        if img.ndim != 2:
            raise ValueError(f"detector needs a grey HxW uint8 image, got shape {img.shape}")
        if img.shape[0] < 8 or img.shape[1] < 8:
            return []
        with self._lock:  # the C detector is shared: set this detector's decimation for the call
            self._det.tag_detector_ptr.contents.quad_decimate = self.decimate
            found = self._det.detect(img)
        out = []
        for r in found:
            if r.hamming > self.max_hamming:
                continue
            if self.board is not None and not self.board.has(int(r.tag_id)):
                continue
            out.append(from_apriltag(r, offset_xy, 1.0, self.board, self.family))
        return out

    def detect(self, gray: np.ndarray) -> list[Detection]:
        """Detections of one grey uint8 HxW frame, sorted by id then position."""
        return sort_detections(self.detect_raw(gray))


@functools.lru_cache(maxsize=None)
def _shared_detector(family: str, nthreads: int, refine_edges: int, decode_sharpening: float):
    """One pyapriltags Detector per setting, for the whole process, with the lock that guards it.

    Building one costs ~60 ms (the family's decode table); a flight uses up to five decimations
    and a batch worker flies hundreds of flights. Only quad_decimate differs between the users of
    one detector, and it is a plain field of the C detector that every call sets.
    """
    from pyapriltags import Detector

    det = Detector(families=family, nthreads=nthreads, quad_decimate=1.0, quad_sigma=0.0,
                   refine_edges=refine_edges, decode_sharpening=decode_sharpening)
    return det, threading.Lock()


def sort_detections(dets: list[Detection]) -> list[Detection]:
    return sorted(dets, key=lambda d: (d.tag_id, d.center[1], d.center[0]))


def to_gray(image: np.ndarray) -> np.ndarray:
    """BGR/BGRA/grey image -> grey uint8."""
    import cv2

    if image.ndim == 2:
        return image if image.dtype == np.uint8 else np.clip(image, 0, 255).astype(np.uint8)
    if image.shape[2] == 4:
        return cv2.cvtColor(image, cv2.COLOR_BGRA2GRAY)
    return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
