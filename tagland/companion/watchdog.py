"""`tagland fly`'s own watchdog: MAVSDK re-sends the last offboard setpoint forever, so a hung
pilot loop or a frozen camera would keep the vehicle flying at a stale attitude.

A thread (not an asyncio task: a blocked event loop is one of the stalls it must catch) checks
every `period_s` while the vehicle is under offboard control. If the pilot loop has not completed
a step for `pilot_limit_s`, or no camera frame has arrived for `camera_limit_s`, it trips once:
locks the pilot out, commands level attitude at the last thrust's vertical component (level
hover), and `level_s` later switches to HOLD (LAND if HOLD is refused). Then `tripped` is set
and `reason` says why; `tagland fly` ends the flight with that message.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from tagland.companion.worker_thread import WorkerThread
from tagland.config.fly import WatchdogConfig


@dataclass
class Trip:
    reason: str
    stalled_mono: float  # when the stalled thing was last alive
    tripped_mono: float  # when the watchdog acted (level command sent)
    action: str = ""  # what ended it: hold / land / failed: ...


class Watchdog(WorkerThread):
    def __init__(
        self,
        cfg: WatchdogConfig,
        level: Callable[[float, float], None],  # (yaw rad, thrust) -> None
        hold: Callable[[], str],
        lock_out: Callable[[], None],
        last_attitude: Callable[[], object],  # -> AttitudeSetpoint | None
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.cfg = cfg
        self._level, self._hold, self._lock_out, self._last_att = level, hold, lock_out, last_attitude
        self._clock = clock
        self.pilot_alive = self.camera_alive = clock()
        self.active = False  # true while offboard control is ours
        self.trip: Trip | None = None
        self.tripped = threading.Event()
        super().__init__("fly-watchdog")

    def feed_pilot(self) -> None:
        self.pilot_alive = self._clock()

    def feed_camera(self, received_mono: float | None = None) -> None:
        self.camera_alive = self._clock() if received_mono is None else received_mono

    def set_active(self, active: bool) -> None:
        if active and not self.active:  # the clocks start when offboard control begins
            self.pilot_alive = max(self.pilot_alive, self._clock() - self.cfg.pilot_limit_s / 2)
        self.active = active

    def check(self) -> str | None:
        """Why it should trip now, or None."""
        if not self.active or self.trip is not None:
            return None
        now = self._clock()
        if now - self.pilot_alive > self.cfg.pilot_limit_s:
            return f"pilot loop stalled for {now - self.pilot_alive:.2f} s (limit {self.cfg.pilot_limit_s:g} s)"
        if now - self.camera_alive > self.cfg.camera_limit_s:
            return f"camera stalled: no frame for {now - self.camera_alive:.2f} s (limit {self.cfg.camera_limit_s:g} s)"
        return None

    def _run(self) -> None:
        while not self._stop.wait(self.cfg.period_s):
            reason = self.check()
            if reason is not None:
                self._fire(reason)
                return

    def _fire(self, reason: str) -> None:
        stalled = self.pilot_alive if reason.startswith("pilot") else self.camera_alive
        self._lock_out()
        last = self._last_att()
        if last is not None:
            # level hover: keep the vertical component of the last thrust
            thrust = float(last.thrust) * math.cos(last.roll) * math.cos(last.pitch)
            yaw = float(last.yaw)
        else:
            thrust, yaw = 0.5, 0.0
        trip = Trip(reason, stalled, self._clock())
        self.trip = trip
        try:
            self._level(yaw, thrust)
            self._stop.wait(self.cfg.level_s)
            trip.action = self._hold()
        except Exception as exc:  # noqa: BLE001 (the link may be gone: report, never raise in a thread)
            trip.action = f"failed: {exc}"
        self.tripped.set()
