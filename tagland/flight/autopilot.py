"""The command interface of a PX4-like autopilot, as tagland's edges use it.

The simulator's flight controller implements it directly; the MAVLink server
(`tagland sim --mavlink`) translates MAVLink commands into these calls; `tagland fly`
maps the pilot's setpoints onto MAVSDK calls with the same meaning. Semantics follow PX4:

- `takeoff(alt)`: arm if needed, climb to `alt` metres above home, then HOLD there.
- `hold()`: hold the current position (AUTO.LOITER).
- `set_attitude_target(...)`: the latest offboard attitude target (radians, body FRD in world
  NED, thrust 0..1). Streaming it is required before `start_offboard()`, as in PX4.
- `start_offboard()`: enter OFFBOARD; refused (returns False) if no recent target was streamed.
  If targets stop arriving for longer than PX4's COM_OF_LOSS_T, the autopilot fails safe.
- `land()`: descend at the current horizontal position, detect touchdown, disarm.
"""

from __future__ import annotations

from typing import Protocol

from tagland.types import (
    AttitudeSetpoint,
    FlightMode,
    HoldSetpoint,
    LandSetpoint,
    Setpoint,
    TakeoffSetpoint,
    VehicleState,
)


class Autopilot(Protocol):
    def state(self) -> VehicleState: ...

    def arm(self) -> bool: ...

    def disarm(self) -> bool: ...

    def takeoff(self, altitude_m: float) -> bool: ...

    def hold(self) -> bool: ...

    def land(self) -> bool: ...

    def set_attitude_target(self, roll: float, pitch: float, yaw: float, thrust: float, t: float) -> None: ...

    def start_offboard(self) -> bool: ...


def mode_command(setpoint: Setpoint, vs: VehicleState, last_commanded: type | None = None) -> type | None:
    """The one setpoint -> mode rule: which mode command this setpoint needs now, if any.

    Returns the setpoint's class when its mode must be commanded (AttitudeSetpoint: start
    OFFBOARD; the attitude itself is streamed every step regardless), None when the vehicle is
    already there. Mode commands are sent only on change, as a companion computer would;
    `last_commanded` (the class of the last mode command sent) covers a link whose reported mode
    lags the command (MAVLink: the next heartbeat); an in-process autopilot reports it at once.
    """
    match setpoint:
        case AttitudeSetpoint():
            return AttitudeSetpoint if vs.mode is not FlightMode.OFFBOARD else None
        case TakeoffSetpoint():
            # a take-off that finished hands over to HOLD in the air: do not start it again
            airborne_holding = vs.armed and not vs.landed and vs.mode is FlightMode.HOLD
            done = vs.mode is FlightMode.TAKEOFF or airborne_holding or last_commanded is TakeoffSetpoint
            return None if done else TakeoffSetpoint
        case HoldSetpoint():
            return None if vs.mode is FlightMode.HOLD or last_commanded is HoldSetpoint else HoldSetpoint
        case LandSetpoint():
            done = not vs.armed or vs.mode is FlightMode.LAND or last_commanded is LandSetpoint
            return None if done else LandSetpoint
    return None


def apply_setpoint(autopilot: Autopilot, setpoint: Setpoint, t: float) -> None:
    """Send one pilot setpoint to an in-process autopilot (the simulator's path)."""
    if isinstance(setpoint, AttitudeSetpoint):
        autopilot.set_attitude_target(setpoint.roll, setpoint.pitch, setpoint.yaw, setpoint.thrust, t)
    command = mode_command(setpoint, autopilot.state())
    if command is AttitudeSetpoint:
        autopilot.start_offboard()
    elif command is TakeoffSetpoint:
        autopilot.takeoff(setpoint.altitude_m)
    elif command is HoldSetpoint:
        autopilot.hold()
    elif command is LandSetpoint:
        autopilot.land()
