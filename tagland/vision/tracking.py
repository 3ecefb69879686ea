"""Tracking detector: search a region of interest around where the tags should be, full frame only
to (re)acquire.

Prediction: with a board, the homography board -> image of the last frame's detections places
every board tag (also the ones not seen yet), shifted by the image motion of the tags between the
last two frames (constant velocity). The region is the box around those predicted tags plus a
margin; its decimation is chosen so the smallest predicted tag keeps >= `min_decimated_px` pixels
after decimation (AprilTag stops finding quads below ~11 px: measured on rendered frames, the
0.5 m tag at 8 m -- 12.8 px -- is found in 100 % of frames at quad_decimate 1, 47 % at 1.5 and
3 % at 2). So the full-frame (acquisition) search runs at quad_decimate 1 by default, and the
ROI search finds what it would find, for a fraction of its cost.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from tagland.types import Detection
from tagland.vision.board import Board
from tagland.vision.detector import TagDetector, sort_detections

DECIMATIONS = (1.0, 1.5, 2.0, 3.0, 4.0)


class FrameOnDemand(Protocol):
    """A frame rendered only as far as it is read (a batch trial's: nothing but this detector reads it)."""

    shape: tuple[int, int]  # (rows, columns) of the whole frame

    def top_left(self, x1: int, y1: int) -> np.ndarray:
        """An image whose rows [0:y1] and columns [0:x1] are the frame's (it may hold more)."""

    def full(self) -> np.ndarray:
        """The whole frame."""


class TrackingDetector:
    def __init__(self, board: Board | None, decimate: float = 1.0, refine_edges: bool = True, nthreads: int = 1,
                 margin_px: float = 16.0, margin_frac: float = 0.5, min_decimated_px: float = 16.0,
                 full_every: int = 0, max_roi_fraction: float = 0.6, acquire_every: int = 1) -> None:
        """decimate: full-frame (acquisition) quad_decimate. full_every: also run a full-frame
        search every N frames (0 = never, only when the ROI finds nothing; without a board 30).
        acquire_every: with nothing to track, search the full frame on every Nth call only (1: every
        call; the video overlay uses 3, the pilot's 10 Hz, as its full-frame searches find nothing
        during the climb and cost ~10 ms each)."""
        self.board = board
        self.decimate = float(decimate)
        self.refine_edges = refine_edges
        self.nthreads = nthreads
        self.margin_px = margin_px
        self.margin_frac = margin_frac
        self.min_decimated_px = min_decimated_px
        self.full_every = full_every if (board is not None or full_every) else 30
        self.max_roi_fraction = max_roi_fraction
        self.acquire_every = max(1, int(acquire_every))
        self._dets: dict[float, TagDetector] = {}
        # every board tag's corners, homogeneous board-plane coordinates (x, y, 1): placed by the homography
        self._board_corners_h = [] if board is None else [np.c_[board.corners_board(tid)[:, :2], np.ones(4)]
                                                          for tid in board.ids]
        self._full = self._detector(self.decimate)
        self.reset()

    def reset(self) -> None:
        self._last: list[Detection] = []
        self._last_t: float | None = None
        self._velocity = np.zeros(2)  # px per second (or per frame when no time is given)
        self._frame = 0
        self._untracked = 0  # calls since the last one that found something
        self.last_mode = "none"  # "roi", "full", or "roi+full": what the last call did (for stats)
        self.last_roi: tuple[int, int, int, int] | None = None

    def _detector(self, d: float) -> TagDetector:
        if d not in self._dets:
            self._dets[d] = TagDetector(self.board, decimate=d, refine_edges=self.refine_edges, nthreads=self.nthreads)
        return self._dets[d]

    # -- prediction ---------------------------------------------------------------------------------

    def _predicted_quads(self, shift: np.ndarray) -> list[np.ndarray]:
        quads = [np.asarray(d.corners) for d in self._last]
        if self.board is not None:
            import cv2

            obj = np.concatenate([self.board.corners_board(d.tag_id)[:, :2] for d in self._last])
            img = np.concatenate(quads)
            H, _ = cv2.findHomography(obj, img, 0)
            if H is not None:
                quads = []
                for p in self._board_corners_h:
                    p = p @ H.T
                    if np.all(p[:, 2] > 1e-9):
                        quads.append(p[:, :2] / p[:, 2:3])
        return [q + shift for q in quads]

    def _roi(self, shape, dt: float):
        h, w = shape
        shift = self._velocity * dt
        quads = self._predicted_quads(shift)
        if not quads:
            return None
        sides = np.stack(quads)  # (tags, 4 corners, 2): each tag's mean side length
        widths = np.linalg.norm(sides - sides[:, [1, 2, 3, 0]], axis=2).mean(axis=1).tolist()
        inside = [wd for q, wd in zip(quads, widths) if np.all((q >= -0.5) & (q <= [w - 0.5, h - 0.5]))]
        smallest = min(inside) if inside else min(widths)
        pts = np.concatenate(quads)
        margin = self.margin_px + self.margin_frac * max(widths) + float(np.linalg.norm(shift))
        x0, y0 = np.floor(pts.min(axis=0) - margin).astype(int)
        x1, y1 = np.ceil(pts.max(axis=0) + margin).astype(int) + 1
        x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
        if x1 - x0 < 8 or y1 - y0 < 8:
            return None
        dec = max([d for d in DECIMATIONS if smallest / d >= self.min_decimated_px], default=1.0)
        return (x0, y0, x1, y1), dec

    # -- detection ----------------------------------------------------------------------------------

    def detect(self, gray: np.ndarray | FrameOnDemand, t: float | None = None) -> list[Detection]:
        """Detections of one frame (same conventions as TagDetector.detect). `t`: capture time, s.
        `gray` may be a FrameOnDemand: a region search then renders no more than the frame's top-left
        part that holds the region."""
        self._frame += 1
        dt = 1.0 if t is None or self._last_t is None else max(t - self._last_t, 0.0)
        found: list[Detection] = []
        self.last_mode, self.last_roi = "full", None
        periodic = self.full_every > 0 and self._frame % self.full_every == 0
        roi = self._roi(gray.shape[:2], dt) if self._last and not periodic else None
        if roi is not None:
            (x0, y0, x1, y1), dec = roi
            h, w = gray.shape[:2]
            if (x1 - x0) * (y1 - y0) > self.max_roi_fraction * w * h:
                x0, y0, x1, y1 = 0, 0, w, h  # the crop would save little: whole frame, ROI decimation
            self.last_roi = (x0, y0, x1, y1)
            img = gray if isinstance(gray, np.ndarray) else gray.top_left(x1, y1)
            found = self._detector(dec).detect_raw(img[y0:y1, x0:x1], (x0, y0))
            self.last_mode = "roi"
        if not found and (roi is not None or self._untracked % self.acquire_every == 0):
            found = self._full.detect_raw(gray if isinstance(gray, np.ndarray) else gray.full())
            self.last_mode = "roi+full" if roi is not None else "full"
        elif not found:
            self.last_mode = "none"
        self._untracked = 0 if found else self._untracked + 1
        found = sort_detections(found)
        self._update(found, t, dt)
        return found

    def _update(self, found: list[Detection], t: float | None, dt: float) -> None:
        if found and self._last and dt > 0:
            prev = {d.tag_id: np.asarray(d.center) for d in self._last}
            moves = [np.asarray(d.center) - prev[d.tag_id] for d in found if d.tag_id in prev]
            if moves:
                self._velocity = np.mean(moves, axis=0) / dt
        elif not found:
            self._velocity = np.zeros(2)
        self._last = found
        self._last_t = t
