"""PX4's automatic modes as the simulated autopilot follows them: LAND's speed profile, take-off
acceptance, Return's altitude (pure functions of PX4Params), and the mode switches of POSCTL, Return and
the offboard-loss failsafe (`Px4ModesMixin`, part of sim/flight_controller.FlightController)."""

from __future__ import annotations

import math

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


def rtl_return_altitude(px4: PX4Params, distance_m: float, altitude_m: float) -> float:
    """Return's altitude above home, m, for a vehicle `distance_m` from home horizontally at `altitude_m`
    above it (src/modules/navigator/rtl.cpp `calculate_return_alt_from_cone_half_angle`, home as the
    destination): within NAV_ACC_RAD twice the distance; within RTL_MIN_DIST the cone's height at that
    distance, at least 2 x NAV_ACC_RAD; else RTL_RETURN_ALT; never below the vehicle; no cone
    (RTL_CONE_ANG 0): RTL_RETURN_ALT."""
    ret, acc = px4["RTL_RETURN_ALT"], px4["NAV_ACC_RAD"]
    cone = px4["RTL_CONE_ANG"]
    if cone <= 0:
        return max(ret, altitude_m)
    if distance_m <= acc:
        ret = 2.0 * distance_m
    else:
        if distance_m <= px4["RTL_MIN_DIST"]:
            ret = min(distance_m / math.tan(math.radians(min(max(cone, 1.0), 89.0))), ret)
        ret = max(ret, 2.0 * acc)
    return max(ret, altitude_m)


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
        """navigator RTL (RTL_TYPE 0, home): climb in place to the return altitude, fly home at it, land.
        The climb comes first so that a Return started just above the rover does not fly into it."""
        if self._est is None or not self.armed or self.landed:
            return False
        self._set_mode(FlightMode.RTL)
        pn, pe, pd = self._est.pos
        alt = rtl_return_altitude(self.px4, math.hypot(pn - self.home[0], pe - self.home[1]), self.home[2] - pd)
        self._pos_sp = np.array([pn, pe, self.home[2] - alt])
        self._rtl_climbing = True
        return True

    def _rtl_advance(self, north: float, east: float, down: float) -> None:
        """RTL's next leg once this one is reached: the climb (within NAV_MC_ALT_RAD) -> home at that
        altitude; over home (1 m) -> LAND (PX4's RTL_LAND_DELAY 0 lands at once; its yaw to home not modelled)."""
        sn, se, sd = self._pos_sp.tolist()
        if self._rtl_climbing:
            if takeoff_reached(self.px4, down - sd):
                self._rtl_climbing = False
                self._pos_sp = np.array([self.home[0], self.home[1], sd])
        elif math.hypot(sn - north, se - east) < 1.0:
            self.land()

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
