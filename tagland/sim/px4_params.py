"""The parameters of the simulated autopilot.

- `FlightControllerParams`: the controller's gains and the EKF stand-in (PX4's names in the
  comments; see flight_controller.py). Fixed for a run.
- `PX4Params`: the PX4 parameters a companion or a GCS can read and write over MAVLink, by
  PX4's names, with PX4's defaults (v1.14-v1.16, src/modules/*/\\*params.c / \\*.yaml). The
  simulated autopilot reads its behaviour (land detector, failsafe, take-off, land, thrust model)
  from them live, and they persist for the whole run, as PX4 keeps them across reconnects.
  Deviations from PX4's defaults are named below.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class FlightControllerParams:
    xy_p: float = 0.95
    z_p: float = 1.0
    xy_vel_p: float = 1.8
    xy_vel_i: float = 0.4
    z_vel_p: float = 4.0
    z_vel_i: float = 2.0
    xy_vel_max: float = 5.0  # MPC_XY_CRUISE
    z_vel_max_up: float = 3.0
    tilt_max_deg: float = 45.0
    takeoff_speed: float = 1.5  # MPC_TKO_SPEED
    att_p: tuple[float, float, float] = (6.5, 6.5, 2.8)
    rate_max_deg: tuple[float, float, float] = (220.0, 220.0, 200.0)
    rate_p: tuple[float, float, float] = (20.0, 20.0, 10.0)  # 1/s
    rate_i: tuple[float, float, float] = (40.0, 40.0, 20.0)  # 1/s^2 (I/P ~ 2 /s; PX4 MC_*RATE_I/P ~ 1.3)
    rate_i_lim: float = 30.0  # rad/s^2, ~1 N m (PX4 MC_*R_INT_LIM 0.3 of the torque authority)
    attitude_bias_std_deg: float = 0.3
    position_error_std_m: float = 0.05  # EKF position error (Gauss-Markov, see the module docstring)
    velocity_error_std_m_s: float = 0.05  # EKF velocity error
    estimate_error_tau_s: float = 2.0


PARAM_REAL32, PARAM_INT32 = 9, 6  # MAV_PARAM_TYPE

# name: (PX4 default, MAV_PARAM_TYPE)
PX4_DEFAULTS: dict[str, tuple[float, int]] = {
    "MIS_TAKEOFF_ALT": (2.5, PARAM_REAL32),  # navigator: takeoff altitude above home, m
    "NAV_MC_ALT_RAD": (0.8, PARAM_REAL32),  # navigator: altitude acceptance radius, m
    "COM_OF_LOSS_T": (1.0, PARAM_REAL32),  # commander: offboard loss timeout, s
    "COM_OBL_RC_ACT": (0, PARAM_INT32),  # offboard loss action: 0 Position (default), ... 4 Land, 5 Hold
    "NAV_RCL_ACT": (2, PARAM_INT32),  # RC loss action: 1 Hold, 2 Return (default), 3 Land, ...
    "COM_DISARM_LAND": (2.0, PARAM_REAL32),  # commander: auto-disarm this long after landed, s
    "COM_DISARM_PRFLT": (10.0, PARAM_REAL32),  # ... after arming without taking off, s
    "MPC_THR_HOVER": (0.5, PARAM_REAL32),  # static hover thrust; the live estimate stays internal
    "MPC_USE_HTE": (1, PARAM_INT32),  # use the hover-thrust estimator
    "MPC_THR_MIN": (0.12, PARAM_REAL32),
    "MPC_MANTHR_MIN": (0.08, PARAM_REAL32),
    "MPC_LAND_SPEED": (0.7, PARAM_REAL32),  # LAND: final descent speed, m/s
    "MPC_LAND_ALT1": (10.0, PARAM_REAL32),  # LAND: below this, slow down from MPC_Z_VEL_MAX_DN ...
    "MPC_LAND_ALT2": (5.0, PARAM_REAL32),  # ... to MPC_LAND_SPEED at this height, m
    "MPC_Z_VEL_MAX_DN": (1.5, PARAM_REAL32),
    "LNDMC_Z_VEL_MAX": (0.25, PARAM_REAL32),
    "LNDMC_XY_VEL_MAX": (1.5, PARAM_REAL32),
    "LNDMC_ROT_MAX": (20.0, PARAM_REAL32),
    "LNDMC_TRIG_TIME": (1.0, PARAM_REAL32),
    # 0 is PX4's default and what SITL's Gazebo Typhoon uses (its motor model is already w ~ u).
    "THR_MDL_FAC": (0.0, PARAM_REAL32),
    "PLD_BTOUT": (5.0, PARAM_REAL32),  # landing_target_estimator: target timeout, s
    # navigator's Return (src/modules/navigator/rtl_params.c, navigator_params.c): the altitude it climbs to first
    "RTL_RETURN_ALT": (60.0, PARAM_REAL32),  # return altitude above home, m (outside the cone)
    "RTL_CONE_ANG": (45, PARAM_INT32),  # half-angle of the cone around home that lowers it, deg (0: no cone)
    "RTL_MIN_DIST": (10.0, PARAM_REAL32),  # the cone applies within this horizontal distance of home, m
    "NAV_ACC_RAD": (10.0, PARAM_REAL32),  # acceptance radius: within it the return altitude is 2 x the distance, m
}


class PX4Params:
    """PX4's parameters of one simulated vehicle: names, values and types; unknown names refused."""

    def __init__(self, overrides: dict[str, float] | None = None) -> None:
        self._v: dict[str, float] = {k: float(v) for k, (v, _) in PX4_DEFAULTS.items()}
        for name, value in (overrides or {}).items():
            if not self.set(name, value):
                raise ValueError(f"PX4 parameter {name}={value!r}: unknown name or not a finite number")

    def __len__(self) -> int:
        return len(self._v)

    def __contains__(self, name: str) -> bool:
        return name in self._v

    def __getitem__(self, name: str) -> float:
        return self._v[name]

    def names(self) -> list[str]:
        return list(self._v)

    def type_of(self, name: str) -> int:
        return PX4_DEFAULTS[name][1]

    def typed(self) -> dict[str, tuple[float, int]]:
        """{name: (value, MAV_PARAM_TYPE)}, as the MAVLink decoding boundary checks a PARAM_SET."""
        return {k: (v, PX4_DEFAULTS[k][1]) for k, v in self._v.items()}

    def set(self, name: str, value: float) -> bool:
        """PARAM_SET: False (nothing changed) for an unknown name or a non-finite value."""
        if name not in self._v or not isinstance(value, (int, float)) or not math.isfinite(value):
            return False
        self._v[name] = float(int(value)) if self.type_of(name) == PARAM_INT32 else float(value)
        return True
