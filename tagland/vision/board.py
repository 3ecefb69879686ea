"""The landing board: which tags, how large, where on the board.

Board ("deck") frame: origin at the board centre on its top surface, x forward along the board's
length (the rover's heading), y right, z down (into the deck). Tags are printed with their top
edge towards board +x, so a tag's printed TL corner is at (+s/2, -s/2) from its centre.

Default board (paper: 3 m x 1 m, one large and one small tag36h11 tag). With the default camera
(fx = 205.46 px) a tag of edge S at height h is Pw = fx * S / h pixels wide. Sizes chosen so the
paper's thresholds fall where the paper puts them:
- large tag id 0, 0.50 m at the board centre: the 77 px rate switch is at h = 205.46*0.5/77 =
  1.33 m (the fast final descent "as the H480 draws close") and the 100 px LAND trigger at
  1.03 m (LAND "once the vertical distance to the rover is 0.5-1 m", paper section 5); at the 8 m
  search altitude it is 12.8 px, detectable by AprilTag at quad_decimate 1;
- small tag id 1, 0.15 m at (+0.45, 0): 100 px at 0.31 m, so it stays in view and large enough for
  the last metre, after the large tag has overflowed the frame.
The board centre (the origin) is the landing target.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from tagland.config import load_config_file, validate
from tagland.config.vision import BoardConfig


@dataclass(frozen=True)
class BoardTag:
    tag_id: int
    size_m: float  # black-border edge length
    center_xy: tuple[float, float]  # board frame (x forward, y right), metres


@dataclass(frozen=True)
class Board:
    family: str
    tags: tuple[BoardTag, ...]
    length_m: float
    width_m: float

    # cached (the board is immutable): the pose, the tracking and the detector ask on every frame
    @cached_property
    def ids(self) -> tuple[int, ...]:
        return tuple(t.tag_id for t in self.tags)

    def tag(self, tag_id: int) -> BoardTag:
        for t in self.tags:
            if t.tag_id == tag_id:
                return t
        raise KeyError(f"tag {tag_id} is not on the board")

    def has(self, tag_id: int) -> bool:
        return tag_id in self.ids

    def corners_board(self, tag_id: int) -> np.ndarray:
        """4x3 corners TL, TR, BR, BL (as printed) of a tag's black border, board frame, metres (read-only)."""
        corners = self._corners.get(tag_id)
        if corners is None:
            self.tag(tag_id)  # raises: not on the board
        return corners

    @cached_property
    def _corners(self) -> dict[int, np.ndarray]:
        out = {}
        for t in self.tags:
            h = t.size_m / 2.0
            x, y = t.center_xy
            c = np.array([[x + h, y - h, 0.0], [x + h, y + h, 0.0], [x - h, y + h, 0.0], [x - h, y - h, 0.0]])
            c.setflags(write=False)
            out[t.tag_id] = c
        return out

    def outline_board(self) -> np.ndarray:
        """4x3 board corners (front-left, front-right, back-right, back-left), board frame."""
        a, b = self.length_m / 2.0, self.width_m / 2.0
        return np.array([[a, -b, 0.0], [a, b, 0.0], [-a, b, 0.0], [-a, -b, 0.0]])


def board_from_config(cfg: BoardConfig) -> Board:
    tags = tuple(BoardTag(t.id, float(t.size_m), (float(t.center[0]), float(t.center[1]))) for t in cfg.tags)
    return Board(family=cfg.family, tags=tags, length_m=float(cfg.length_m), width_m=float(cfg.width_m))


def default_board() -> Board:
    return board_from_config(BoardConfig())


def load_board(path: str | Path) -> Board:
    """Read a board file (.toml or .json); any problem is one UserError naming the file."""
    return board_from_config(validate(BoardConfig, load_config_file(path), str(path)))
