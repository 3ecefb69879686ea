"""Matrix law (eq. 9-10, Figure 4): values, signs, scaling, generalisation to other N."""

import math

import pytest

from tagland.control.matrix_law import axis_command, command_for_cell, command_table
from tagland.vision.grid import cell_of


@pytest.mark.parametrize("profile", ["linear", "table"])
def test_corner_and_centre_cells(profile):
    # (i column, j row) -> (pitch, roll), body FRD, positive pitch = nose up
    assert command_for_cell(0, 0, profile=profile) == pytest.approx((-30.0, -30.0))  # ahead-left
    assert command_for_cell(5, 5, profile=profile) == (0.0, 0.0)
    assert command_for_cell(10, 10, profile=profile) == pytest.approx((30.0, 30.0))  # behind-right
    assert command_for_cell(0, 10, profile=profile) == pytest.approx((30.0, -30.0))  # behind-left


def test_linear_is_eq_9_10_in_every_cell():
    for i in range(11):
        for j in range(11):
            pitch, roll = command_for_cell(i, j, profile="linear")
            # eq. 9-10 with pitch following the row, roll the column, and our FRD signs
            assert pitch == pytest.approx((j - 5) / 10 * 60)
            assert roll == pytest.approx((i - 5) / 10 * 60)


def test_table_is_figure_4_levels_scaled_to_max_tilt():
    levels = [0, 0.1, 0.2, 0.3, 0.4, 0.6]
    for k in range(6):
        assert axis_command(5 + k, profile="table") == pytest.approx(levels[k] / 0.6 * 30)
        assert axis_command(5 - k, profile="table") == pytest.approx(-levels[k] / 0.6 * 30)
    assert axis_command(3, profile="table") == pytest.approx(-10.0)
    assert axis_command(3, profile="linear") == pytest.approx(-12.0)


def test_physical_signs_via_the_grid():
    # target ahead (above image centre) -> nose down; target right of centre -> right wing down
    ahead = cell_of(319.5, 50.0, 640, 480)
    right = cell_of(600.0, 239.5, 640, 480)
    pitch, roll = command_for_cell(*ahead)
    assert pitch < 0 and roll == 0
    pitch, roll = command_for_cell(*right)
    assert roll > 0 and pitch == 0


@pytest.mark.parametrize("profile", ["linear", "table"])
def test_max_tilt_scales_and_odd_symmetry(profile):
    for n in (1, 3, 7, 11, 21):
        for k in range(n):
            a = axis_command(k, size=n, profile=profile, max_tilt_deg=15.0)
            assert abs(a) <= 15.0 + 1e-12
            assert a == pytest.approx(-axis_command(n - 1 - k, size=n, profile=profile, max_tilt_deg=15.0))
        if n > 1:
            assert axis_command(n - 1, size=n, profile=profile, max_tilt_deg=15.0) == pytest.approx(15.0)
            assert axis_command((n - 1) // 2, size=n, profile=profile, max_tilt_deg=15.0) == 0.0


def test_even_size_needs_the_between_rule():
    with pytest.raises(ValueError, match="size"):
        command_for_cell(0, 0, size=10)
    cmds = [axis_command(k, size=10, center_rule="between") for k in range(10)]
    assert cmds[4] == pytest.approx(-cmds[5]) and cmds[4] < 0 < cmds[5]  # no zero cell
    assert cmds[0] == pytest.approx(-30.0) and cmds[9] == pytest.approx(30.0)


def test_bad_arguments():
    for kw in [dict(size=0), dict(profile="cubic"), dict(max_tilt_deg=90.0), dict(max_tilt_deg=math.nan)]:
        with pytest.raises(ValueError):
            command_for_cell(5, 5, **kw)


def test_out_of_range_cells_saturate():
    assert command_for_cell(-3, 99) == pytest.approx((30.0, -30.0))


def test_table_lists_every_cell_once():
    cells = command_table(size=11, profile="table")
    assert len(cells) == 121 and len({(c["i"], c["j"]) for c in cells}) == 121
    c = next(c for c in cells if (c["i"], c["j"]) == (0, 10))
    assert (c["pitch_deg"], c["roll_deg"]) == pytest.approx((30.0, -30.0))
