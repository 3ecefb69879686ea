"""The paper's N x N image matrix (eq. 2-4): which cell holds a point, and a cell's corners.

Coordinates: points are in OpenCV pixel convention (centre of the top-left pixel is (0, 0)), so
the frame spans [-0.5, W - 0.5] x [-0.5, H - 0.5]. The matrix is laid on that span: with
Col = W / N and Row = H / N (eq. 2-3; the paper prints "pixel width" for the row, it means the
height), cell (i, j) -- i the column, j the row -- covers the half-open box
[Col*i - 0.5, Col*(i+1) - 0.5) x [Row*j - 0.5, Row*(j+1) - 0.5) (eq. 4 shifted by the half
pixel). Cells are half-open so every point of the frame is in exactly one cell; the last
column/row also take the frame's far edge. This makes the grid symmetric: the image centre
((W-1)/2, (H-1)/2) is in the centre cell for odd N, and mirrored points get mirrored cells.
W and H need not be multiples of N.
"""

from __future__ import annotations

import math

Cell = tuple[int, int]


def _check(width: int, height: int, n: int) -> None:
    if n < 1:
        raise ValueError(f"grid size must be >= 1, got {n}")
    if width < 1 or height < 1:
        raise ValueError(f"frame size must be positive, got {width}x{height}")


def cell_of(x: float, y: float, width: int, height: int, n: int = 11) -> Cell | None:
    """The cell (i column, j row) holding pixel point (x, y), or None if it is outside the frame."""
    _check(width, height, n)
    u, v = x + 0.5, y + 0.5  # edge coordinates: the frame spans [0, W] x [0, H]
    if not (math.isfinite(u) and math.isfinite(v)) or not (0.0 <= u <= width and 0.0 <= v <= height):
        return None
    return _index(u, width / n, n), _index(v, height / n, n)


def _index(u: float, step: float, n: int) -> int:
    # floor(u / step), nudged so it agrees exactly with the corners cell_corners() reports
    k = int(u // step)
    if k + 1 < n and step * (k + 1) <= u:
        k += 1
    elif k > 0 and step * k > u:
        k -= 1
    return min(k, n - 1)


def cell_corners(i: int, j: int, width: int, height: int, n: int = 11) -> tuple[tuple[float, float], ...]:
    """Eq. 4: corners TL, TR, BR, BL of cell (i, j), in OpenCV pixel convention."""
    _check(width, height, n)
    if not (0 <= i < n and 0 <= j < n):
        raise ValueError(f"cell ({i}, {j}) is outside a {n}x{n} grid")
    col, row = width / n, height / n
    x0, x1 = col * i - 0.5, col * (i + 1) - 0.5
    y0, y1 = row * j - 0.5, row * (j + 1) - 0.5
    return (x0, y0), (x1, y0), (x1, y1), (x0, y1)


def line_positions(length: int, n: int = 11) -> list[float]:
    """Pixel positions (OpenCV convention) of the n - 1 inner grid lines along one image axis."""
    return [length * k / n - 0.5 for k in range(1, n)]
