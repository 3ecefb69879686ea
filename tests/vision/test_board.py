import json

import numpy as np
import pytest

from tagland.errors import UserError
from tagland.vision.board import default_board, load_board
from tagland.vision.camera import default_camera
from tagland.vision.tag_images import board_texture, tag_image


def test_default_board_puts_the_paper_thresholds_at_the_paper_heights():
    b = default_board()
    assert (b.length_m, b.width_m, b.family, b.ids) == (3.0, 1.0, "tag36h11", (0, 1))
    fx = default_camera().fx
    big = b.tag(0).size_m
    assert 1.2 < fx * big / 77 < 1.4  # fast final descent starts "as the H480 draws close"
    assert 0.5 <= fx * big / 100 <= 1.1  # LAND at 0.5-1 m (paper section 5)
    assert fx * big / 8.0 > 12.0  # 12.8 px at the 8 m search altitude


def test_corner_order_is_printed_tl_tr_br_bl():
    c = default_board().corners_board(0)
    # TL is forward (+x) and left (-y); going TL->TR moves right (+y)
    assert c[0, 0] > 0 and c[0, 1] < 0 and c[1, 1] > c[0, 1] and c[2, 0] < c[1, 0]
    assert np.allclose(c.mean(axis=0), [0, 0, 0]) and np.allclose(np.linalg.norm(c[1] - c[0]), 0.5)


def test_load_board_toml_and_json(tmp_path):
    t = tmp_path / "b.toml"
    t.write_text('family = "tag36h11"\nlength_m = 2.0\nwidth_m = 1.0\n[[tags]]\nid = 7\nsize_m = 0.4\ncenter = [0.1, 0.0]\n')
    b = load_board(t)
    assert b.ids == (7,) and b.tag(7).center_xy == (0.1, 0.0)
    j = tmp_path / "b.json"
    j.write_text(json.dumps({"tags": [{"id": 3, "size_m": 0.2, "center": [0.0, 0.2]}]}))
    assert load_board(j).tag(3).size_m == 0.2


@pytest.mark.parametrize(
    "text, problem",
    [
        ('family = "tag25h9"\n', "unknown tag family"),
        ("[[tags]]\nid = 0\nsize_m = 2.0\n", "does not fit"),
        ("colour = 3\n", "unknown key 'colour'"),
        ("[[tags]]\nid = 0\nsize_m = -1\n", "tags.0.size_m"),
        ("[[tags]]\nid=1\nsize_m=0.1\n[[tags]]\nid=1\nsize_m=0.1\ncenter=[0.5,0]\n", "unique"),
    ],
)
def test_bad_board_files_name_file_and_problem(tmp_path, text, problem):
    p = tmp_path / "board.toml"
    p.write_text(text)
    with pytest.raises(UserError, match=problem) as e:
        load_board(p)
    assert str(e.value).startswith(str(p)) and "\n" not in str(e.value)


def test_tag_images_are_the_official_orientation():
    """Official tag36h11 images: AprilTag decodes them upright, corners BL, BR, TR, TL."""
    import cv2
    from pyapriltags import Detector

    det = Detector(families="tag36h11", quad_decimate=1.0)
    for tag_id in (0, 1, 42, 586):
        img = cv2.resize(tag_image(tag_id), (200, 200), interpolation=cv2.INTER_NEAREST)
        canvas = np.full((300, 300), 255, np.uint8)
        canvas[50:250, 50:250] = img
        (r,) = det.detect(canvas)
        assert r.tag_id == tag_id and r.hamming == 0
        c = r.corners - 0.5  # OpenCV pixel convention; black border spans pixels 70..229
        assert np.allclose(c, [[69.5, 229.5], [229.5, 229.5], [229.5, 69.5], [69.5, 69.5]], atol=0.05)


def test_board_texture_places_tags_where_the_board_says():
    from pyapriltags import Detector

    b = default_board()
    tex = board_texture(b, 200.0)
    assert tex.shape == (600, 200)
    dets = {r.tag_id: r for r in Detector(quad_decimate=1.0).detect(np.pad(tex, 20, constant_values=120))}
    assert set(dets) == {0, 1}
    for tid, r in dets.items():
        t = b.tag(tid)
        u = (t.center_xy[1] + 0.5) * 200 - 0.5  # column from board y, pixel-centre convention
        v = (1.5 - t.center_xy[0]) * 200 - 0.5  # row from board x (forward is up)
        assert r.center - 20 - 0.5 == pytest.approx([u, v], abs=0.05)
