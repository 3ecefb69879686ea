"""The flight itself: pilot task at `pilot_hz` + vision thread + watchdog thread, until it ends.

Ends (the summary's `outcome`):
- `landed`: the pilot reached `landed` and the vehicle disarmed;
- `aborted`: the pilot gave up (HOLD or LAND where it is, as configured) and the vehicle obeyed;
- `timeout`: `max_duration_s` passed; levelled and left offboard into HOLD;
- `watchdog`: the pilot loop or the camera stalled; the watchdog levelled, then HOLD;
- `link_lost`: no heartbeat; the vehicle's own failsafe (PX4: offboard loss) takes over;
- `refused`: PX4 refused a command the flight needs, or left offboard by itself;
- `interrupted`: Ctrl-C; levelled and left offboard into HOLD (or LAND).
Every outcome but `landed` and `aborted` is an error for the CLI (exit status 1, one line).
"""

from __future__ import annotations

import asyncio
import time
from pathlib import Path

from tagland.types import AttitudeSetpoint, FlightMode, HoldSetpoint, IdleSetpoint
from tagland.companion.flight_log import FlightLog
from tagland.companion.mavsdk_link import FlyError
from tagland.companion.vision_worker import VisionWorker
from tagland.companion.watchdog import Watchdog

ERROR_OUTCOMES = {"timeout", "watchdog", "link_lost", "refused", "interrupted", "camera"}


class FlightLoop:
    def __init__(self, cfg, link, source, camera, board, pilot, log_dir: Path | None, say) -> None:
        self.cfg, self.link, self.pilot, self.say = cfg, link, pilot, say
        self.t0 = time.monotonic()
        self.watchdog = Watchdog(cfg.watchdog, link.level_now, link.hold_now, link.lock_out, lambda: link.last_attitude)
        self.vision = VisionWorker(source, camera, board, link.state, self.t0, cfg.decimate,
                                   on_frame=self.watchdog.feed_camera)
        self.log = FlightLog(log_dir / "telemetry.csv") if log_dir is not None else None
        self.hover_from_vehicle: float | None = None
        self.steps = 0
        self.max_step_gap_s = 0.0
        self.landed_t: float | None = None
        self._announced, self._announced_t = 0, -1.0

    def t(self) -> float:
        return time.monotonic() - self.t0

    async def run(self) -> dict:
        self.watchdog.start()
        self.vision.start()
        outcome, reason = None, ""
        try:
            outcome, reason = await self._loop()
        except FlyError as exc:
            outcome, reason = ("link_lost" if "link lost" in str(exc) else "refused"), str(exc)
        except asyncio.CancelledError:
            done = await self._leave(self.cfg.on_interrupt)
            outcome, reason = "interrupted", f"interrupted: {done}"
            self.say(f"tagland fly: {reason}")
            return self._summary(outcome, reason)
        if outcome == "watchdog":
            trip = self.watchdog.trip
            reason = (f"watchdog: {trip.reason}; level commanded {1000 * (trip.tripped_mono - trip.stalled_mono):.0f} ms "
                      f"after the last sign of life, then {trip.action}")
        elif outcome in ("timeout", "refused", "camera"):
            done = await self._leave("hold")
            reason = f"{reason}; {done}"
        self.say(f"tagland fly: {outcome}: {reason}")
        return self._summary(outcome, reason)

    async def _leave(self, mode: str) -> str:
        """Never leave a stale attitude: level, then HOLD (or LAND)."""
        if self.watchdog.trip is not None or not self.link.connected:
            return "vehicle left to its own failsafe" if not self.link.connected else "watchdog already acted"
        self.watchdog.set_active(False)
        try:
            done = await asyncio.wait_for(self.link.leave_offboard(), 5.0)
            if done == "none":
                if mode == "land":
                    await asyncio.wait_for(self.link.action.land(), 5.0)
                    return "LAND commanded"
                return f"vehicle in {self.link.state().mode.value.upper()}"
            if mode == "land" and done == "hold":
                await asyncio.wait_for(self.link.action.land(), 5.0)
                return "levelled, left offboard, LAND commanded"
            return f"levelled and left offboard into {done.upper()}"
        except Exception as exc:  # noqa: BLE001 (the link may be gone)
            return f"could not leave offboard ({exc.__class__.__name__}: {exc})"

    async def _loop(self) -> tuple[str, str]:
        period = 1.0 / self.cfg.pilot_hz
        next_t = time.monotonic()
        last_step = None
        while True:
            if self.watchdog.trip is not None:
                await asyncio.get_running_loop().run_in_executor(None, self.watchdog.tripped.wait, 5.0)
                return "watchdog", ""
            if self.link.link_lost.is_set():
                return "link_lost", (f"link lost: no heartbeat from the autopilot on {self.link.url}; "
                                     "the vehicle's own failsafe takes over (PX4: offboard loss -> Hold)")
            if self.vision.error == "camera stream ended" and not self.watchdog.active:
                return "camera", "camera stream ended"
            now = time.monotonic()
            if last_step is not None:
                self.max_step_gap_s = max(self.max_step_gap_s, now - last_step)
            last_step = now
            t = now - self.t0
            vs = self.link.state()
            obs = self.vision.observation(vs)
            sp = self.pilot.step(obs, t)
            st = self.pilot.status
            if not isinstance(sp, AttitudeSetpoint):
                self.watchdog.set_active(False)  # leaving offboard: a mode command may wait for its ACK
            await self.link.apply(sp)
            self.steps += 1
            self.watchdog.feed_pilot()
            self.watchdog.set_active(self.link.offboard_engaged)
            if self.log is not None:
                self.log.row(t, vs, self.link.position_ned(), obs, sp, st)
            self._announce(st)
            if st.state == "landed" and not vs.armed:
                self.landed_t = t
                if any(tr.target == "abort" for tr in st.transitions):
                    return "aborted", "pilot aborted, then the vehicle landed where it was"
                return "landed", "pilot landed and the vehicle disarmed"
            if st.state == "abort" and isinstance(sp, (HoldSetpoint, IdleSetpoint)) and vs.mode == FlightMode.HOLD:
                return "aborted", st.transitions[-1].reason if st.transitions else "pilot aborted"
            if t > self.cfg.max_duration_s:
                return "timeout", f"no landing after {self.cfg.max_duration_s:g} s"
            next_t += period
            delay = next_t - time.monotonic()
            if delay < -period:  # fell behind (a slow command): do not burst to catch up
                next_t = time.monotonic()
            await asyncio.sleep(max(0.0, delay))

    def _announce(self, st) -> None:
        for tr in st.transitions:
            if tr.t > self._announced_t or (tr.t == self._announced_t and self._announced == 0):
                self.say(f"tagland fly: t={tr.t:6.1f} s  {tr.source} -> {tr.target}: {tr.reason}")
        if st.transitions:
            self._announced_t, self._announced = st.transitions[-1].t, 1

    def finish(self) -> None:
        self.watchdog.stop()
        self.vision.stop()
        if self.log is not None:
            self.log.close()

    def _summary(self, outcome: str, reason: str) -> dict:
        v, trip = self.vision, self.watchdog.trip
        first = v.first_detection_t
        # as the simulator counts it: from the tag being seen once the climb is over (search -> track)
        track = next((tr.t for tr in self.pilot.status.transitions if tr.target == "track"), None)
        return {
            "outcome": outcome,
            "reason": reason,
            "error": outcome in ERROR_OUTCOMES,
            "flight_time_s": round(self.t(), 3),
            "first_detection_t_s": first,
            "first_track_t_s": track,
            "time_to_land_s": (self.landed_t - track) if self.landed_t is not None and track is not None else None,
            "pilot_steps": self.steps,
            "max_step_gap_s": round(self.max_step_gap_s, 4),
            "frames": v.frames,
            "frames_with_target": v.frames_with_target,
            "detect_ms_mean": round(1000 * v.detect_s / v.frames, 2) if v.frames else None,
            "detect_ms_max": round(1000 * v.detect_max_s, 2),
            "max_frame_gap_s": round(v.max_frame_gap_s, 4),
            "hover_thrust_from_vehicle": self.hover_from_vehicle,
            "watchdog": None if trip is None else {
                "reason": trip.reason, "action": trip.action,
                "reaction_s": round(trip.tripped_mono - trip.stalled_mono, 4),
                "t_s": round(trip.tripped_mono - self.t0, 3),
            },
            "link_events": [(round(m - self.t0, 3), text) for m, text in self.link.events],
            "transitions": [
                {"t": tr.t, "from": tr.source, "to": tr.target, "reason": tr.reason}
                for tr in self.pilot.status.transitions
            ],
        }
