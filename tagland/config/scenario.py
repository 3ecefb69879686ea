"""One simulated flight: the rover, the weather, the camera's imperfections, the pilot to fly.

Keys are the same in a `--scenario FILE.toml` and as `tagland sim` flags (`rover_speed` is
`--rover-speed`). Defaults are the paper's scenario (section 4): the vehicle starts on the ground
at the origin, climbs to 8 m, and the rover drives a circle of radius 5 m at 1 m/s.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from tagland.config.base import StrictModel

RoverPath = Literal["circle", "line", "figure8"]
# Positions stay within this of home (m): the physics integrates in float64 metres around the
# origin, and 1e12 m (accepted once) left MuJoCo unstable while the run was recorded as a timeout.
AREA_M = 1000.0
Profile = Literal["linear", "table"]


class ScenarioConfig(StrictModel):
    # --- the rover and its deck (world NED, metres, seconds) ---
    rover_path: RoverPath = Field("circle", description="Path the rover's deck follows.")
    rover_speed: float = Field(1.0, ge=0.0, le=30.0, description="Deck ground speed, m/s (paper: 1).")
    rover_radius: float = Field(
        5.0, gt=0.0, le=200.0, description="Circle radius / figure-8 lobe radius / half line length, m (paper: 5)."
    )
    rover_center_north: float = Field(0.0, ge=-AREA_M, le=AREA_M, description="Centre of the rover's path, north of home, m.")
    rover_center_east: float = Field(0.0, ge=-AREA_M, le=AREA_M, description="Centre of the rover's path, east of home, m.")
    rover_phase_deg: float = Field(0.0, ge=-360.0, le=360.0, description="Where on its path the rover starts, degrees.")

    # --- the vehicle ---
    start_altitude: float = Field(8.0, gt=0.5, le=50.0, description="Take-off / search altitude, m (paper: 8).")
    start_north: float = Field(0.0, ge=-AREA_M, le=AREA_M, description="Vehicle start position north of home, m (paper: origin).")
    start_east: float = Field(0.0, ge=-AREA_M, le=AREA_M, description="Vehicle start position east of home, m (paper: origin).")

    # --- weather ---
    wind: float = Field(0.0, ge=0.0, le=20.0, description="Steady wind speed, m/s.")
    wind_direction_deg: float = Field(0.0, ge=-360.0, le=360.0, description="Direction the wind blows from, degrees from north.")
    gust: float = Field(0.0, ge=0.0, le=20.0, description="Gust amplitude (std of a random gust process), m/s.")

    # --- the camera's imperfections and the vision link ---
    image_noise: float = Field(0.0, ge=0.0, le=50.0, description="Gaussian pixel noise std, grey levels.")
    image_blur: float = Field(0.0, ge=0.0, le=20.0, description="Motion/defocus blur kernel size, px.")
    exposure: float = Field(1.0, gt=0.0, le=4.0, description="Brightness gain (1 = nominal).")
    dropout: float = Field(0.0, ge=0.0, lt=1.0, description="Probability a frame's detections are lost.")
    latency: float = Field(0.0, ge=0.0, le=1.0, description="Detection latency, s (frame to pilot).")

    # --- the pilot ---
    controller: str = Field("tagland", description="Pilot preset name (see tagland.config.pilot.PRESETS).")
    profile: Profile = Field("linear", description="Matrix-law profile: 'linear' (eq. 9-10) or 'table' (Fig. 4).")

    # --- the run ---
    seed: int = Field(0, ge=0, description="Seed of every random thing in the run.")
    max_duration: float = Field(150.0, gt=0.0, le=3600.0, description="Simulated-time limit, s.")
