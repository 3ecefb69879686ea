"""PX4's offboard-loss rule, the one definition the simulated autopilot and the MAVLink server share.

In OFFBOARD, no attitude setpoint for longer than COM_OF_LOSS_T seconds is an offboard loss (PX4
then switches to its COM_OBL_RC_ACT action); a setpoint older than that also makes PX4 refuse to
enter OFFBOARD.
"""

from __future__ import annotations

from tagland.types import FlightMode

COM_OF_LOSS_T_S = 1.0  # PX4's default


def setpoint_overdue(last_setpoint_t: float | None, t: float, timeout_s: float = COM_OF_LOSS_T_S) -> bool:
    return last_setpoint_t is None or t - last_setpoint_t > timeout_s


def offboard_lost(mode: FlightMode, last_setpoint_t: float | None, t: float, timeout_s: float = COM_OF_LOSS_T_S) -> bool:
    return mode is FlightMode.OFFBOARD and setpoint_overdue(last_setpoint_t, t, timeout_s)
