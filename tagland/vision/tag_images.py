"""Official AprilTag images and printed board textures.

OpenCV's aruco DICT_APRILTAG_36h11 markers carry the same codes as AprilTag's tag36h11, but
`generateImageMarker` draws them rotated by 180 degrees relative to the official AprilTag
images (the ones AprilTag decodes as upright, corners BL, BR, TR, TL). So the official image is
OpenCV's marker rotated 180 degrees, padded with a one-cell white quiet zone: 10 x 10 cells,
the black border being the middle 8 x 8 (the tag's size is the black border's edge).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from tagland.vision.board import Board

BLACK = 25  # printed black, grey levels
WHITE = 240  # printed white (quiet zone and white cells)
BOARD_GREY = 200  # the board's own light colour

CELLS = 10  # tag36h11 image side in cells, with the white quiet zone
BORDER_CELLS = 8  # the black border's side in cells (what `size_m` measures)


@lru_cache(maxsize=1024)
def tag_image(tag_id: int, family: str = "tag36h11") -> np.ndarray:
    """The official 10x10 image (uint8, 0 = black, 255 = white) of one tag, quiet zone included."""
    import cv2

    if family != "tag36h11":
        raise ValueError(f"unsupported tag family {family!r}")
    d = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    n = d.bytesList.shape[0]
    if not 0 <= tag_id < n:
        raise ValueError(f"tag36h11 has ids 0..{n - 1}, got {tag_id}")
    marker = cv2.aruco.generateImageMarker(d, int(tag_id), BORDER_CELLS, borderBits=1)
    img = np.pad(np.rot90(marker, 2), 1, constant_values=255)
    img.setflags(write=False)
    return img


def board_texture(board: Board, px_per_m: float, *, black: int = BLACK, white: int = WHITE,
                  board_grey: int = BOARD_GREY) -> np.ndarray:
    """The board as printed, seen from above with board +x up: uint8 (rows, cols).

    Texture pixel (col u, row v), edge coordinates: u = (y + W/2) * px_per_m,
    v = (L/2 - x) * px_per_m (board frame x forward, y right). Tags are drawn with nearest
    neighbour; draw at high `px_per_m` and downsample (INTER_AREA) for smaller levels.
    """
    import cv2

    rows = max(1, int(round(board.length_m * px_per_m)))
    cols = max(1, int(round(board.width_m * px_per_m)))
    tex = np.full((rows, cols), board_grey, np.uint8)
    lut = np.where(np.arange(256) > 127, white, black).astype(np.uint8)
    for t in board.tags:
        img = lut[tag_image(t.tag_id, board.family)]
        cell = t.size_m / BORDER_CELLS * px_per_m  # one cell in texture pixels
        u0 = (t.center_xy[1] + board.width_m / 2.0) * px_per_m - CELLS / 2.0 * cell  # edge coords
        v0 = (board.length_m / 2.0 - t.center_xy[0]) * px_per_m - CELLS / 2.0 * cell
        # pixel-centre convention: dst = (src + 0.5) * cell + origin_edge - 0.5
        A = np.array([[cell, 0.0, 0.5 * cell + u0 - 0.5], [0.0, cell, 0.5 * cell + v0 - 0.5]])
        cv2.warpAffine(img, A, (cols, rows), dst=tex, flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_TRANSPARENT)
    return tex
