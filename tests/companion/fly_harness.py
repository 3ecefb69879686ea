"""Test helpers for `tagland fly`: a scripted pilot (so the fly machinery can be tested without
the vision loop) and a synthetic MJPEG camera served on loopback."""

from __future__ import annotations

import math
import threading
import time

import numpy as np

from tagland.sim.mavlink.camera_stream import CameraStreamServer
from tagland.types import AttitudeSetpoint, FlightMode, PilotState, PilotStatus, TakeoffSetpoint

# For flights whose test is not about fly's watchdog (that is test_watchdog.py and the stall tests): its
# 0.25 s pilot limit trips on a loaded CI machine (a 0.26 s gap once), ending the flight before what the
# test is about (a Ctrl-C, a link cut, a PX4 mode) happens.
LOADED_MACHINE_WATCHDOG = {"pilot_limit_s": 1.0, "camera_limit_s": 3.0}


class ScriptedPilot:
    """Take off to `alt`, then hold a constant tilt in offboard; optionally hang once in step()
    `stall_after_s` after offboard was seen (a blocking call inside the pilot loop)."""

    def __init__(self, alt: float = 3.0, roll_deg: float = 20.0, stall_after_s: float | None = None,
                 stall_s: float = 2.0) -> None:
        self.alt, self.roll = alt, math.radians(roll_deg)
        self.stall_after_s, self.stall_s = stall_after_s, stall_s
        self.status = PilotStatus(state=PilotState.INIT)
        self.offboard_since: float | None = None
        self.stall_started: float | None = None  # time.monotonic() when step() began to hang

    def step(self, obs, t):
        v = obs.vehicle
        if v.mode == FlightMode.OFFBOARD and self.offboard_since is None:
            self.offboard_since = t
        if (self.stall_after_s is not None and self.offboard_since is not None and self.stall_started is None
                and t - self.offboard_since >= self.stall_after_s):
            self.stall_started = time.monotonic()
            time.sleep(self.stall_s)  # the hang: blocks the event loop, as a real bug would
        if self.status.state in (PilotState.INIT, PilotState.TAKEOFF) and not (v.armed and v.altitude_m >= self.alt - 0.2
                                                              and v.mode == FlightMode.HOLD):
            self.status = PilotStatus(state=PilotState.TAKEOFF)
            return TakeoffSetpoint(self.alt)
        self.status = PilotStatus(state=PilotState.TRACK)
        return AttitudeSetpoint(roll=self.roll, pitch=0.0, yaw=0.0, thrust=0.5)


class SyntheticCamera:
    """Grey noise frames at 30 fps on http://127.0.0.1:<free port>/camera.mjpg; `freeze` stops them."""

    def __init__(self, size=(160, 120)) -> None:
        self.server = CameraStreamServer("http://127.0.0.1:0/camera.mjpg")
        self.url = self.server.url
        self.size = size
        self.freeze = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        rng = np.random.default_rng(0)
        w, h = self.size
        while not self._stop.wait(1 / 30):
            if not self.freeze.is_set():
                self.server.publish(rng.integers(90, 110, size=(h, w), dtype=np.uint8))

    def __enter__(self) -> "SyntheticCamera":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(timeout=1)
        self.server.close()
