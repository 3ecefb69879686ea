"""The PX4 parameters `tagland fly` reads, checks and changes at connect, and puts back at exit.

Reads (before anything is armed; PX4's defaults in brackets):
- MPC_MANTHR_MIN [0.08]: the touchdown thrust. In OFFBOARD attitude PX4's land detector accepts
  only thrust <= MPC_MANTHR_MIN + 0.01 (MulticopterLandDetector::_get_maybe_landed_state), so the
  pilot's touchdown `min_thrust` becomes the vehicle's MPC_MANTHR_MIN (through its configuration);
- LNDMC_XY_VEL_MAX [1.5], LNDMC_Z_VEL_MAX [0.25], LNDMC_TRIG_TIME [1.0], COM_DISARM_LAND [2.0]:
  the touchdown guard's limits (flight/touchdown_guard.py);
- COM_OBL_RC_ACT [0], NAV_RCL_ACT [2], COM_OF_LOSS_T [1.0]: what PX4 does when tagland's setpoints
  stop (commander/failsafe/failsafe.cpp; flight/failsafe.py). Only 5 (Hold) and 4 (Land) are
  safe over a moving deck on every PX4 version: 0 (Position) without RC is stickless Position up to
  v1.16.0 and NAV_RCL_ACT (default Return: back to the arming point, where the deck no longer is)
  after PX4 PR 26289. Anything else refuses to fly, one line, unless `--set-failsafe hold|land`
  lets tagland set it (and put it back at exit);
- MIS_TAKEOFF_ALT: MAVSDK's take-off altitude writes it and PX4 saves it, so it is put back at exit;
- MPC_THR_HOVER [0.5]: reported only; the pilot's hover thrust comes from what PX4 commands in
  HOLD (ATTITUDE_TARGET.thrust), since MPC_THR_HOVER is a static parameter, not PX4's estimate.
"""

from __future__ import annotations

import asyncio
import math
from dataclasses import dataclass, field

from tagland.errors import UserError
from tagland.flight.failsafe import OBL_NAMES, RCL_NAMES, leads_to_hold_or_land, offboard_loss_action
from tagland.flight.touchdown_guard import GuardLimits

FLOAT_PARAMS = ("MPC_MANTHR_MIN", "LNDMC_XY_VEL_MAX", "LNDMC_Z_VEL_MAX", "LNDMC_TRIG_TIME", "COM_DISARM_LAND",
                "COM_OF_LOSS_T", "MIS_TAKEOFF_ALT", "MPC_THR_HOVER")
INT_PARAMS = ("COM_OBL_RC_ACT", "NAV_RCL_ACT")
SAFE_OBL = {"hold": 5, "land": 4}
PARAM_TIMEOUT_S = 3.0


@dataclass
class Px4Setup:
    values: dict[str, float | None]
    changed: dict[str, float] = field(default_factory=dict)  # name -> the value to put back
    notes: list[str] = field(default_factory=list)

    def get(self, name: str, default: float) -> float:
        v = self.values.get(name)
        return default if v is None or not math.isfinite(v) else float(v)

    def guard_limits(self) -> GuardLimits:
        return GuardLimits.from_px4(self.get)

    def touchdown_thrust(self) -> float | None:
        """The vehicle's MPC_MANTHR_MIN (PX4 accepts up to it + 0.01 in OFFBOARD), if it has one."""
        v = self.values.get("MPC_MANTHR_MIN")
        return float(v) if v is not None and math.isfinite(v) and 0.0 <= v < 0.5 else None


async def _get(param, name: str, is_int: bool) -> float | None:
    try:
        fn = param.get_param_int if is_int else param.get_param_float
        return float(await asyncio.wait_for(fn(name), PARAM_TIMEOUT_S))
    except Exception:  # noqa: BLE001 (ParamError: no such parameter on this vehicle; timeout)
        return None


async def _set(param, name: str, value: float, is_int: bool) -> None:
    fn = param.set_param_int if is_int else param.set_param_float
    await asyncio.wait_for(fn(name, int(value) if is_int else float(value)), PARAM_TIMEOUT_S)


async def read_and_check(param, set_failsafe: str | None, say) -> Px4Setup:
    """Read fly's parameters; refuse (UserError) an offboard-loss action that is not Hold or Land,
    or set it when `set_failsafe` ("hold" / "land") consents. Nothing is armed yet."""
    values = {n: await _get(param, n, False) for n in FLOAT_PARAMS}
    values.update({n: await _get(param, n, True) for n in INT_PARAMS})
    setup = Px4Setup(values)
    obl, rcl = values["COM_OBL_RC_ACT"], values["NAV_RCL_ACT"]
    if obl is None:
        raise UserError("PX4 parameter COM_OBL_RC_ACT unreadable: cannot tell what the vehicle does when offboard "
                        "setpoints stop; refusing to fly")
    if not leads_to_hold_or_land(obl):
        chain = offboard_loss_action(obl, rcl if rcl is not None else 2)
        what = (f"COM_OBL_RC_ACT = {int(obl)} ({OBL_NAMES.get(int(obl), 'Position')})"
                + (f", NAV_RCL_ACT = {int(rcl)} ({RCL_NAMES.get(int(rcl), '?')})" if rcl is not None else ""))
        if set_failsafe is None:
            raise UserError(f"PX4 {what}: on offboard loss without RC it would go to {_mode_words(chain.action)}, "
                            "not Hold or Land, over a moving deck; set COM_OBL_RC_ACT to 5 (Hold) or 4 (Land), or "
                            "pass --set-failsafe hold|land to let tagland set it for this flight")
        new = SAFE_OBL[set_failsafe]
        await _set(param, "COM_OBL_RC_ACT", new, True)
        if await _get(param, "COM_OBL_RC_ACT", True) != new:
            raise UserError(f"--set-failsafe {set_failsafe}: PX4 did not take COM_OBL_RC_ACT = {new}; refusing to fly")
        setup.changed["COM_OBL_RC_ACT"] = obl
        setup.notes.append(f"{what} -> COM_OBL_RC_ACT = {new} ({OBL_NAMES[new]}) for this flight (--set-failsafe)")
        say(f"tagland fly: {setup.notes[-1]}")
    loss_t = values["COM_OF_LOSS_T"]
    final = SAFE_OBL[set_failsafe] if "COM_OBL_RC_ACT" in setup.changed else int(obl)
    setup.notes.append(f"offboard loss after COM_OF_LOSS_T = {loss_t if loss_t is not None else '?'} s -> "
                       f"{OBL_NAMES[final]}")
    if values["MIS_TAKEOFF_ALT"] is not None:
        setup.changed.setdefault("MIS_TAKEOFF_ALT", values["MIS_TAKEOFF_ALT"])  # MAVSDK's take-off writes it
    return setup


async def restore(param, setup: Px4Setup, connected: bool = True) -> list[str]:
    """Put back every parameter fly changed; returns what could not be restored (one phrase each)."""
    failed = []
    for name, value in setup.changed.items():
        if not connected:
            failed.append(f"{name} not restored to {value:g} (link lost): set it back on the vehicle")
            continue
        try:
            await _set(param, name, value, name in INT_PARAMS)
        except Exception as exc:  # noqa: BLE001 (the link may be gone)
            failed.append(f"{name} not restored to {value:g} ({exc.__class__.__name__})")
    return failed


def _mode_words(action) -> str:
    return "a disarm (the vehicle falls)" if action == "disarm" else {
        "position": "Position mode (stickless: nobody flies it)", "rtl": "Return (to the arming point, where the deck "
        "no longer is)", "manual": "a manual mode with nobody on the sticks"}.get(getattr(action, "value", ""), str(action))
