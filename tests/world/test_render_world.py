"""The renderer draws a tilted deck exactly and decoy tags on the ground where they lie."""

import math

import numpy as np
import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.frames import euler_to_R
from tagland.sim.decoys import place_decoys
from tagland.sim.render import GroundTag, PlanarRenderer, nadir_rotation
from tagland.sim.rover_paths import path_from_scenario
from tagland.vision.board import default_board
from tagland.vision.camera import default_camera
from tagland.vision.detector import TagDetector


@pytest.fixture(scope="module")
def renderer():
    return PlanarRenderer(default_camera(), default_board(), ground_seed=5)


@pytest.mark.parametrize("roll, pitch, yaw", [(0.15, 0.0, 0.0), (0.0, -0.12, 0.5), (-0.1, 0.08, -2.0)])
def test_tilted_board_corners_are_where_the_tilted_plane_projects_them(renderer, roll, pitch, yaw):
    cam, board = default_camera(), default_board()
    C = np.array([1.0, -0.8, -2.5])
    R = nadir_rotation(0.2)
    deck = (0.0, 0.0, -0.5, yaw, roll, pitch)
    dets = TagDetector(board).detect(renderer.render(C, R, deck))
    assert dets
    Rd = euler_to_R(roll, pitch, yaw)
    for d in dets:
        world = (Rd @ board.corners_board(d.tag_id).T).T + [0.0, 0.0, -0.5]
        expected = cam.project((R.T @ (world - C).T).T)
        assert np.max(np.abs(d.corners - expected)) < 0.5, (d.tag_id, d.corners, expected)
    # and the tilt is visible: the untilted board projects elsewhere by more than a pixel
    flat = (euler_to_R(0, 0, yaw) @ board.corners_board(dets[0].tag_id).T).T + [0.0, 0.0, -0.5]
    assert np.max(np.abs(cam.project((R.T @ (flat - C).T).T) - dets[0].corners)) > 1.0


def test_decoys_are_detected_with_their_ids_where_they_lie_and_the_board_hides_them(renderer):
    cam = default_camera()
    C, R = np.array([0.0, 0.0, -4.0]), nadir_rotation(0.0)
    decoys = (GroundTag(7, 0.4, 1.0, 1.5, 0.3), GroundTag(0, 0.5, -1.2, -1.5, -1.0))
    far_deck = (50.0, 50.0, -0.4, 0.0)
    dets = TagDetector(None).detect(renderer.render(C, R, far_deck, decoys=decoys))
    by_id = {d.tag_id: d for d in dets}
    assert set(by_id) == {0, 7}
    for g in decoys:
        expected = cam.project((R.T @ (np.array([g.north, g.east, 0.0]) - C)).reshape(1, 3))[0]
        assert np.hypot(*(by_id[g.tag_id].center - expected)) < 0.5
        assert by_id[g.tag_id].pixel_width == pytest.approx(cam.fx * g.size_m / 4.0, rel=0.05)
    covered = (1.0, 1.5, -0.4, 0.0)  # the deck over the id-7 decoy
    ids = {d.tag_id for d in TagDetector(None).detect(renderer.render(C, R, covered, decoys=decoys[:1]))}
    assert 7 not in ids and ids <= {0, 1}


def test_decoys_are_seeded_off_the_deck_and_one_copies_the_board_id():
    sc = ScenarioConfig(decoy_tags=5, seed=3)
    path, board = path_from_scenario(sc), default_board()
    ds = place_decoys(sc, path, board)
    assert len(ds) == 5 and ds == place_decoys(sc, path, board)
    assert sum(board.has(d.tag_id) for d in ds) == 1 and ds[1].tag_id == 0 and ds[1].size_m == 0.5
    for d in ds:  # near the path (5 m circle), off it by 2-6 m
        r = math.hypot(d.north, d.east)
        assert 0.0 <= r < 11.5 and abs(r - 5.0) > 0.0
    assert place_decoys(ScenarioConfig(), path, board) == ()
