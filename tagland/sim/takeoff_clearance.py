"""The take-off's clearance from the rover: a scenario whose deck runs the vehicle over on the ground is refused."""

from __future__ import annotations

import math

from tagland.errors import UserError

MIN_START_CLEARANCE_M = 2.0  # the board's half length plus the vehicle's half span
# PX4's take-off climbs at MPC_TKO_SPEED (1.5 m/s): 1 s after arming the skids are ~0.7 m above
# the 0.4 m deck (a line flight's telemetry: the body's d from -0.22 m at rest to -1.34 m at 1 s).
# A rover that comes closer than the clearance before then runs the vehicle over on the ground
# (a 10 m/s line from 5 m: 'tipped over' at 0.55 s), which no pilot can help.
TAKEOFF_CLEAR_S = 1.0


def check_takeoff_clearance(path, start_north: float, start_east: float) -> None:
    """One-line UserError if the deck is within MIN_START_CLEARANCE_M of the take-off point at the
    start or before the take-off has lifted the vehicle clear of it (TAKEOFF_CLEAR_S)."""
    for k in range(int(round(TAKEOFF_CLEAR_S / 0.02)) + 1):
        t = 0.02 * k
        r = path.state(t)
        gap = math.hypot(r.north - start_north, r.east - start_east)
        if gap >= MIN_START_CLEARANCE_M:
            continue
        if k == 0:
            raise UserError(f"scenario: the rover starts {gap:.1f} m from the vehicle (needs >= {MIN_START_CLEARANCE_M:g} m: "
                            "the board is 3 m long); move the path or the start")
        raise UserError(f"scenario: the rover comes within {gap:.2f} m of the take-off point {t:.2f} s after the start, "
                        f"before the take-off clears the deck (needs >= {MIN_START_CLEARANCE_M:g} m for the first "
                        f"{TAKEOFF_CLEAR_S:g} s); start the rover farther away (rover_radius, rover_phase_deg) or the vehicle elsewhere")
