"""The planar renderer: sign conventions, exact geometry, no false tags on the ground."""

import numpy as np
import pytest

from tagland.sim.render import PlanarRenderer, ground_texture, nadir_rotation
from tagland.vision.detector import TagDetector


def _project_board_corner(camera, cam_ned, R_wc, deck, tag_id, board):
    n, e, d, yaw = deck
    c, s = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    world = (Rz @ board.corners_board(tag_id).T).T + [n, e, d]
    return camera.project((R_wc.T @ (world - cam_ned).T).T)


def test_nadir_rotation_axes():
    R = nadir_rotation(0.0)
    assert np.allclose(R @ [1, 0, 0], [0, 1, 0])  # camera x (image right) = east
    assert np.allclose(R @ [0, 1, 0], [-1, 0, 0])  # camera y (image down) = south
    assert np.allclose(R @ [0, 0, 1], [0, 0, 1])  # camera z = down
    assert np.allclose(nadir_rotation(np.pi / 2) @ [0, -1, 0], [0, 1, 0])  # yaw east: image up = east


@pytest.mark.parametrize("north, east, up, right", [(2.0, 0.0, True, None), (-2.0, 0.0, False, None),
                                                    (0.0, 2.0, None, True), (0.0, -2.0, None, False)])
def test_board_north_is_in_the_top_half_east_in_the_right_half(renderer, board, north, east, up, right):
    det = TagDetector(board, decimate=1.0)
    # camera 4 m above the deck top, the deck `north`/`east` of the camera
    img = renderer.render(np.array([0.0, 0.0, -4.5]), nadir_rotation(0.0), (north, east, -0.5, 0.0))
    (d0,) = [d for d in det.detect(img) if d.tag_id == 0]
    if up is not None:
        assert (d0.center[1] < 239.5) == up
    if right is not None:
        assert (d0.center[0] > 319.5) == right


@pytest.mark.parametrize("height, yaw, cam_yaw, offset", [(1.5, 0.0, 0.0, (0.1, -0.2)), (3.0, 0.7, 0.0, (0.5, 0.3)),
                                                           (6.0, -2.0, 0.4, (-1.0, 1.5)), (0.6, 3.0, -0.3, (0.0, 0.1))])
def test_detected_corners_match_the_projected_board(renderer, camera, board, height, yaw, cam_yaw, offset):
    """Rendering and detection agree to a fraction of a pixel on TL, TR, BR, BL (printed order)."""
    cam = np.array([offset[0], offset[1], -0.5 - height])
    R = nadir_rotation(cam_yaw)
    deck = (0.0, 0.0, -0.5, yaw)
    img = renderer.render(cam, R, deck)
    dets = TagDetector(board, decimate=1.0).detect(img)
    assert dets, "no tag found"
    for d in dets:
        expected = _project_board_corner(camera, cam, R, deck, d.tag_id, board)
        assert np.max(np.abs(d.corners - expected)) < 0.35, (d.tag_id, d.corners, expected)
        assert d.tag_size_m == board.tag(d.tag_id).size_m


def test_tilted_camera_and_imperfections_keep_the_frame_valid(renderer):
    th = 0.4
    tilt = np.array([[1, 0, 0], [0, np.cos(th), -np.sin(th)], [0, np.sin(th), np.cos(th)]])
    rng = np.random.default_rng(0)
    img = renderer.render([0, 0, -3.0], nadir_rotation(0.2) @ tilt, (1.0, 0, -0.5, 0), rng=rng,
                          noise_std=4.0, blur_px=3, exposure=1.3)
    assert img.shape == (480, 640) and img.dtype == np.uint8 and img.std() > 5


def test_camera_looking_at_the_horizon_shows_sky(renderer):
    th = np.pi / 2  # optical axis horizontal: the top half sees no ground
    tilt = np.array([[1, 0, 0], [0, np.cos(th), -np.sin(th)], [0, np.sin(th), np.cos(th)]])
    img = renderer.render([0, 0, -2.0], nadir_rotation(0.0) @ tilt, (5.0, 0, -0.5, 0))
    assert np.all(img[:200] == 180) and not np.all(img[300:] == 180)


def test_ground_texture_is_seeded_and_tileable():
    a, b = ground_texture(1, 256), ground_texture(1, 256)
    assert np.array_equal(a, b) and not np.array_equal(a, ground_texture(2, 256))
    # seamless: the wrap-around step is like any other neighbour step
    inner = np.abs(np.diff(a.astype(int), axis=1)).mean()
    wrap = np.abs(a[:, 0].astype(int) - a[:, -1].astype(int)).mean()
    assert wrap < 2 * inner + 1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_ground_alone_gives_no_detection(camera, board, seed):
    r = PlanarRenderer(camera, board, ground_seed=seed)
    det = TagDetector(None, decimate=1.0)  # any tag36h11 id
    rng = np.random.default_rng(seed)
    for k in range(6):
        h = [0.8, 2.0, 4.0, 8.0, 12.0, 20.0][k]
        cam = np.array([rng.uniform(-50, 50), rng.uniform(-50, 50), -h])
        img = r.render(cam, nadir_rotation(rng.uniform(-3, 3)), (cam[0] + 500.0, 0.0, -0.5, 0.0),
                       rng=rng, noise_std=3.0 * (k % 2))
        assert det.detect(img) == []


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=25, deadline=None)
@given(height=st.floats(0.8, 6.0), deck_yaw=st.floats(-np.pi, np.pi), cam_yaw=st.floats(-np.pi, np.pi),
       dn=st.floats(-0.3, 0.3), de=st.floats(-0.3, 0.3))
def test_property_every_detection_sits_on_its_projected_corners(renderer, camera, board, height, deck_yaw, cam_yaw,
                                                                dn, de):
    """Whatever the headings, each detected tag's TL, TR, BR, BL land on the board's projected corners."""
    cam = np.array([dn * height, de * height, -0.5 - height])
    R = nadir_rotation(cam_yaw)
    deck = (0.0, 0.0, -0.5, deck_yaw)
    dets = TagDetector(board, decimate=1.0).detect(renderer.render(cam, R, deck))
    for d in dets:
        expected = _project_board_corner(camera, cam, R, deck, d.tag_id, board)
        # refine_edges (the detector's default) moves a large tag's corners by up to ~0.5 px on rendered
        # edges (0.05 px without it); a tag of < 15 px is found to within a pixel, and one of < 10 px, whose bits
        # decode_sharpening 1.0 reads at 2 corrected bits, to within 1.25 (1.14 px seen; 0.25 did not read it)
        tol = 0.75 if d.pixel_width >= 15 else 1.0 if d.pixel_width >= 10 else 1.25
        assert np.max(np.abs(d.corners - expected)) < tol
    big = _project_board_corner(camera, cam, R, deck, 0, board)
    if np.all((big > 2) & (big < [637, 477])):
        assert 0 in [d.tag_id for d in dets]  # the large tag is found whenever it is fully in view


def test_noise_is_seeded_and_has_the_asked_std(renderer):
    args = ([0, 0, -3.0], nadir_rotation(0.0), (0, 0, -0.5, 0))
    clean = renderer.render(*args).astype(float)
    a = renderer.render(*args, rng=np.random.default_rng(5), noise_std=3.0)
    b = renderer.render(*args, rng=np.random.default_rng(5), noise_std=3.0)
    c = renderer.render(*args, rng=np.random.default_rng(6), noise_std=3.0)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.std(a - clean) == pytest.approx(3.0, rel=0.1)
    bright = renderer.render(*args, exposure=1.5).astype(float)
    assert bright.mean() > 1.3 * clean.mean()


def test_lens_distortion_is_rendered(camera, board):
    """A barrel lens: detected corners sit where the distorted camera projects the board."""
    from tagland.vision.camera import CameraModel

    lens = CameraModel(640, 480, camera.K, [-0.08, 0.01, 0.0, 0.0, 0.0])
    r = PlanarRenderer(lens, board, ground_seed=1)
    cam, R, deck = np.array([1.0, -1.2, -0.5 - 3.0]), nadir_rotation(0.3), (0.0, 0.0, -0.5, 0.5)
    img = r.render(cam, R, deck)
    dets = TagDetector(board, decimate=1.0).detect(img)
    assert 0 in [d.tag_id for d in dets]
    for d in dets:
        expected = _project_board_corner(lens, cam, R, deck, d.tag_id, board)
        assert np.max(np.abs(d.corners - expected)) < 0.5
        pinhole = _project_board_corner(camera, cam, R, deck, d.tag_id, board)
        assert np.max(np.abs(pinhole - expected)) > 2.0  # the lens really moved it


@settings(max_examples=40, deadline=None)
@given(x1=st.integers(1, 640), y1=st.integers(1, 480), height=st.floats(0.3, 9.0), north=st.floats(-3.0, 3.0),
       east=st.floats(-3.0, 3.0), yaw=st.floats(-np.pi, np.pi), tilt=st.floats(-0.5, 0.5),
       deck_roll=st.floats(-0.2, 0.2), blur=st.sampled_from([0, 2, 3, 4]), noise=st.sampled_from([0.0, 3.0]),
       exposure=st.sampled_from([1.0, 1.3]), seed=st.integers(0, 2**16))
def test_a_top_left_part_is_the_whole_frames_pixels(renderer, x1, y1, height, north, east, yaw, tilt, deck_roll, blur,
                                                   noise, exposure, seed):
    """render(extent=(x1, y1)) has the whole frame's bytes in [0:y1, 0:x1], with every imperfection and a
    decoy, wherever the board falls (inside the part, across its edge, outside it): the batch's tracking
    detector reads such parts, and a trial must fly as `tagland sim` flies the same seed."""
    from tagland.sim.render import GroundTag

    c, s = np.cos(tilt), np.sin(tilt)
    R = nadir_rotation(yaw) @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    args = ([north, east, -0.4 - height], R, (0.0, 0.0, -0.4, 0.3, deck_roll, 0.0))
    kw = dict(noise_std=noise, blur_px=blur, exposure=exposure, decoys=(GroundTag(3, 0.3, 1.5, -2.0, 0.4),))
    whole = renderer.render(*args, rng=np.random.default_rng(seed), **kw)
    part = renderer.render(*args, rng=np.random.default_rng(seed), extent=(x1, y1), **kw)
    assert part.shape[0] >= y1 and part.shape[1] >= x1
    assert np.array_equal(part[:y1, :x1], whole[:y1, :x1])
