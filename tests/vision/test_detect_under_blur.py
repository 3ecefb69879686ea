"""The search finds the board through a defocus-like blur from the search altitude: with AprilTag's own
decode_sharpening (0.25) a 2 px box blur hid the 0.5 m tag from 9 m in 19 frames of 20, so a pilot searching there
never saw a board it flew over (an unnamed sweep's trial timed out so)."""

import numpy as np

from tagland.vision.detector import TagDetector
from tests.vision.conftest import nadir_frame


def test_the_default_detector_reads_the_large_tag_through_2_px_of_blur_from_9_m(renderer, board):
    detector = TagDetector(board, decimate=1.0)  # the full-frame search's decimation
    rng = np.random.default_rng(4)
    found = 0
    for _ in range(6):
        n, e = rng.uniform(-6.0, 6.0), rng.uniform(-8.0, 8.0)  # anywhere in 80 % of the footprint from 9 m
        frame = nadir_frame(renderer, 9.0, north=n, east=e, deck_yaw=rng.uniform(-np.pi, np.pi), blur_px=2.0,
                            rng=np.random.default_rng(1))
        found += any(d.tag_id == 0 for d in detector.detect(frame))
    assert found == 6
