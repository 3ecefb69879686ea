import numpy as np

from tagland.types import Detection
from tagland.vision.grid import cell_corners
from tagland.vision.overlay import CELL_BGR, draw_overlay, hud_text


def _det():
    c = np.array([[100.0, 100.0], [160.0, 100.0], [160.0, 160.0], [100.0, 160.0]])
    return Detection(tag_id=3, corners=c, center=(130.0, 130.0), pixel_width=60.0)


def test_overlay_draws_grid_cell_box_and_hud_without_touching_input():
    gray = np.full((480, 640), 90, np.uint8)
    out = draw_overlay(gray, [_det()], cell=(8, 2), hud=hud_text((8, 2), "pitch -12.0 roll 18.0", 60.0, 3.2))
    assert out.shape == (480, 640, 3) and np.all(gray == 90)
    # the highlighted cell is tinted amber-ish in its middle
    (x0, y0), _, (x1, y1), _ = cell_corners(8, 2, 640, 480)
    mid = out[int((y0 + y1) / 2), int((x0 + x1) / 2)].astype(int)
    assert mid[2] > mid[0] + 40 and abs(mid[1] - (0.35 * CELL_BGR[1] + 0.65 * 90)) < 3
    # grid line at x = 640/11 - 0.5 and the tag box edge
    assert out[300, 58].sum() > 3 * 90 + 60
    assert out[130, 100, 1] > 200 and out[130, 100, 0] < 100  # green box
    # HUD strip at the bottom is dark with white text
    strip = out[-20:, :200]
    assert strip.min() < 10 and strip.max() > 200


def test_hud_text_format():
    assert hud_text((5, 5), "pitch 0.0 roll 0.0", 77.04, 1.333) == "cell (5,5) | pitch 0.0 roll 0.0 | Pw 77.0 px | h 1.33 m"
    assert hud_text() == "cell - | Pw - | h -"
