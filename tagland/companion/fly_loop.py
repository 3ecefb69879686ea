"""The flight itself: pilot task at `pilot_hz` + vision thread + watchdog thread, until it ends.

Ends (the summary's `outcome`):
- `landed`: the pilot reached `landed` and the vehicle disarmed (PX4's land detector and auto-disarm,
  or the touchdown guard's command, flight/touchdown_guard.py, with its evidence in `touchdown_guard`);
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
import dataclasses
import threading
import time
from collections import deque
from pathlib import Path

from tagland.companion.mavsdk_link import FlyError
from tagland.companion.vision_worker import VisionWorker
from tagland.companion.watchdog import Watchdog
from tagland.flight.core import FlightCore
from tagland.flight.record import Telemetry
from tagland.flight.summary import FlightSummary, Outcome, latency_of, transitions_of
from tagland.flight.touchdown_guard import TouchdownGuard
from tagland.types import AttitudeSetpoint, PilotState

_BEFORE_OFFBOARD = (PilotState.INIT, PilotState.TAKEOFF, PilotState.SEARCH)

HISTORY_HZ = 50.0
STATES_KEPT = 100  # 2 s at HISTORY_HZ: older frames are not used anyway
ERROR_OUTCOMES = {Outcome.TIMEOUT, Outcome.WATCHDOG, Outcome.LINK_LOST, Outcome.REFUSED, Outcome.INTERRUPTED,
                  Outcome.CAMERA}


class FlightLoop:
    def __init__(self, cfg, link, source, camera, board, pilot, log_dir: Path | None, say, setup=None,
                 hints=None) -> None:
        self.cfg, self.link, self.pilot, self.say = cfg, link, pilot, say
        self.hints = hints  # companion/target_hint.TargetHintSource: the rover's own position, if given
        self.setup = setup  # companion/px4_setup.Px4Setup: the vehicle's parameters
        self.t0 = time.monotonic()
        self.watchdog = Watchdog(cfg.watchdog, link.level_now, link.hold_now, link.lock_out, lambda: link.last_attitude)
        self._states: deque = deque(maxlen=STATES_KEPT)  # (fly t, VehicleState), for the vision thread
        self._states_lock = threading.Lock()
        self._next_step_mono: float | None = None  # when the pilot's next step is due (paces the vision thread)
        self.vision = VisionWorker(source, camera, board, self.state_at, self.t0, cfg.decimate,
                                   on_frame=self.watchdog.feed_camera, next_step=lambda: self._next_step_mono)
        self.flight_log = _flight_log(log_dir, camera, board, cfg.foxglove)
        self.log = Telemetry(log_dir / "telemetry.csv" if log_dir is not None else None,
                             also=[self.flight_log] if self.flight_log else ()) \
            if log_dir is not None or self.flight_log is not None else None
        self._logged_frame = None
        self.guard = TouchdownGuard(setup.guard_limits() if setup is not None else None)
        self.core = FlightCore(pilot, self.log, guard=self.guard)
        self.hover_from_vehicle: float | None = None  # ATTITUDE_TARGET thrust at steady speed, seeded into the pilot
        self.steps = 0
        self.max_step_gap_s = 0.0
        self.ended_t: float | None = None
        self._announced, self._announced_t = 0, -1.0

    def t(self) -> float:
        return time.monotonic() - self.t0

    async def run(self) -> dict:
        self.watchdog.start()
        self.vision.start()
        history = asyncio.ensure_future(self._keep_history())
        try:
            return await self._run()
        finally:
            history.cancel()

    async def _run(self) -> dict:
        outcome, reason = None, ""
        try:
            outcome, reason = await self._loop()
        except FlyError as exc:
            outcome, reason = (Outcome.LINK_LOST if "link lost" in str(exc) else Outcome.REFUSED), str(exc)
        except asyncio.CancelledError:
            done = await self._leave(self.cfg.on_interrupt)
            outcome, reason = Outcome.INTERRUPTED, f"interrupted: {done}"
            self.say(f"tagland fly: {reason}")
            return self._summary(outcome, reason)
        if outcome is Outcome.WATCHDOG:
            trip = self.watchdog.trip
            reason = (f"watchdog: {trip.reason}; level commanded {1000 * (trip.tripped_mono - trip.stalled_mono):.0f} ms "
                      f"after the last sign of life, then {trip.action}")
        elif outcome in (Outcome.TIMEOUT, Outcome.REFUSED, Outcome.CAMERA):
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

    async def _loop(self) -> tuple[Outcome, str]:
        period = 1.0 / self.cfg.pilot_hz
        next_t = time.monotonic()
        last_step = None
        while True:
            if self.watchdog.trip is not None:
                await asyncio.get_running_loop().run_in_executor(None, self.watchdog.tripped.wait, 5.0)
                return Outcome.WATCHDOG, ""
            if self.link.link_lost.is_set():
                loss = self.setup.notes[-1] if self.setup is not None and self.setup.notes else "offboard loss"
                return Outcome.LINK_LOST, (f"link lost: no heartbeat from the autopilot on {self.link.url}; "
                                           f"the vehicle's own failsafe takes over (PX4: {loss})")
            if self.vision.error == "camera stream ended" and not self.watchdog.active:
                return Outcome.CAMERA, "camera stream ended"
            now = time.monotonic()
            if last_step is not None:
                self.max_step_gap_s = max(self.max_step_gap_s, now - last_step)
            last_step = now
            t = now - self.t0
            vs = self.link.state()
            self._seed_hover()
            await self.core.step(t, vs, self._observe, self._apply)
            self._log_frame()
            st = self.pilot.status
            self.steps += 1
            self.watchdog.feed_pilot()
            self.watchdog.set_active(self.link.offboard_engaged)
            self._announce(st)
            ending = self.core.ending(vs)
            if ending is not None:
                self.ended_t = t
                return ending
            if t > self.cfg.max_duration_s:
                return Outcome.TIMEOUT, f"no landing after {self.cfg.max_duration_s:g} s"
            next_t += period
            delay = next_t - time.monotonic()
            if delay < -period:  # fell behind (a slow command): do not burst to catch up
                next_t = time.monotonic()
            self._next_step_mono = next_t
            await asyncio.sleep(max(0.0, delay))

    async def _keep_history(self) -> None:
        """The autopilot's state at HISTORY_HZ on the fly clock, as the simulator keeps it."""
        while True:
            vs = dataclasses.replace(self.link.state(), time_s=self.t())
            self.core.remember(vs)
            with self._states_lock:
                self._states.append(vs)
            await asyncio.sleep(1.0 / HISTORY_HZ)

    def state_at(self, t: float):
        """The autopilot state nearest to fly time t (thread-safe: the vision thread asks)."""
        with self._states_lock:
            states = tuple(self._states)
        if not states or t >= states[-1].time_s:
            return self.link.state()
        return min(states, key=lambda s: abs(s.time_s - t))

    def _log_frame(self) -> None:
        """The frame the pilot just used, once, into flight.mcap (at its arrival on the fly clock)."""
        frame, obs = self.vision.last_frame, self.core.observation
        if self.flight_log is None or frame is None or frame is self._logged_frame or obs is None:
            return
        t = frame.received_mono - self.t0
        if obs.capture_time is None or abs(obs.capture_time - t) > 1e-6:
            return  # a newer frame arrived after the step read its observation: its turn comes next step
        self._logged_frame = frame
        image = frame.image
        if image.ndim == 3:
            import cv2

            image = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        self.flight_log.frame(t, image, obs.detections, self.pilot.status.cell)

    def _observe(self, vs, history):
        hint = self.hints.latest(self.t0) if self.hints is not None else None
        return dataclasses.replace(self.vision.observation(vs), vehicle_history=history, target_hint=hint)

    async def _apply(self, sp):
        act = self.core.disarm_request  # the touchdown guard's (flight/core.py)
        if act is not None:
            self.say(f"tagland fly: t={self.t():6.1f} s  {act.reason}")
            await self.link.disarm(force=act.kind == "force_disarm")
        if not isinstance(sp, AttitudeSetpoint):
            self.watchdog.set_active(False)  # leaving offboard: a mode command may wait for its ACK
        await self.link.apply(sp)

    def _seed_hover(self) -> None:
        """Until OFFBOARD, seed the pilot's vertical loop with the thrust PX4 commands to hover (the latest
        steady HOLD / TAKEOFF second, companion/px4_feedback.py)."""
        if not self.cfg.use_vehicle_hover:
            return
        if self.pilot.status.state not in _BEFORE_OFFBOARD or self.link.offboard_engaged:
            return
        h = self.link.feedback.hover_from_hold()
        vertical = getattr(self.pilot, "vertical", None)  # the pilot's vertical-speed loop (control/thrust.py)
        if h is not None and vertical is not None:
            t = self.pilot.config.thrust
            vertical.hover = min(max(h, t.hover_min), t.hover_max)
            self.hover_from_vehicle = round(h, 4)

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
        if self.flight_log is not None:
            self.flight_log.close()

    def _summary(self, outcome: Outcome, reason: str) -> dict:
        v, trip, core = self.vision, self.watchdog.trip, self.core
        end_t = self.ended_t if self.ended_t is not None else self.t()
        td, first = core.touchdown_t, core.first_detection_s
        return FlightSummary(
            outcome=outcome,
            outcome_reason=reason,
            touchdown_time_s=_r(td),
            first_detection_s=_r(first),
            time_to_land_s=_r(td - first) if td is not None and first is not None else None,
            flight_time_s=_r((td if td is not None else end_t) - (core.armed_t or 0.0)),
            max_tilt_deg=round(core.max_tilt_deg, 2),
            pilot=config.model_dump() if (config := getattr(self.pilot, "config", None)) is not None else None,
            pilot_transitions=transitions_of(self.pilot.status),
            latency_estimate_s=latency_of(self.pilot.status),
            touchdown_guard=core.guard_actions(),
            autopilot_events=[{"t": round(m - self.t0, 3), "event": text} for m, text in self.link.events],
            pilot_hz=self.cfg.pilot_hz,
            wall_time_s=_r(self.t()),
            realtime={
                "error": outcome in ERROR_OUTCOMES,
                "pilot_steps": self.steps,
                "max_step_gap_s": round(self.max_step_gap_s, 4),
                "frames": v.frames,
                "frames_with_target": v.frames_with_target,
                "first_frame_with_target_s": _r(v.first_detection_t),  # any time, take-off included
                "detect_ms_mean": round(1000 * v.detect_s / v.frames, 2) if v.frames else None,
                "detect_ms_max": round(1000 * v.detect_max_s, 2),
                "max_frame_gap_s": round(v.max_frame_gap_s, 4),
                "hover_thrust_from_vehicle": self.hover_from_vehicle,
                "target_hint": self.hints.report() if self.hints is not None else None,
                "statustext": [(round(m - self.t0, 3), sev, text) for m, sev, text in self.link.feedback.statustexts[-50:]],
                "watchdog": None if trip is None else {
                    "reason": trip.reason, "action": trip.action,
                    "reaction_s": round(trip.tripped_mono - trip.stalled_mono, 4),
                    "t_s": round(trip.tripped_mono - self.t0, 3),
                },
            },
        ).to_dict()


def _r(x, nd: int = 3):
    return None if x is None else round(x, nd)


def _flight_log(log_dir: Path | None, camera, board, live: bool):
    """flight.mcap in --out (and, live, the Foxglove server on loopback)."""
    if log_dir is None and not live:
        return None
    from tagland.flight.flight_log import FlightLog

    return FlightLog(log_dir / "flight.mcap" if log_dir is not None else None, camera, board, live=live)
