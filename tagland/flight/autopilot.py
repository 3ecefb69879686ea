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
    IdleSetpoint,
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


def apply_setpoint(autopilot: Autopilot, setpoint: Setpoint, t: float) -> None:
    """Send one pilot setpoint to an in-process autopilot (the simulator's path).

    Mode commands are sent only on change, as a companion computer would.
    """
    vs = autopilot.state()
    match setpoint:
        case AttitudeSetpoint(roll=r, pitch=p, yaw=y, thrust=th):
            autopilot.set_attitude_target(r, p, y, th, t)
            if vs.mode is not FlightMode.OFFBOARD:
                autopilot.start_offboard()
        case TakeoffSetpoint(altitude_m=alt):
            # a take-off that finished hands over to HOLD in the air: do not start it again
            airborne_holding = vs.armed and not vs.landed and vs.mode is FlightMode.HOLD
            if vs.mode is not FlightMode.TAKEOFF and not airborne_holding:
                autopilot.takeoff(alt)
        case HoldSetpoint():
            if vs.mode is not FlightMode.HOLD:
                autopilot.hold()
        case LandSetpoint():
            if vs.mode is not FlightMode.LAND and vs.armed:
                autopilot.land()
        case IdleSetpoint():
            pass
