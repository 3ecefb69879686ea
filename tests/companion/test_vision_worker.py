"""fly's vision thread pairs each frame with the vehicle state at the frame's arrival, not with the
state when its (possibly slow) detection ends."""

from __future__ import annotations

import threading
import time

import numpy as np

from tagland.companion.camera_source import Frame
from tagland.companion.vision_worker import PACE_LEAD_S, StepPacer, VisionWorker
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


class _Camera30:
    """A 30 fps source: `read` gives the newest frame not returned before, as CameraSource does."""

    ended = False

    def __init__(self) -> None:
        self.t0, self.read_count = time.monotonic(), 0

    def read(self, timeout_s: float = 1.0):
        k = int((time.monotonic() - self.t0) * 30.0)
        if k <= self.read_count:
            time.sleep((self.read_count + 1) / 30.0 - (time.monotonic() - self.t0))
            k = self.read_count + 1
        self.read_count = k
        return Frame(np.zeros((480, 640), np.uint8), k, time.monotonic())


def test_detection_is_paced_by_the_pilot_one_per_step_ending_before_it():
    """The pilot (10 Hz) sees only the newest observation: one detection per step, done before the step."""
    t0 = time.monotonic()
    steps = [t0 + 0.3 + 0.1 * k for k in range(20)]  # the pilot's schedule
    done: list[float] = []

    def next_step():
        now = time.monotonic()
        return next((s for s in steps if s > now), steps[-1])

    worker = VisionWorker(_Camera30(), default_camera(), default_board(), lambda t: VehicleState(), t0,
                          on_frame=lambda m: done.append(time.monotonic()), next_step=next_step)
    worker.start()
    time.sleep(1.3)
    worker.stop()
    served = [d for d in done if steps[0] - 0.1 < d < steps[9]]
    # At most one per step over 0.9 s, not 27 (30 fps). A loaded machine may detect fewer, never
    # more; when each ends is the pacer's (tested below without a clock).
    assert 1 <= len(served) <= 10


def test_the_pacer_ends_one_detection_just_before_each_step_once_it_knows_their_length():
    pacer = StepPacer(detect_s=0.02)
    now, ends = 0.0, []
    for k in range(1, 21):
        step = 0.1 * k
        wait = pacer.wait_s(step, now)
        assert wait is not None and wait >= 0.0
        now += wait + 0.04  # each detection takes 40 ms, twice the pacer's first guess
        pacer.record(step, 0.04)
        ends.append(step - now)
        assert pacer.wait_s(step, now) is None  # that step is served: no second detection for it
    assert ends[0] < 0.0  # the first guess was short: it ends 15 ms late
    assert all(abs(e - PACE_LEAD_S) < 1e-3 for e in ends[-5:])  # then PACE_LEAD_S before the step


def test_a_late_step_is_detected_at_once():
    assert StepPacer().wait_s(1.0, now=1.5) == 0.0
