"""PX4's automatic-mode setpoints the simulated autopilot follows (pure functions of PX4Params)."""

from __future__ import annotations

from tagland.sim.px4_params import PX4Params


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
