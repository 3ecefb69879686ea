"""The board's other tags as the proof that a track is the board, not a copy of its largest tag on the ground.

    confirm = BoardConfirm(board, min_px, misses)
    confirm.frame(detections, size) -> Seen.CONFIRMED | Seen.MISSED | Seen.UNKNOWN, and counts it for the track
    confirm.decoy                   -> the largest tag was seen without the others where they had to be seen,
                                       `misses` frames in a row: the track is a lone tag (a decoy), not the board
    confirm.confirmed               -> this track has shown another board tag at least once
    confirm.new_track()             -> forget the counts (a new acquisition)

A decoy carrying the board's largest tag (`decoy_tags` >= 2 puts one on the ground) is, frame by frame, the board:
same id, same size, so the same pose. What it lacks is the board's other tags at their known offsets. Where one
of them would be resolvable (its projected width at least `min_px` and the whole of it inside the image with a
margin), a frame of the board shows it; a frame without it counts a miss. Where it projects is found from the
largest tag's own four corners: the board plane -> image homography maps the other tag's corners, so neither the
camera model nor the height enters, and the test follows the real pixel sizes (blur, distance, a tilted view).
Pure: the board's geometry comes from its BoardConfig, the frame from the detections.
"""

from __future__ import annotations

from enum import Enum

import numpy as np

from tagland.config.vision import BoardConfig

EDGE_MARGIN_PX = 4.0  # a tag this close to the image border may be cut by it: not counted as must-be-seen


class Seen(str, Enum):
    CONFIRMED = "confirmed"  # another board tag was seen with the largest one
    MISSED = "missed"  # the largest alone, where another had to be seen
    UNKNOWN = "unknown"  # nothing to judge: the largest not seen, or the others too small or out of the image


def _corners(size: float, cx: float, cy: float) -> np.ndarray:
    """4x2 board-plane corners TL, TR, BR, BL as printed (x forward, y right), as tagland.vision.board."""
    h = size / 2.0
    return np.array([[cx + h, cy - h], [cx + h, cy + h], [cx - h, cy + h], [cx - h, cy - h]])


def homography(src: np.ndarray, dst: np.ndarray) -> np.ndarray | None:
    """The 3x3 plane -> image homography through four point pairs (src, dst: 4x2), or None if degenerate."""
    A, b = [], []
    for (x, y), (u, v) in zip(src, dst):
        A.append([x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y])
        A.append([0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y])
        b += [u, v]
    A, b = np.asarray(A), np.asarray(b)
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
        return None
    try:
        h = np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        return None  # three corners on a line: no plane
    return np.append(h, 1.0).reshape(3, 3) if np.all(np.isfinite(h)) else None


def project(H: np.ndarray, pts: np.ndarray) -> np.ndarray | None:
    q = np.c_[pts, np.ones(len(pts))] @ H.T
    if np.any(q[:, 2] <= 1e-9):
        return None  # behind the camera
    return q[:, :2] / q[:, 2:3]


def _width(px: np.ndarray) -> float:
    return float(np.mean(np.linalg.norm(px - np.roll(px, -1, axis=0), axis=1)))


class BoardConfirm:
    def __init__(self, board: BoardConfig, min_px: float, misses: int) -> None:
        anchor = max(board.tags, key=lambda t: t.size_m)
        self.anchor_id = anchor.id
        self._anchor = _corners(anchor.size_m, *anchor.center)
        self._others = {t.id: _corners(t.size_m, *t.center) for t in board.tags if t.id != anchor.id}
        self.min_px, self.misses = min_px, misses
        self.new_track()

    def new_track(self) -> None:
        self.run = 0  # frames missed in a row
        self.confirmed = False
        self.expected = 0  # frames of this track where another tag had to be seen

    @property
    def decoy(self) -> bool:
        return self.run >= self.misses

    def judge(self, detections, size) -> Seen:
        """What this frame says, without counting it."""
        ids = {int(d.tag_id) for d in detections}
        if ids & set(self._others):
            return Seen.CONFIRMED
        anchors = [d for d in detections if int(d.tag_id) == self.anchor_id]
        if len(anchors) != 1 or not self._others:
            return Seen.UNKNOWN  # none, or two copies of the largest tag in one frame: nothing to judge alone
        try:
            img = np.asarray(anchors[0].corners, dtype=float).reshape(4, 2)
            w, h = float(size[0]), float(size[1])
        except (TypeError, ValueError, IndexError):
            return Seen.UNKNOWN
        H = homography(self._anchor, img)
        if H is None:
            return Seen.UNKNOWN
        for corners in self._others.values():
            px = project(H, corners)
            if px is None or not np.all(np.isfinite(px)):
                continue
            inside = (np.all(px >= EDGE_MARGIN_PX) and np.all(px[:, 0] <= w - EDGE_MARGIN_PX)
                      and np.all(px[:, 1] <= h - EDGE_MARGIN_PX))
            if inside and _width(px) >= self.min_px:
                return Seen.MISSED
        return Seen.UNKNOWN

    def frame(self, detections, size) -> Seen:
        seen = self.judge(detections, size)
        if seen is Seen.CONFIRMED:
            self.run, self.confirmed = 0, True
        elif seen is Seen.MISSED:
            self.run += 1
        if seen is not Seen.UNKNOWN:
            self.expected += 1
        return seen

    def commit_ok(self) -> bool:
        """A commit may rest on this track: it showed another board tag, or none ever had to be seen."""
        return self.confirmed or self.expected == 0
