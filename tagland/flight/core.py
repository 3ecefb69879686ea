"""One pilot step, the same on every path: observe -> step -> apply -> record.

The lockstep simulator (simulated clock), `tagland fly` (real time, real vehicle; against
`tagland sim --mavlink` real time with a simulated vehicle) call `FlightCore.step` with their
own clock `t` and their own `observe` / `apply`; nothing of the pilot's logic is forked per path.

The core also keeps what every path needs from the autopilot's states:
- the history (`Observation.vehicle_history`): states stamped with `time_s` on the path's clock,
  oldest first, the last `HISTORY_S`; `remember` adds one (the simulator calls it at 50 Hz, a step
  adds the state it was given);
- the pilot-side facts of the summary (`first_detection_s`, `armed_t`, `touchdown_t`, max tilt
  from the autopilot's attitude), counted as `tagland.flight.summary` says;
- the pilot-side ending (`ending`): how a flight ends when only the vehicle's side is known;
- the touchdown guard (flight/touchdown_guard.py), once for every path: after the pilot's
  touchdown it may replace the setpoint with LAND, or ask for a disarm (`disarm_request`, set for
  the step's `apply` to send: at most every `DISARM_RETRY_S`, again while PX4 refuses it).
"""

from __future__ import annotations

import dataclasses
from collections import deque
from collections.abc import Callable
from typing import Any

from tagland.frames import tilt_deg
from tagland.flight.record import StepRecord, Telemetry
from tagland.flight.summary import Outcome
from tagland.flight.touchdown_guard import GuardAction, TouchdownGuard
from tagland.types import (FlightMode, HoldSetpoint, IdleSetpoint, LandSetpoint, Observation, PilotState, Setpoint,
                           VehicleState)

HISTORY_S = 0.6
DISARM_RETRY_S = 2.0
_NOT_YET = (PilotState.INIT, PilotState.TAKEOFF)  # paper Figure 8: detection starts at altitude
_ON_DECK = (PilotState.TOUCHDOWN, PilotState.LANDED)

Observe = Callable[[VehicleState, tuple[VehicleState, ...]], Observation]


class FlightCore:
    def __init__(self, pilot, telemetry: Telemetry | None = None, *, record_each_step: bool = True,
                 history_s: float = HISTORY_S, guard: TouchdownGuard | None = None) -> None:
        self.pilot = pilot
        self.guard = guard or TouchdownGuard()
        self.disarm_request: GuardAction | None = None  # this step's: the path's apply sends it
        self._disarm_t: float | None = None
        self.telemetry = telemetry
        self.record_each_step = record_each_step  # False: the path records at its own rate (`record`)
        self.history_s = history_s
        self._history: deque[VehicleState] = deque()
        self.setpoint: Setpoint | None = None
        self.observation: Observation | None = None
        self.steps = 0
        self.first_detection_s: float | None = None
        self.armed_t: float | None = None
        self.touchdown_t: float | None = None
        self.max_tilt_deg = 0.0

    @property
    def status(self):
        return self.pilot.status

    @property
    def history(self) -> tuple[VehicleState, ...]:
        return tuple(self._history)

    def remember(self, vehicle: VehicleState) -> None:
        """Add one autopilot state (stamped on the path's clock) to the history."""
        h = self._history
        if h and h[-1].time_s == vehicle.time_s:
            return
        h.append(vehicle)
        while vehicle.time_s is not None and h[0].time_s is not None and vehicle.time_s - h[0].time_s > self.history_s + 1e-6:
            h.popleft()

    def step(self, t: float, vehicle: VehicleState, observe: Observe, apply: Callable[[Setpoint], Any]) -> Any:
        """One pilot step at `t`; returns what `apply` returned (fly's apply is a coroutine it awaits).

        vehicle: the autopilot's state now (stamped with `t` if it has no time of its own).
        observe(vehicle, history) -> Observation: the newest frame's observation.
        """
        if vehicle.time_s is None:
            vehicle = dataclasses.replace(vehicle, time_s=t)
        self.remember(vehicle)
        self._vehicle_facts(t, vehicle)
        before = self.pilot.status.state
        obs = observe(vehicle, self.history)
        if obs.detections and self.first_detection_s is None and before not in _NOT_YET:
            self.first_detection_s = obs.capture_time
        sp = self._guarded(t, vehicle, self.pilot.step(obs, t))
        self.setpoint, self.observation = sp, obs
        self.steps += 1
        if self.touchdown_t is None and self.pilot.status.state in _ON_DECK:
            self.touchdown_t = t
        result = apply(sp)
        if self.record_each_step:
            self.record(t, vehicle)
        return result

    def _guarded(self, t: float, vehicle: VehicleState, sp: Setpoint) -> Setpoint:
        """The touchdown guard's word on the pilot's setpoint: LAND instead, or a disarm beside it."""
        self.disarm_request = None
        act = self.guard.update(t, self.pilot.status.state, vehicle)
        if act is None:
            return sp
        if act.kind == "land":
            return LandSetpoint()
        if self._disarm_t is None or t - self._disarm_t > DISARM_RETRY_S:
            self._disarm_t, self.disarm_request = t, act
        return sp

    def guard_actions(self) -> list[dict]:
        """The touchdown guard's actions, for the summary's `touchdown_guard`."""
        return [{"t": round(t, 3), "action": a.kind, "reason": a.reason} for t, a in self.guard.actions]

    def record(self, t: float, vehicle: VehicleState | None, truth=None, world=None) -> StepRecord:
        """One telemetry row: this instant's vehicle (and truth, and the world's effects) with the last step's decision."""
        rec = StepRecord(t, vehicle, self.setpoint, self.pilot.status, self.observation, truth, world)
        if self.telemetry is not None:
            self.telemetry.record(rec)
        return rec

    def _vehicle_facts(self, t: float, v: VehicleState) -> None:
        if self.armed_t is None and v.armed:
            self.armed_t = t
        if v.armed and not v.landed:
            self.max_tilt_deg = max(self.max_tilt_deg, tilt_deg(v.roll, v.pitch))

    def ending(self, vehicle: VehicleState) -> tuple[Outcome, str] | None:
        """How the flight ended, judged from the pilot and the autopilot's report (no truth)."""
        st = self.pilot.status
        if st.state is PilotState.LANDED and not vehicle.armed:
            if any(tr.target is PilotState.ABORT for tr in st.transitions):
                return Outcome.ABORTED, "pilot aborted, then the vehicle landed where it was"
            return Outcome.LANDED, "pilot landed and the vehicle disarmed"
        if (st.state is PilotState.ABORT and isinstance(self.setpoint, (HoldSetpoint, IdleSetpoint))
                and vehicle.mode is FlightMode.HOLD):
            return Outcome.ABORTED, st.transitions[-1].reason if st.transitions else "pilot aborted"
        return None
