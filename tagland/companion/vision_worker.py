"""fly's eyes: a thread that turns the newest camera frame into the newest Observation.

Frame -> TrackingDetector -> build_observation (the same vision code the simulator runs), with
the vehicle state at the frame's arrival, not at the end of its detection (`state_at`: the
attitude fixes the board's normal and the small tag's pose ambiguity; a detection that takes
0.1-0.5 s on a loaded computer would otherwise pair the frame with a later attitude). Only the
newest frame is ever worked on; a frame that takes long to detect makes the next one be skipped,
never queued. Paced by the pilot (`next_step`: when its next step is due): one detection per
pilot step, started so that it ends just before the step, as the simulator detects at each step.
The pilot only ever sees the newest observation, so detecting every 30 fps frame for a 10 Hz pilot
spent two thirds of the detector's CPU on observations nobody read, and took that CPU from the
pilot loop and the camera on a loaded computer. Times: `capture_time` is the frame's arrival on the fly clock (seconds since the
flight started), which is what the pilot ages observations against.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Callable

from tagland.companion.worker_thread import WorkerThread
from tagland.types import Observation, VehicleState

PACE_LEAD_S = 0.005  # a paced detection ends this long before the pilot's step


class StepPacer:
    """When to start the next detection: one per pilot step, ending PACE_LEAD_S before it.

    Pure (times are passed in), so the policy is tested without threads or a wall clock. The
    detection's duration is learned as an exponential average of the measured ones.
    """

    def __init__(self, detect_s: float = 0.02) -> None:
        self.detect_ema_s = detect_s
        self.served: float | None = None  # the step the last detection was for

    def wait_s(self, step: float, now: float) -> float | None:
        """How long to wait before detecting for `step` (None: that step is served already)."""
        if step == self.served:
            return None
        return max(0.0, step - (self.detect_ema_s + PACE_LEAD_S) - now)

    def record(self, step: float | None, detect_s: float) -> None:
        self.served = step
        self.detect_ema_s += 0.2 * (detect_s - self.detect_ema_s)


class VisionWorker(WorkerThread):
    def __init__(self, source, camera, board, state_at: Callable[[float], VehicleState], t0_mono: float,
                 decimate: float = 1.0, on_frame: Callable[[float], None] | None = None,
                 next_step: Callable[[], float | None] | None = None) -> None:
        from tagland.vision.tracking import TrackingDetector

        self.source, self.camera, self.board = source, camera, board
        self._state_at = state_at  # the vehicle state at a time on the fly clock
        self._t0 = t0_mono
        self._on_frame = on_frame
        self._next_step = next_step  # -> time.monotonic() of the pilot's next step (None: not yet known)
        self._pacer = StepPacer()
        self._detector = TrackingDetector(board, decimate=decimate)
        self._lock = threading.Lock()
        self._obs: Observation | None = None
        self.frames = 0
        self.frames_with_target = 0
        self.first_detection_t: float | None = None
        self.detect_s = 0.0
        self.detect_max_s = 0.0
        self.max_frame_gap_s = 0.0  # longest time between the arrivals of two frames used
        self.last_frame = None
        self.error: str | None = None
        super().__init__("fly-vision")

    def observation(self, vehicle: VehicleState) -> Observation:
        """The newest observation with the current vehicle state (or an empty one before any frame)."""
        with self._lock:
            obs = self._obs
        if obs is None:
            return Observation(vehicle=vehicle, image_size=self.camera.size, focal_px=self.camera.fx)
        return dataclasses.replace(obs, vehicle=vehicle)

    def _wait_for_step(self) -> float | None:
        """Paced: wait until the next pilot step not yet served is one detection (+5 ms) away."""
        while self._next_step is not None and not self._stop.is_set():
            step = self._next_step()
            if step is None:
                return None
            wait = self._pacer.wait_s(step, time.monotonic())
            if wait is not None:
                if wait > 0.0:
                    self._stop.wait(wait)
                return step
            self._stop.wait(0.005)
        return None

    def _run(self) -> None:
        from tagland.vision.observe import build_observation

        while not self._stop.is_set():
            step = self._wait_for_step()
            frame = self.source.read(timeout_s=0.2)
            if frame is None:
                if self.source.ended:
                    self.error = "camera stream ended"
                    return
                continue
            t = frame.received_mono - self._t0
            vehicle = self._state_at(t)  # before detecting: the state when the frame came in
            c0 = time.perf_counter()
            try:
                dets = self._detector.detect(frame.image, t)
                obs = build_observation(dets, vehicle, t, self.camera, self.board)
            except Exception as exc:  # noqa: BLE001 (a bad frame must not kill the eyes; the watchdog sees it)
                self.error = f"vision: {exc.__class__.__name__}: {exc}"
                continue
            dt = time.perf_counter() - c0
            self._pacer.record(step, dt)
            self.detect_s += dt
            self.detect_max_s = max(self.detect_max_s, dt)
            if self.last_frame is not None:
                self.max_frame_gap_s = max(self.max_frame_gap_s, frame.received_mono - self.last_frame.received_mono)
            with self._lock:
                self._obs = obs
                self.frames += 1
                self.last_frame = frame
                if obs.detections:
                    self.frames_with_target += 1
                    if self.first_detection_t is None:
                        self.first_detection_t = t
            if self._on_frame is not None:
                self._on_frame(frame.received_mono)
