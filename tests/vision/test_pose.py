"""Pose (eq. 1) on rendered frames of known geometry: height error <= 2 % from 1 to 10 m."""

import numpy as np
import pytest

from tagland.sim.render import nadir_rotation
from tagland.types import VehicleState
from tagland.vision.detector import TagDetector
from tagland.vision.observe import build_observation
from tagland.vision.pose import board_pose, height_above_board, tag_pose

HEIGHTS = [1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]


@pytest.mark.parametrize("height", HEIGHTS)
def test_height_error_within_two_percent(renderer, camera, board, height):
    rng = np.random.default_rng(int(height * 10))
    det = TagDetector(board, decimate=1.0)
    seen = 0
    for _ in range(4):
        off = rng.uniform(-0.25, 0.25, 2) * height  # board anywhere near the image centre
        cam = np.array([off[0], off[1], -0.5 - height])
        img = renderer.render(cam, nadir_rotation(rng.uniform(-np.pi, np.pi)), (0, 0, -0.5, rng.uniform(-np.pi, np.pi)))
        dets = det.detect(img)
        if not dets:
            continue
        seen += 1
        bp = board_pose(dets, camera, board, attitude=VehicleState(), level=True)
        assert abs(height_above_board(bp) - height) / height <= 0.02
        for d in dets:
            if d.pixel_width >= 20:  # a single tag's pose is reliable once it spans 20 px
                tp = tag_pose(d, camera, attitude=VehicleState(), level=True)
                assert abs(height_above_board(tp) - height) / height <= 0.02, (d.tag_id, height)
    assert seen >= 3  # at 10 m the 0.5 m tag is 10 px: found in most frames, not all


def test_level_pose_keeps_the_free_fit_when_the_normal_is_right(renderer, camera, board):
    img = renderer.render(np.array([0.2, 0.1, -3.5]), nadir_rotation(0.3), (0, 0, -0.5, 1.0))
    dets = TagDetector(board, decimate=1.0).detect(img)
    free = board_pose(dets, camera, board, attitude=VehicleState())
    lev = board_pose(dets, camera, board, attitude=VehicleState(), level=True)
    assert np.allclose(lev.R[:, 2], [0, 0, 1]) and np.allclose(lev.t, free.t, atol=0.03)
    assert lev.reprojection_error_px < 0.5


def test_board_pose_gives_position_and_heading(renderer, camera, board):
    yaw_deck, yaw_cam = 0.6, -0.2
    cam = np.array([-0.8, 0.4, -4.5])
    R_wc = nadir_rotation(yaw_cam)
    img = renderer.render(cam, R_wc, (0.0, 0.0, -0.5, yaw_deck))
    bp = board_pose(TagDetector(board, decimate=1.0).detect(img), camera, board)
    # board origin in camera frame, expected = R_cw (deck - cam)
    expected_t = R_wc.T @ (np.array([0.0, 0.0, -0.5]) - cam)
    assert np.allclose(bp.t, expected_t, atol=0.05)
    fwd_world = R_wc @ bp.R[:, 0]  # board +x in NED
    assert np.arctan2(fwd_world[1], fwd_world[0]) == pytest.approx(yaw_deck, abs=0.02)
    assert (R_wc @ bp.R[:, 2])[2] > 0.995  # board z is down (free fit: within ~5 deg)


def test_ambiguous_small_tag_resolved_by_attitude(renderer, camera, board):
    """A small tag off-centre: IPPE's lower-error solution is tilted ~48 deg; the attitude picks the level one."""
    img = renderer.render(np.array([-0.42, 0.61, -0.5 - 2.68]), nadir_rotation(-2.65), (0, 0, -0.5, -0.98))
    (d1,) = [d for d in TagDetector(board, decimate=1.0).detect(img) if d.tag_id == 1]
    assert tag_pose(d1, camera).R[:, 2] @ [0, 0, 1] < 0.8  # without attitude: the wrong twin
    assert tag_pose(d1, camera, attitude=VehicleState()).R[:, 2] @ [0, 0, 1] > 0.99
    assert tag_pose(d1, camera, attitude=nadir_rotation(-2.65)).R[:, 2] @ [0, 0, 1] > 0.99  # R_world_from_camera


def test_build_observation_fills_centre_pose_and_sizes(renderer, camera, board):
    cam = np.array([-1.0, 0.5, -0.5 - 3.0])  # deck 1 m north, 0.5 m west of the camera
    img = renderer.render(cam, nadir_rotation(0.0), (0.0, 0.0, -0.5, 0.3))
    dets = TagDetector(None, decimate=1.0).detect(img)
    obs = build_observation(dets, VehicleState(altitude_m=3.5), 12.0, camera, board)
    assert obs.capture_time == 12.0 and obs.focal_px == camera.fx and obs.image_size == (640, 480)
    expected = camera.project((nadir_rotation(0.0).T @ (np.array([0, 0, -0.5]) - cam)).reshape(1, 3))[0]
    assert obs.board_center_px == pytest.approx(tuple(expected), abs=0.5)
    assert obs.board_center_px[1] < 239.5 and obs.board_center_px[0] < 319.5  # north = up, west = left
    assert all(d.pose is not None and d.tag_size_m for d in obs.detections)
    assert abs(height_above_board(obs.board_pose) - 3.0) < 0.06


def test_build_observation_without_detections(camera, board):
    obs = build_observation([], VehicleState(), None, camera, board)
    assert obs.detections == () and obs.board_center_px is None and obs.board_pose is None


def test_level_pose_with_a_tilted_camera_uses_its_rotation(renderer, camera, board):
    """A body-fixed camera tilted 20 deg: with R_world_from_camera as attitude the height stays right."""
    th = np.radians(20.0)
    tilt = np.array([[1, 0, 0], [0, np.cos(th), -np.sin(th)], [0, np.sin(th), np.cos(th)]])
    R_wc = nadir_rotation(0.4) @ tilt
    cam = np.array([0.0, 0.0, -0.5 - 4.0])
    deck = (0.0, 0.0, -0.5, 1.1)
    img = renderer.render(cam, R_wc, deck)
    dets = TagDetector(board, decimate=1.0).detect(img)
    assert dets
    lev = board_pose(dets, camera, board, attitude=R_wc, level=True)
    assert abs(height_above_board(lev) - 4.0) / 4.0 < 0.01
    assert np.allclose(R_wc @ lev.R[:, 2], [0, 0, 1], atol=1e-9)
    wrong = board_pose(dets, camera, board, attitude=VehicleState(), level=True)  # assumes nadir: biased
    assert abs(height_above_board(wrong) - 4.0) > abs(height_above_board(lev) - 4.0)


def test_pose_through_a_distorting_lens(camera, board):
    from tagland.sim.render import PlanarRenderer
    from tagland.vision.camera import CameraModel

    lens = CameraModel(640, 480, camera.K, [-0.08, 0.01, 0.001, -0.001, 0.0])
    r = PlanarRenderer(lens, board, ground_seed=2)
    cam = np.array([0.9, -0.7, -0.5 - 3.0])  # board off-centre, where the lens bends most
    img = r.render(cam, nadir_rotation(0.2), (0.0, 0.0, -0.5, 0.4))
    obs = build_observation(TagDetector(board, decimate=1.0).detect(img), VehicleState(), 0.0, lens, board)
    assert abs(height_above_board(obs.board_pose) - 3.0) / 3.0 < 0.01
    expected = lens.project((nadir_rotation(0.2).T @ (np.array([0, 0, -0.5]) - cam)).reshape(1, 3))[0]
    assert obs.board_center_px == pytest.approx(tuple(expected), abs=0.5)
