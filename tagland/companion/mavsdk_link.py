"""PX4 through MAVSDK 4.x (`mavsdk.asyncio`, the native ctypes binding): connect, state, setpoints.

- `MavsdkLink.connect(url, timeout_s)`: one-line UserError if the URL is malformed, cannot be
  opened, or no autopilot answers in time; then waits for the first telemetry of every stream
  the pilot needs (cached MAVSDK getters return defaults before data arrives, so only the
  `subscribe_*` streams are used).
- `state()`: the latest `VehicleState` assembled from those streams.
- `apply(setpoint)`: the pilot's setpoint as MAVSDK calls, mode commands only on change. An
  attitude setpoint outside OFFBOARD is first streamed for `prestream_s` (PX4 refuses OFFBOARD
  without a recent setpoint stream), then `offboard.start()`.
- `level_now(...)` / `hold_now()`: synchronous, thread-safe, for the watchdog thread; after
  `lock_out()` the pilot's setpoints are ignored, so a late step cannot undo the watchdog.
- PX4's STATUSTEXT is logged (`statustexts`; the last failure goes into refusals' error lines),
  RC presence is watched (a mode PX4 enters by itself is "chosen by a human" only with RC), and
  ATTITUDE_TARGET's thrust is kept (`hover_from_hold()`: what PX4 commands to hover in HOLD).
- offboard entry: MAVSDK clears its setpoint on every heartbeat while the vehicle is not in
  OFFBOARD, so `offboard.start()` may answer NO_SETPOINT_SET: the setpoint is sent again and the
  start retried, up to `OFFBOARD_START_TRIES` times.
- arm, takeoff and land are sent again after a TIMEOUT or BUSY, up to `ACTION_TRIES` times,
  unless the telemetry already shows them done (only the ACK was lost).

One `Offboard` plugin object serves both paths: MAVSDK re-sends the last setpoint of each
plugin instance at 20 Hz, so a second instance would keep re-sending a stale attitude.
"""

from __future__ import annotations

import asyncio
import dataclasses
import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor

from tagland.errors import UserError
from tagland.flight.autopilot import mode_command
from tagland.types import (
    AttitudeSetpoint,
    FlightMode,
    HoldSetpoint,
    LandSetpoint,
    Setpoint,
    TakeoffSetpoint,
    VehicleState,
)

from tagland.companion.px4_feedback import Px4Feedback
from tagland.companion.mavsdk_common import (  # noqa: F401 (re-exported: fly and the CLI import them from here)
    OFFBOARD_CONFIRM_S,
    FlyError,
    check_connect_url,
    mode_of,
    quiet_mavsdk_logs,
)


OFFBOARD_START_TRIES = 5
ACTION_TRIES = 3  # arm / takeoff / land, each sent again after a TIMEOUT or BUSY (`_command`)
ACTION_RETRY_WAIT_S = 0.5


class MavsdkLink:
    def __init__(self, mavsdk, system, url: str, prestream_s: float = 0.3) -> None:
        from mavsdk.asyncio.plugins.action import ActionAsync
        from mavsdk.asyncio.plugins.param import ParamAsync
        from mavsdk.asyncio.plugins.telemetry import TelemetryAsync
        from mavsdk.plugins.action import Action
        from mavsdk.plugins.offboard import Offboard

        self.url = url
        self._mavsdk = mavsdk
        self.system = system
        self.action = ActionAsync(system)
        self.telemetry = TelemetryAsync(system)
        self.param = ParamAsync(system)
        # Sync plugins on the underlying system: one Offboard for every caller (see module doc).
        self._offboard = Offboard(system._system)
        self._action_sync = Action(system._system)
        self._pool = ThreadPoolExecutor(max_workers=2, thread_name_prefix="mavsdk-call")
        self._lock = threading.Lock()
        self._locked_out = False
        self.prestream_s = prestream_s
        self._prestream_t0: float | None = None
        self._offboard_start_mono: float | None = None
        self._seen_offboard = False
        self._last_mode_cmd: type | None = None
        self.last_attitude: AttitudeSetpoint | None = None
        self.last_attitude_mono: float | None = None
        self.connected = True
        self.link_lost = asyncio.Event()
        self.events: list[tuple[float, str]] = []  # (monotonic, text) for the log
        self._vs = VehicleState()  # the latest of every stream; time_s: stamped by the caller on its clock
        self._seen: set[str] = set()
        self._tasks: list[asyncio.Task] = []
        self.feedback = Px4Feedback(system, self.state, self.events)

    # ---- connecting -------------------------------------------------------------------------

    @classmethod
    async def connect(cls, url: str, timeout_s: float = 10.0, **kw) -> "MavsdkLink":
        from mavsdk.asyncio import ComponentType, Configuration, Mavsdk, MavsdkConnectionError

        url = check_connect_url(url)
        mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.COMPANION_COMPUTER))
        try:
            await mavsdk.add_any_connection(url)
        except MavsdkConnectionError as exc:
            mavsdk.destroy()
            raise UserError(f"--connect {url}: cannot open ({exc})") from None
        system = await mavsdk.first_autopilot(timeout_s=timeout_s)
        if system is None:
            mavsdk.destroy()
            raise UserError(f"--connect {url}: no autopilot answered within {timeout_s:g} s")
        link = cls(mavsdk, system, url, **kw)
        link._start_streams()
        try:
            await asyncio.wait_for(link._first_data(), timeout_s)
        except asyncio.TimeoutError:
            missing = sorted({"attitude", "position", "velocity", "armed", "landed", "mode"} - link._seen)
            await link.close()
            raise UserError(f"--connect {url}: autopilot found but no {', '.join(missing)} telemetry within "
                            f"{timeout_s:g} s") from None
        return link

    async def _first_data(self) -> None:
        while not {"attitude", "position", "velocity", "armed", "landed", "mode"} <= self._seen:
            await asyncio.sleep(0.02)

    def _start_streams(self) -> None:
        tel = self.telemetry

        def put(**kw):
            self._vs = dataclasses.replace(self._vs, **kw)

        def att(e):
            put(roll=math.radians(e.roll_deg), pitch=math.radians(e.pitch_deg), yaw=math.radians(e.yaw_deg))

        def local(x):
            put(position_ned=(x.position.north_m, x.position.east_m, x.position.down_m))

        streams = {
            "attitude": (tel.subscribe_attitude_euler, att),
            "position": (tel.subscribe_position, lambda p: put(altitude_m=p.relative_altitude_m)),
            "velocity": (tel.subscribe_velocity_ned, lambda x: put(velocity_ned=(x.north_m_s, x.east_m_s, x.down_m_s))),
            "local": (tel.subscribe_position_velocity_ned, local),
            "armed": (tel.subscribe_armed, lambda a: put(armed=bool(a))),
            "landed": (tel.subscribe_landed_state, lambda s: put(landed=s.name == "ON_GROUND")),
            "mode": (tel.subscribe_flight_mode, lambda fm: put(mode=mode_of(fm))),
        }
        fb = self.feedback
        streams.update({
            "statustext": (tel.subscribe_status_text, fb.on_statustext),
            "rc": (tel.subscribe_rc_status, fb.on_rc_status),
        })
        for name, (sub, fn) in streams.items():
            self._tasks.append(asyncio.ensure_future(self._consume(name, sub(), fn)))
        self._tasks.append(asyncio.ensure_future(self._watch_connection()))
        self._tasks.append(asyncio.ensure_future(fb.watch_attitude_target()))

    async def _consume(self, name: str, gen, fn) -> None:
        async for item in gen:
            fn(item)
            self._seen.add(name)

    async def _watch_connection(self) -> None:
        async for connected in self.system.is_connected_state():
            self.connected = bool(connected)
            if not connected:
                self.events.append((time.monotonic(), "link lost (no heartbeat)"))
                self.link_lost.set()

    # ---- state ------------------------------------------------------------------------------

    def state(self) -> VehicleState:
        return self._vs

    def position_ned(self) -> tuple[float, float, float]:
        return self._vs.position_ned

    # ---- setpoints --------------------------------------------------------------------------

    async def _call(self, fn, *args):
        return await asyncio.get_running_loop().run_in_executor(self._pool, fn, *args)

    async def apply(self, sp: Setpoint) -> None:
        """Send one pilot setpoint. Raises FlyError when PX4 refuses what the flight needs."""
        from mavsdk.plugins.action import ActionError
        from mavsdk.plugins.offboard import OffboardError

        if self._locked_out:
            return
        vs = self.state()
        command = mode_command(sp, vs, self._last_mode_cmd)  # the same rule as the simulator's path
        doing = type(sp).__name__.removesuffix("Setpoint").lower()
        try:
            if isinstance(sp, AttitudeSetpoint):
                await self._attitude(sp, vs, start_offboard=command is AttitudeSetpoint)
            elif command is TakeoffSetpoint:
                await self._command(lambda: self.action.set_takeoff_altitude(float(sp.altitude_m)), "takeoff altitude")
                if not vs.armed:
                    doing = "arming"
                    await self._command(self.action.arm, doing, done=lambda v: v.armed)
                doing = "takeoff"
                await self._command(self.action.takeoff, doing, done=lambda v: v.mode is FlightMode.TAKEOFF)
                self._mode_cmd(TakeoffSetpoint)
            elif command is HoldSetpoint:
                await self._call(self._hold_blocking)
                self._mode_cmd(HoldSetpoint)
            elif command is LandSetpoint:
                await self._command(self.action.land, "land", done=lambda v: v.mode is FlightMode.LAND)
                self._mode_cmd(LandSetpoint)
        except ActionError as exc:
            await asyncio.sleep(0.3)  # PX4 sends the reason right after the refusal
            why = self.feedback.last_failure(since=time.monotonic() - 5.0)
            verb = (f"PX4 did not answer {doing} ({ACTION_TRIES} times)" if exc.result.name == "TIMEOUT"
                    else f"PX4 refused {doing}")
            raise FlyError(f"{verb}: {exc.result.name}" + (f" ({why})" if why else "")) from None
        except OffboardError as exc:
            raise FlyError(f"offboard: {exc.result.name}") from None

    async def _command(self, call, doing: str, done=lambda vs: False) -> None:
        """One action, sent again when its answer is lost (TIMEOUT) or PX4 is BUSY: MAVSDK's own
        resends span ~1.5 s, which a loaded link or companion can outlast. A command whose effect
        the telemetry already shows (`done`) was carried out and only its ACK was lost."""
        from mavsdk.plugins.action import ActionError, ActionResult

        for attempt in range(1, ACTION_TRIES + 1):
            try:
                await call()
                return
            except ActionError as exc:
                if exc.result not in (ActionResult.TIMEOUT, ActionResult.BUSY) or attempt == ACTION_TRIES:
                    raise
                await asyncio.sleep(ACTION_RETRY_WAIT_S)
                if done(self.state()):
                    self.events.append((time.monotonic(), f"{doing}: {exc.result.name}, but telemetry shows it done"))
                    return
                self.events.append((time.monotonic(), f"{doing}: {exc.result.name}, sent again ({attempt + 1} of "
                                                      f"{ACTION_TRIES})"))

    def _mode_cmd(self, kind: type) -> None:
        self._last_mode_cmd = kind
        self._prestream_t0 = self._offboard_start_mono = None
        self._seen_offboard = False
        self.events.append((time.monotonic(), f"commanded {kind.__name__.removesuffix('Setpoint').lower()}"))

    async def _attitude(self, sp: AttitudeSetpoint, vs: VehicleState, start_offboard: bool) -> None:
        from mavsdk.plugins.offboard import OffboardError, OffboardResult

        await self._call(self._set_attitude_blocking, sp)
        if not start_offboard:  # already in OFFBOARD
            self._seen_offboard = True
            return
        if self._seen_offboard:  # we were in OFFBOARD and PX4 left it without being asked
            await self._left_offboard(vs)
        now = time.monotonic()
        if self._offboard_start_mono is not None and now - self._offboard_start_mono < OFFBOARD_CONFIRM_S:
            return  # started: the heartbeat (1 Hz on PX4) will show OFFBOARD soon
        if self._offboard_start_mono is not None:
            raise FlyError(f"PX4 accepted offboard but did not enter it within {OFFBOARD_CONFIRM_S:g} s")
        if self._prestream_t0 is None:
            self._prestream_t0 = now  # PX4 wants a setpoint stream before the switch
        if now - self._prestream_t0 < self.prestream_s:
            return
        retry = (OffboardResult.COMMAND_DENIED, OffboardResult.TIMEOUT, OffboardResult.BUSY,
                 OffboardResult.NO_SETPOINT_SET)
        last = None
        for attempt in range(OFFBOARD_START_TRIES):
            try:
                await self._call(self._offboard_start_blocking)
                self._offboard_start_mono = time.monotonic()
                self._last_mode_cmd = AttitudeSetpoint
                self.events.append((time.monotonic(), "offboard started"))
                return
            except OffboardError as exc:
                if exc.result not in retry:
                    raise
                last = exc.result.name
                self.events.append((time.monotonic(), f"offboard start refused ({last}), setpoint resent, retry"))
                await asyncio.sleep(0.1)
                await self._call(self._set_attitude_blocking, sp)  # MAVSDK may have cleared it on a heartbeat
        failure = self.feedback.last_failure(since=self._prestream_t0 or 0.0)
        raise FlyError(f"PX4 refused offboard {OFFBOARD_START_TRIES} times (last: {last})"
                       + (f": {failure}" if failure else ": is the setpoint stream reaching it?"))

    def _offboard_start_blocking(self) -> None:
        self._offboard.start()

    async def _left_offboard(self, vs: VehicleState) -> None:
        """PX4 left OFFBOARD by itself. A mode no human chose (Return; Position or a manual mode
        without RC, i.e. stickless) is not safe over a moving deck: command HOLD. Then stop."""
        unattended = vs.mode == FlightMode.RTL or (  # UNKNOWN: Altitude, Stabilized, Acro... (manual)
            vs.mode in (FlightMode.POSITION, FlightMode.MANUAL, FlightMode.UNKNOWN) and not self.feedback.rc_available)
        why = self.feedback.last_failure(since=(self._offboard_start_mono or 0.0))
        what = f"PX4 left offboard by itself (now {vs.mode.value}{'; ' + why if why else ''})"
        if unattended:
            self.lock_out()
            done = await self._call(self.hold_now)
            raise FlyError(f"{what}, a mode no human chose ({'no RC' if not self.feedback.rc_available else 'automatic'}): "
                           f"{done.upper()} commanded; tagland stops commanding")
        raise FlyError(f"{what}: a failsafe or a human took over; tagland stops commanding")

    async def disarm(self, force: bool) -> None:
        """Disarm; `force` disarms even where PX4 does not think it has landed (MAVSDK kill:
        MAV_CMD_COMPONENT_ARM_DISARM with 21196)."""
        from mavsdk.plugins.action import ActionError

        self.events.append((time.monotonic(), "force-disarm commanded" if force else "disarm commanded"))
        try:
            await (self.action.kill() if force else self.action.disarm())
        except ActionError as exc:  # the guard asks again on its next action; the log says why
            self.events.append((time.monotonic(), f"disarm refused: {exc.result.name}"))

    @property
    def offboard_engaged(self) -> bool:
        """Offboard was started by us (or PX4 reports it) and no other mode was commanded since."""
        return self._offboard_start_mono is not None or self._seen_offboard

    def _set_attitude_blocking(self, sp: AttitudeSetpoint) -> None:
        from mavsdk.plugins.offboard import Attitude

        with self._lock:
            if self._locked_out:
                return
            self._offboard.set_attitude(
                Attitude(math.degrees(sp.roll), math.degrees(sp.pitch), math.degrees(sp.yaw), float(sp.thrust))
            )
            self.last_attitude, self.last_attitude_mono = sp, time.monotonic()

    def _hold_blocking(self) -> None:
        """HOLD: through offboard.stop() while offboard is active (it also ends MAVSDK's re-sending)."""
        if self._offboard.is_active():
            self._offboard.stop()
        else:
            self._action_sync.hold()

    # ---- the watchdog's path (any thread) --------------------------------------------------

    def lock_out(self) -> None:
        """From now on the pilot's setpoints are ignored."""
        with self._lock:
            self._locked_out = True

    def level_now(self, yaw: float, thrust: float) -> None:
        """Level attitude at `thrust` (replaces the stale setpoint MAVSDK keeps re-sending)."""
        from mavsdk.plugins.offboard import Attitude

        with self._lock:
            self._offboard.set_attitude(Attitude(0.0, 0.0, math.degrees(yaw), float(thrust)))
            self.last_attitude = AttitudeSetpoint(0.0, 0.0, yaw, thrust)
            self.last_attitude_mono = time.monotonic()

    def hold_now(self) -> str:
        """HOLD now, or LAND if HOLD is refused; returns what was done."""
        from mavsdk.plugins.action import ActionError
        from mavsdk.plugins.offboard import OffboardError

        try:
            self._hold_blocking()
            return "hold"
        except (ActionError, OffboardError):
            self._action_sync.land()
            return "land"

    async def leave_offboard(self) -> str:
        """Ctrl-C / end of flight: never leave a stale attitude behind. Level, then HOLD (or LAND)."""
        if self.state().mode != FlightMode.OFFBOARD and not self._offboard.is_active():
            return "none"
        self.lock_out()
        last = self.last_attitude
        thrust = last.thrust * math.cos(last.roll) * math.cos(last.pitch) if last else 0.5
        self.level_now(self.state().yaw, thrust)
        return await self._call(self.hold_now)

    async def close(self) -> None:
        for t in self._tasks:
            t.cancel()
        await asyncio.gather(*self._tasks, return_exceptions=True)
        self._pool.shutdown(wait=False, cancel_futures=True)
        self._mavsdk.destroy()
