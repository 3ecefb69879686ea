"""fly's vision thread pairs each frame with the vehicle state at the frame's arrival, not with the
state when its (possibly slow) detection ends."""

from __future__ import annotations

import threading
import time

import numpy as np

from tagland.companion.camera_source import Frame
from tagland.companion.vision_worker import VisionWorker
from tagland.types import VehicleState
from tagland.vision.board import default_board
from tagland.vision.camera import default_camera


class _OneFrame:
    ended = False

    def __init__(self, received_mono: float) -> None:
        self.frame, self.given = Frame(np.zeros((480, 640), np.uint8), 1, received_mono), False

    def read(self, timeout_s: float = 1.0):
        if self.given:
            time.sleep(timeout_s)
            return None
        self.given = True
        return self.frame


def test_the_observation_is_built_with_the_state_at_arrival():
    t0 = time.monotonic()
    asked: list[float] = []
    done = threading.Event()

    def state_at(t: float) -> VehicleState:
        asked.append(t)
        return VehicleState(roll=0.1 if t < 2.0 else 0.3)

    worker = VisionWorker(_OneFrame(t0 + 1.5), default_camera(), default_board(), state_at, t0,
                          on_frame=lambda m: done.set())
    worker.start()
    try:
        assert done.wait(10.0)
    finally:
        worker.stop()
    assert asked == [1.5]  # the arrival on the fly clock, asked once, before detecting
    assert worker.observation(VehicleState()).capture_time == 1.5
