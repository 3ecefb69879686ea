"""The 11x11 matrix (paper eq. 2-4)."""

import math

from hypothesis import given
from hypothesis import strategies as st

from tagland.vision.grid import cell_corners, cell_of, line_positions


def test_centre_of_a_640x480_frame_is_cell_5_5():
    assert cell_of(319.5, 239.5, 640, 480) == (5, 5)


def test_corners_of_the_frame():
    assert cell_of(-0.5, -0.5, 640, 480) == (0, 0)
    assert cell_of(639.5, 479.5, 640, 480) == (10, 10)
    assert cell_of(0, 479, 640, 480) == (0, 10)
    assert cell_of(639, 0, 640, 480) == (10, 0)


def test_outside_the_frame_is_none():
    for x, y in [(-0.6, 10), (10, -0.6), (640, 10), (10, 480), (math.nan, 1), (math.inf, 1)]:
        assert cell_of(x, y, 640, 480) is None


def test_border_points_belong_to_the_next_cell():
    col = 640 / 11
    x_border = col * 3 - 0.5
    assert cell_of(x_border, 100, 640, 480)[0] == 3
    assert cell_of(x_border - 1e-9, 100, 640, 480)[0] == 2


def test_eq4_corners_for_cell_1_0():
    tl, tr, br, bl = cell_corners(1, 0, 640, 480)
    assert math.isclose(tl[0], 640 / 11 - 0.5) and math.isclose(tl[1], -0.5)
    assert math.isclose(br[0], 2 * 640 / 11 - 0.5) and math.isclose(br[1], 480 / 11 - 0.5)


def test_frame_not_a_multiple_of_n():
    # 100 px in 11 cells: every pixel lands in a cell, and all cells are used
    cells = {cell_of(x, 0, 100, 100)[0] for x in range(100)}
    assert cells == set(range(11))
    assert len(line_positions(100)) == 10


@given(
    st.integers(1, 4000), st.integers(1, 4000), st.integers(1, 31),
    st.floats(0, 1), st.floats(0, 1),
)
def test_every_point_is_in_its_cell_and_mirrors_to_the_mirrored_cell(w, h, n, fx, fy):
    x, y = fx * w - 0.5, fy * h - 0.5
    i, j = cell_of(x, y, w, h, n)
    tl, _, br, _ = cell_corners(i, j, w, h, n)
    assert tl[0] - 1e-6 <= x <= br[0] + 1e-6 and tl[1] - 1e-6 <= y <= br[1] + 1e-6
    mi, mj = cell_of(w - 1 - x, h - 1 - y, w, h, n)
    # mirrored point: mirrored cell, or its neighbour when the point sits exactly on a border
    assert abs(mi - (n - 1 - i)) <= 1 and abs(mj - (n - 1 - j)) <= 1
