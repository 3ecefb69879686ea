"""The parameters the simulated vehicle shows a ground station, under PX4's names and units.

Two kinds: the few a client may set (they change what the server does: the takeoff altitude, the
offboard-loss failsafe), and the simulated autopilot's own tuning (`sim.px4_params`), read-only
because the controller is built from it before the flight. Only fields whose meaning and unit are
PX4's are listed: the rate loop's gains are per rad/s of body rate, PX4's MC_*RATE_P are per unit
of normalised torque, so they are not shown under PX4's names.
"""

from __future__ import annotations

PARAM_REAL32, PARAM_INT32 = 9, 6

# PX4 name -> (FlightControllerParams field, index into a per-axis tuple or None)
READ_ONLY_FROM_FC: dict[str, tuple[str, int | None]] = {
    "MPC_XY_P": ("xy_p", None),
    "MPC_Z_P": ("z_p", None),
    "MPC_XY_VEL_P_ACC": ("xy_vel_p", None),
    "MPC_XY_VEL_I_ACC": ("xy_vel_i", None),
    "MPC_Z_VEL_P_ACC": ("z_vel_p", None),
    "MPC_Z_VEL_I_ACC": ("z_vel_i", None),
    "MPC_XY_CRUISE": ("xy_vel_max", None),
    "MPC_Z_VEL_MAX_UP": ("z_vel_max_up", None),
    "MPC_Z_VEL_MAX_DN": ("z_vel_max_dn", None),
    "MPC_TILTMAX_AIR": ("tilt_max_deg", None),
    "MPC_TKO_SPEED": ("takeoff_speed", None),
    "MPC_LAND_SPEED": ("land_speed", None),
    "MPC_THR_MIN": ("thr_min", None),
    "MC_ROLL_P": ("att_p", 0),
    "MC_PITCH_P": ("att_p", 1),
    "MC_YAW_P": ("att_p", 2),
    "MC_ROLLRATE_MAX": ("rate_max_deg", 0),
    "MC_PITCHRATE_MAX": ("rate_max_deg", 1),
    "MC_YAWRATE_MAX": ("rate_max_deg", 2),
    "COM_DISARM_LAND": ("disarm_after_land", None),
    "LNDMC_Z_VEL_MAX": ("land_z_vel_max", None),
    "LNDMC_XY_VEL_MAX": ("land_xy_vel_max", None),
    "LNDMC_ROT_MAX": ("land_rot_max_deg", None),
}


def settable_params(autopilot, takeoff_altitude_m: float, offboard_loss_timeout_s: float) -> dict[str, tuple[float, int]]:
    """The parameters a client may set: PX4 defaults MIS_TAKEOFF_ALT 2.5 m, COM_OF_LOSS_T 1 s."""
    return {
        "MIS_TAKEOFF_ALT": (float(takeoff_altitude_m), PARAM_REAL32),
        "COM_OF_LOSS_T": (float(offboard_loss_timeout_s), PARAM_REAL32),
        "COM_OBL_RC_ACT": (0.0, PARAM_INT32),
        # the autopilot's hover thrust, so a companion can seed its vertical-speed loop as on PX4
        "MPC_THR_HOVER": (float(getattr(autopilot, "hover", 0.5)), PARAM_REAL32),
    }


def autopilot_params(autopilot) -> dict[str, tuple[float, int]]:
    """The simulated autopilot's tuning under PX4's names (empty for an autopilot without one)."""
    fc = getattr(autopilot, "c", None)
    out: dict[str, tuple[float, int]] = {}
    for name, (field, index) in READ_ONLY_FROM_FC.items():
        value = getattr(fc, field, None)
        if value is None:
            continue
        value = value[index] if index is not None else value
        out[name] = (float(value), PARAM_REAL32)
    return out
