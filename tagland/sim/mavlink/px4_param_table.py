"""The parameters the simulated vehicle shows a ground station, under PX4's names and units.

Two kinds: the PX4 parameters a client may set, live (`sim.px4_params.PX4Params`: take-off, land,
land detector, failsafe, thrust model), and the simulated autopilot's own tuning
(`FlightControllerParams`), read-only because the controller is built from it before the flight. Only fields whose meaning and unit are
PX4's are listed: the rate loop's gains are per rad/s of body rate, PX4's MC_*RATE_P are per unit
of normalised torque, so they are not shown under PX4's names.
"""

from __future__ import annotations

from tagland.sim.px4_params import PARAM_REAL32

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
    "MPC_TILTMAX_AIR": ("tilt_max_deg", None),
    "MPC_TKO_SPEED": ("takeoff_speed", None),
    "MC_ROLL_P": ("att_p", 0),
    "MC_PITCH_P": ("att_p", 1),
    "MC_YAW_P": ("att_p", 2),
    "MC_ROLLRATE_MAX": ("rate_max_deg", 0),
    "MC_PITCHRATE_MAX": ("rate_max_deg", 1),
    "MC_YAWRATE_MAX": ("rate_max_deg", 2),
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
