"""The scenario's rover path, whichever kind: anything with `state(t) -> RoverState` (world NED)."""

from __future__ import annotations

from tagland.sim.rover import RoverPath


def path_from_scenario(sc):
    """circle / line / figure8 (tagland.sim.rover), random (rover_random), waypoints (rover_track)."""
    if sc.rover_path == "random":
        from tagland.sim.rover_random import random_track

        return random_track(sc)
    if sc.rover_path == "waypoints":
        from tagland.config.waypoints import load_waypoints
        from tagland.sim.rover_track import waypoint_track

        return waypoint_track(load_waypoints(sc.rover_waypoints))
    return RoverPath(sc.rover_path, sc.rover_speed, sc.rover_radius, sc.rover_center_north, sc.rover_center_east,
                     sc.rover_phase_deg, sc.rover_max_accel)
