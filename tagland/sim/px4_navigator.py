"""PX4's automatic modes as the simulated autopilot follows them: LAND's speed profile, take-off
acceptance (pure functions of PX4Params), and the mode switches of POSCTL, Return and the
offboard-loss failsafe (`Px4ModesMixin`, part of sim/flight_controller.FlightController)."""

from __future__ import annotations

import numpy as np

from tagland.flight.failsafe import offboard_loss_action
from tagland.sim.px4_params import PX4Params
from tagland.types import FlightMode


def land_speed(px4: PX4Params, height_m: float) -> float:
    """LAND descent speed, m/s down: MPC_Z_VEL_MAX_DN above MPC_LAND_ALT1, MPC_LAND_SPEED below
    MPC_LAND_ALT2, linear between (PX4-Autopilot src/modules/flight_mode_manager/tasks/Auto/
    FlightTaskAuto.cpp, `_prepareLandSetpoints`, `math::interpolate`). Height above home: the
    simulated vehicle has no range finder (so no MPC_LAND_CRWL either)."""
    lo, hi = px4["MPC_LAND_ALT2"], px4["MPC_LAND_ALT1"]
    slow, fast = px4["MPC_LAND_SPEED"], px4["MPC_Z_VEL_MAX_DN"]
    if height_m <= lo or hi <= lo:
        return slow
    return fast if height_m >= hi else slow + (fast - slow) * (height_m - lo) / (hi - lo)


def takeoff_reached(px4: PX4Params, altitude_error_m: float) -> bool:
    """Take-off done within NAV_MC_ALT_RAD of the altitude (src/modules/navigator/takeoff.cpp,
    `Takeoff::on_active` -> `is_mission_item_reached_or_completed`); then PX4 loiters there."""
    return abs(altitude_error_m) < px4["NAV_MC_ALT_RAD"]


class Px4ModesMixin:
    """Mode switches of the simulated autopilot (uses FlightController's state: _est, home, px4...)."""

    def position_mode(self) -> bool:
        """POSCTL as a GCS commands it; without RC its sticks are centred: hold."""
        if self._est is None:
            return False
        self._enter_hold()
        self._set_mode(FlightMode.POSITION)
        return True

    def return_to_launch(self) -> bool:
        if self._est is None or not self.armed or self.landed:
            return False
        self._set_mode(FlightMode.RTL)
        self._pos_sp = np.array([self.home[0], self.home[1], self._est.pos[2]])
        return True

    def _offboard_lost(self) -> None:
        """commander failsafe: offboard loss -> PX4's chain from COM_OBL_RC_ACT (flight/failsafe.py)."""
        chain = offboard_loss_action(self.px4["COM_OBL_RC_ACT"], self.px4["NAV_RCL_ACT"],
                                     position_without_rc=self.position_without_rc)
        self.failsafe = chain.why
        self._log(f"offboard lost: {chain.why}")
        act = chain.action
        if act == "disarm":
            self.disarm(force=True)
        elif act == FlightMode.LAND:
            self.land()
        elif act == FlightMode.RTL:
            self.return_to_launch() or self.land()
        else:
            self._enter_hold()
            self._set_mode(act)  # HOLD, or POSITION held without sticks
