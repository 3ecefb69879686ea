"""PX4's multicopter land detector, for the simulated autopilot.

Follows PX4-Autopilot src/modules/land_detector/MulticopterLandDetector.cpp
(`_get_ground_contact_state`, `_get_maybe_landed_state`, `_get_landed_state`) and
LandDetector.cpp (`Run`: three hysteresis stages, each LNDMC_TRIG_TIME / 3 from false to true,
immediately back to false):

1. ground contact: thrust setpoint at most MPC_THR_MIN + 30 % of (hover - MPC_THR_MIN) (60 % while
   the hover-thrust estimate is valid), no vertical movement (|vz| <= LNDMC_Z_VEL_MAX, x2.5 once
   maybe-landed), no horizontal movement (|v_xy| <= LNDMC_XY_VEL_MAX); with climb-rate control
   (every position mode, LAND) also a commanded descent, until maybe-landed;
2. maybe landed: ground contact (its hysteresis state), thrust at most MPC_THR_MIN + 10 % of
   (hover - MPC_THR_MIN) with climb-rate control, and at most MPC_MANTHR_MIN + 0.01 without
   (OFFBOARD attitude: PX4's default 0.09), roll/pitch rate below LNDMC_ROT_MAX (x2.5 once
   maybe-landed);
3. landed: maybe landed (its hysteresis state).

So a companion flying OFFBOARD attitude must command thrust <= MPC_MANTHR_MIN + 0.01 at touchdown,
and no deck faster than LNDMC_XY_VEL_MAX is ever detected as ground. Not modelled: free fall
detection and the distance-sensor checks (the simulated vehicle has no range finder, so PX4's
hysteresis factor stays 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# PX4's `_in_descend` compares the trajectory setpoint's vz with DESCENT_TRAJECTORY_VZ_THRESHOLD
# (MulticopterLandDetector.h); a commanded descent of a few cm/s counts.
DESCENT_VZ_THRESHOLD_M_S = 0.05
HTE_STALE_S = 1.0  # hover_thrust_estimate older than this is not valid (`_get_ground_contact_state`)


@dataclass
class LandDetectorInput:
    """One step: thrust setpoint (normalised 0..1), velocity (world NED, m/s), body rates (FRD, rad/s)."""

    dt: float
    armed: bool
    climb_rate_control: bool  # vehicle_control_mode.flag_control_climb_rate_enabled
    vz_setpoint: float | None  # trajectory setpoint vz (NED, + down) when climb-rate controlled
    thrust: float
    vel: tuple[float, float, float]
    omega: tuple[float, float, float]


class Hysteresis:
    """PX4's systemlib::Hysteresis as the land detector sets it: true after `rise_s` of true input,
    false at once."""

    def __init__(self) -> None:
        self.state = False
        self._true_for = 0.0

    def update(self, value: bool, dt: float, rise_s: float) -> bool:
        if not value:
            self.state, self._true_for = False, 0.0
        else:
            self._true_for += dt
            if self._true_for >= rise_s - 1e-9:
                self.state = True
        return self.state


class MulticopterLandDetector:
    def __init__(self, c, hover_thrust: float) -> None:
        """c: the vehicle's PX4Params (MPC_THR_MIN, MPC_MANTHR_MIN, LNDMC_*, read live); hover_thrust:
        what PX4's hover-thrust estimator converges to (the model's true hover, setpoint units)."""
        self.c = c
        self.hover = hover_thrust
        self.ground_contact, self.maybe_landed, self.landed = Hysteresis(), Hysteresis(), Hysteresis()
        self._hte_last_valid = -math.inf
        self._hte_valid = False
        self._in_descend = False
        self.now = 0.0

    def reset(self, landed: bool = False) -> None:
        for h in (self.ground_contact, self.maybe_landed, self.landed):
            h.state, h._true_for = landed, 0.0

    def update(self, x: LandDetectorInput) -> bool:
        """Advance one step; returns the landed state."""
        self.now += x.dt
        stage = self.c["LNDMC_TRIG_TIME"] / 3.0  # LandDetector::_update_params, hysteresis factor 1
        if not x.armed:  # PX4: disarmed counts as landed in every stage
            self.reset(landed=True)
            return True
        # LandDetector::Run evaluates every stage on the previous hysteresis states, then updates them
        gc = self._ground_contact_state(x)
        ml = self._maybe_landed_state(x)
        landed = self.maybe_landed.state
        self.ground_contact.update(gc, x.dt, stage)
        self.maybe_landed.update(ml, x.dt, stage)
        return self.landed.update(landed, x.dt, stage)

    def _ground_contact_state(self, x: LandDetectorInput) -> bool:
        c = self.c
        # The hover-thrust estimator runs under climb-rate control only (mc_hover_thrust_estimator);
        # its last estimate stays in use, but is "valid" for HTE_STALE_S after it stopped.
        if x.climb_rate_control:
            self._hte_last_valid = self.now
        valid = self.now - self._hte_last_valid < HTE_STALE_S
        if not self._in_descend or valid:  # keep a valid estimate through the descent
            self._hte_valid = valid
        z_lim = c["LNDMC_Z_VEL_MAX"] * (2.5 if self.maybe_landed.state else 1.0)
        vertical_movement = abs(x.vel[2]) > z_lim
        horizontal_movement = math.hypot(x.vel[0], x.vel[1]) > c["LNDMC_XY_VEL_MAX"]
        pct = 0.6 if self._hte_valid else 0.3
        contact = x.thrust <= c["MPC_THR_MIN"] + (self.hover - c["MPC_THR_MIN"]) * pct
        if x.climb_rate_control:
            self._in_descend = x.vz_setpoint is not None and x.vz_setpoint > DESCENT_VZ_THRESHOLD_M_S
            if not self.maybe_landed.state and not self.landed.state:
                contact = contact and self._in_descend  # ground contact needs a commanded descent
        else:
            self._in_descend = False
        return contact and not horizontal_movement and not vertical_movement

    def _maybe_landed_state(self, x: LandDetectorInput) -> bool:
        c = self.c
        if x.climb_rate_control:
            limit = c["MPC_THR_MIN"] + (self.hover - c["MPC_THR_MIN"]) * 0.1
        else:
            limit = c["MPC_MANTHR_MIN"] + 0.01
        if x.thrust > limit:
            return False
        rot_lim = math.radians(c["LNDMC_ROT_MAX"]) * (2.5 if self.maybe_landed.state else 1.0)
        if math.hypot(x.omega[0], x.omega[1]) > rot_lim:
            return False
        return self.ground_contact.state

    @property
    def thrust_limit_offboard(self) -> float:
        """The thrust a companion must command in OFFBOARD attitude for maybe-landed."""
        return self.c["MPC_MANTHR_MIN"] + 0.01
