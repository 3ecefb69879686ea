"""PX4's offboard-loss rule, the one definition the simulated autopilot, the MAVLink server and
`tagland fly` share.

In OFFBOARD, no attitude setpoint for longer than COM_OF_LOSS_T seconds is an offboard loss (PX4
then switches to its COM_OBL_RC_ACT action); a setpoint older than that also makes PX4 refuse to
enter OFFBOARD.

What PX4 then does: the chain from COM_OBL_RC_ACT to a flight mode, following PX4-Autopilot
src/modules/commander/failsafe/failsafe.cpp:
- `Failsafe::fromOffboardLossActParam`: COM_OBL_RC_ACT 0 Position (PX4's default, also any unknown
  value), 1 Altitude, 2 Stabilized, 3 Return, 4 Land, 5 Hold, 6 Terminate, 7 Disarm;
- the manual-mode fallbacks (0-2) need RC. Up to v1.16.0 PX4 entered Position mode without RC
  anyway (stickless position hold); PR 26289 (main, backported to 1.16.1 in PR 26391) runs the
  RC-loss action NAV_RCL_ACT instead (`fromNavDllOrRclActParam`: 1 Hold, 2 Return (default),
  3 Land, 5 Terminate, 6 Disarm; 0 "disabled" leaves nothing to do: we hold).
The simulated vehicle has no RC. Pure: parameters in, action out.
"""

from __future__ import annotations

from dataclasses import dataclass

from tagland.types import FlightMode

COM_OF_LOSS_T_S = 1.0  # PX4's default


def setpoint_overdue(last_setpoint_t: float | None, t: float, timeout_s: float = COM_OF_LOSS_T_S) -> bool:
    return last_setpoint_t is None or t - last_setpoint_t > timeout_s


def offboard_lost(mode: FlightMode, last_setpoint_t: float | None, t: float, timeout_s: float = COM_OF_LOSS_T_S) -> bool:
    return mode is FlightMode.OFFBOARD and setpoint_overdue(last_setpoint_t, t, timeout_s)


OBL_NAMES = {0: "Position", 1: "Altitude", 2: "Stabilized", 3: "Return", 4: "Land", 5: "Hold",
             6: "Terminate", 7: "Disarm"}
RCL_NAMES = {0: "disabled", 1: "Hold", 2: "Return", 3: "Land", 5: "Terminate", 6: "Disarm"}
# FlightMode or "disarm" (terminate and disarm both stop the motors: the vehicle falls)
_OBL_ACTION = {3: FlightMode.RTL, 4: FlightMode.LAND, 5: FlightMode.HOLD, 6: "disarm", 7: "disarm"}
_RCL_ACTION = {0: FlightMode.HOLD, 1: FlightMode.HOLD, 2: FlightMode.RTL, 3: FlightMode.LAND, 5: "disarm", 6: "disarm"}


@dataclass(frozen=True)
class OffboardLossAction:
    action: FlightMode | str  # a FlightMode, or "disarm"
    why: str  # the chain in words, e.g. "COM_OBL_RC_ACT 0 (Position) without RC -> NAV_RCL_ACT 2 (Return)"


def offboard_loss_action(com_obl_rc_act: int, nav_rcl_act: int, rc_present: bool = False,
                         position_without_rc: bool = False) -> OffboardLossAction:
    """PX4's reaction to offboard loss. `position_without_rc`: PX4 <= 1.16.0 (before PR 26289)."""
    obl = int(com_obl_rc_act)
    name = OBL_NAMES.get(obl, "Position")
    head = f"COM_OBL_RC_ACT {obl} ({name})"
    if obl in _OBL_ACTION:
        return OffboardLossAction(_OBL_ACTION[obl], head)
    if rc_present or (position_without_rc and name == "Position"):
        mode = FlightMode.POSITION if name == "Position" else FlightMode.MANUAL
        return OffboardLossAction(mode, head + (" with RC" if rc_present else " without RC (PX4 <= 1.16.0)"))
    rcl = int(nav_rcl_act)
    action = _RCL_ACTION.get(rcl, FlightMode.RTL)
    return OffboardLossAction(action, f"{head} without RC -> NAV_RCL_ACT {rcl} ({RCL_NAMES.get(rcl, '?')})")


def leads_to_hold_or_land(com_obl_rc_act: int) -> bool:
    """Offboard loss ends in Hold or Land on every PX4 version, with or without RC."""
    return _OBL_ACTION.get(int(com_obl_rc_act)) in (FlightMode.HOLD, FlightMode.LAND)
