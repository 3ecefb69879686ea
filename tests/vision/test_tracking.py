"""Tracking mode: in steady state it finds what a full-frame search finds; it reacquires."""

import numpy as np

from tagland.sim.render import nadir_rotation
from tagland.vision.detector import TagDetector
from tagland.vision.tracking import TrackingDetector


def _descent_poses(n, h0=8.0, h1=0.7):
    """(t, camera position, R_world_from_camera, deck pose) of a descent over the paper's circle."""
    for k in range(n):
        s, t = k / n, k / 30.0
        h = h0 + (h1 - h0) * s
        deck = (5 * np.cos(t / 5), 5 * np.sin(t / 5), -0.5, t / 5 + np.pi / 2)  # the paper's circle
        cam = [deck[0] + 0.3 * h * np.sin(3 * t), deck[1] + 0.25 * h * np.cos(4 * t), -0.5 - h]
        yield t, cam, nadir_rotation(0.1 * np.sin(t)), deck


def _descent(renderer, n, h0=8.0, h1=0.7):
    for t, cam, R, deck in _descent_poses(n, h0, h1):
        yield t, renderer.render(cam, R, deck)


def test_tracking_finds_what_full_frame_finds(renderer, board):
    full, trk = TagDetector(board, decimate=1.0), TrackingDetector(board)
    modes = []
    for t, img in _descent(renderer, 90):
        F, T = full.detect(img), trk.detect(img, t)
        modes.append(trk.last_mode)
        assert [d.tag_id for d in F] == [d.tag_id for d in T]
        for a, b in zip(F, T):
            assert np.max(np.abs(a.corners - b.corners)) < 0.5
            assert b.tag_size_m == board.tag(b.tag_id).size_m
    assert modes[0] == "full" and modes.count("roi") >= 85  # the ROI does the work


def test_tracking_reacquires_after_the_board_leaves(renderer, board):
    trk = TrackingDetector(board)
    R = nadir_rotation(0.0)
    seen = []
    for k, north in enumerate([0.0, 0.1, 0.2, 30.0, 30.0, 0.3, 0.35]):
        img = renderer.render([0.0, 0.0, -4.5], R, (north, 0.0, -0.5, 0.0))
        seen.append((bool(trk.detect(img, k / 30.0)), trk.last_mode))
    assert seen[:3] == [(True, "full"), (True, "roi"), (True, "roi")]
    assert seen[3] == (False, "roi+full") and seen[4] == (False, "full")
    assert seen[5] == (True, "full") and seen[6] == (True, "roi")


def test_tracking_without_board_runs_periodic_full_search(renderer):
    trk = TrackingDetector(None)
    img = renderer.render([0.0, 0.0, -3.5], nadir_rotation(0.0), (0.0, 0.0, -0.5, 0.0))
    modes = []
    for k in range(31):
        ids = [d.tag_id for d in trk.detect(img)]
        assert ids == [0, 1]
        modes.append(trk.last_mode)
    assert modes[0] == "full" and modes[29] == "full" and modes[1:29] == ["roi"] * 28


def test_acquire_every_n_searches_the_full_frame_on_every_nth_untracked_call(renderer, board):
    trk = TrackingDetector(board, acquire_every=3)
    R = nadir_rotation(0.0)
    away, here = (30.0, 0.0, -0.5, 0.0), (0.0, 0.0, -0.5, 0.0)  # board out of view / under the camera
    modes = []
    for k, deck in enumerate([away] * 5 + [here] * 4):
        found = trk.detect(renderer.render([0.0, 0.0, -4.5], R, deck), k / 30.0)
        modes.append((bool(found), trk.last_mode))
    assert [m for _, m in modes[:5]] == ["full", "none", "none", "full", "none"]
    assert modes[5] == (False, "none")  # the board is back, found at the next acquisition call
    assert modes[6] == (True, "full") and modes[7:] == [(True, "roi"), (True, "roi")]


class _Rendered:
    """A FrameOnDemand over one pose: renders the top-left part asked for, records what was asked."""

    def __init__(self, renderer, cam, R, deck):
        self.renderer, self.args, self.asked = renderer, (cam, R, deck), []
        self.shape = (renderer.camera.height, renderer.camera.width)

    def top_left(self, x1, y1):
        self.asked.append((x1, y1))
        return self.renderer.render(*self.args, extent=(x1, y1))

    def full(self):
        self.asked.append("full")
        return self.renderer.render(*self.args)


def test_a_frame_on_demand_is_detected_as_the_whole_frame_and_rendered_only_as_far_as_the_region(renderer, board):
    """The batch's detector takes frames it renders on demand (sim/runner.py): the same detections as
    the whole frames, and a region search asks for no more than the top-left part holding its region."""
    whole, parts = TrackingDetector(board), TrackingDetector(board)
    asked = []
    for t, cam, R, deck in _descent_poses(60):
        img, frame = renderer.render(cam, R, deck), _Rendered(renderer, cam, R, deck)
        A, B = whole.detect(img, t), parts.detect(frame, t)
        assert whole.last_mode == parts.last_mode and whole.last_roi == parts.last_roi
        assert [(d.tag_id, d.corners.tobytes()) for d in A] == [(d.tag_id, d.corners.tobytes()) for d in B]
        if parts.last_mode == "roi":
            x0, y0, x1, y1 = parts.last_roi
            assert frame.asked == [(x1, y1)]
            asked.append(x1 * y1 / (img.shape[0] * img.shape[1]))
    assert len(asked) >= 50 and min(asked) < 0.5  # regions searched, some in well under half the frame
