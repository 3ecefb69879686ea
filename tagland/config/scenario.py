"""One simulated flight: the rover, the weather, the camera's imperfections, the pilot to fly.

Keys are the same in a `--scenario FILE.toml` and as `tagland sim` flags (`rover_speed` is
`--rover-speed`). Defaults are the paper's scenario (section 4): the vehicle starts on the ground
at the origin, climbs to 8 m, and the rover drives a circle of radius 5 m at 1 m/s.
`preset = "NAME"` (or `--scenario NAME`) starts from a shipped preset
(`tagland.config.scenario_presets`); keys given with it override the preset's.

The frame stamp contract (the vision link): a frame captured at true time c arrives at the pilot
at c + latency + jitter (frames in order), and `Observation.capture_time` is that arrival stamp,
as a camera driver gives it; the pilot must estimate the latency itself. The true capture time
and each frame's latency go to telemetry only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, ValidationInfo, field_validator, model_validator

from tagland.config.base import StrictModel
from tagland.config.faults import FaultSpec
from tagland.config.pilot import DEFAULT_CONTROLLER
from tagland.config.target_hint import TargetHintConfig
from tagland.config.waypoints import AREA_M, MAX_ROVER_SPEED_M_S, load_waypoints  # AREA_M: every position's bound

RoverPath = Literal["circle", "line", "figure8", "random", "waypoints"]
Profile = Literal["linear", "table"]


class ScenarioConfig(StrictModel):
    # --- the rover and its deck (world NED, metres, seconds) ---
    rover_path: RoverPath = Field("circle", description="Path the rover's deck follows.")
    rover_speed: float = Field(1.0, ge=0.0, le=MAX_ROVER_SPEED_M_S, description="Deck ground speed, m/s (paper: 1).")
    rover_radius: float = Field(
        5.0, gt=0.0, le=200.0, description="Circle radius / figure-8 lobe radius / half line length, m (paper: 5)."
    )
    rover_center_north: float = Field(0.0, ge=-AREA_M, le=AREA_M, description="Centre of the rover's path, north of home, m.")
    rover_center_east: float = Field(0.0, ge=-AREA_M, le=AREA_M, description="Centre of the rover's path, east of home, m.")
    rover_phase_deg: float = Field(0.0, ge=-360.0, le=360.0, description="Where on its path the rover starts, degrees.")
    rover_max_accel: float | None = Field(
        None, gt=0.0, le=20.0, description="Acceleration and braking limit, m/s^2; set: the rover starts from rest "
        "(None: at speed from t = 0, the paper; 'random' then uses 1.5).")
    rover_speed_min: float = Field(0.0, ge=0.0, le=MAX_ROVER_SPEED_M_S, description="'random': slowest cruise speed, m/s (0: stop-and-go too).")
    rover_speed_max: float | None = Field(None, ge=0.0, le=MAX_ROVER_SPEED_M_S, description="'random': fastest speed, m/s [default: rover_speed].")
    rover_max_turn_rate: float = Field(30.0, gt=0.0, le=360.0, description="'random': yaw-rate limit, deg/s.")
    rover_waypoints: str | None = Field(None, description="'waypoints': CSV file t,north,east[,yaw_deg] (tagland.config.waypoints).")
    # --- deck motion (a boat, a truck bed): a seeded sum of sinusoids around deck_period_s, peaks as set ---
    deck_heave_m: float = Field(0.0, ge=0.0, le=3.0, description="Peak heave of the deck (up/down), m.")
    deck_roll_deg: float = Field(0.0, ge=0.0, le=20.0, description="Peak roll of the deck, degrees.")
    deck_pitch_deg: float = Field(0.0, ge=0.0, le=20.0, description="Peak pitch of the deck, degrees.")
    deck_period_s: float = Field(6.0, ge=1.0, le=60.0, description="Typical period of the deck's motion, s.")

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
    latency_jitter: float = Field(0.0, ge=0.0, le=0.5, description="Std of each frame's latency around `latency`, s (frames stay in order).")
    dropout_burst_s: float = Field(
        0.0, ge=0.0, le=10.0, description="Mean length of a burst of lost frames, s; `dropout` stays the fraction lost (0: independent).")
    target_hint: TargetHintConfig | None = Field(
        None, description="The rover's own GNSS reports to the pilot (tagland.config.target_hint); None: vision only (the paper).")
    decoy_tags: int = Field(0, ge=0, le=20, description="tag36h11 tags on the ground near the path: other ids, from 2 on also a board id.")

    # --- the pilot ---
    controller: str = Field(DEFAULT_CONTROLLER, description="Pilot preset name (see tagland.config.pilot.PRESETS).")
    profile: Profile = Field("linear", description="Matrix-law profile: 'linear' (eq. 9-10) or 'table' (Fig. 4).")

    # --- the run ---
    seed: int = Field(0, ge=0, description="Seed of every random thing in the run.")
    max_duration: float = Field(150.0, gt=0.0, le=3600.0, description="Simulated-time limit, s.")
    faults: list[FaultSpec] = Field(default_factory=list, max_length=50, description="Injected faults (tagland.config.faults).")
    preset: str | None = Field(None, description="Shipped scenario preset these keys start from (tagland.config.scenario_presets).")

    @model_validator(mode="before")
    @classmethod
    def _start_from_preset(cls, data):
        from tagland.config.scenario_presets import preset_keys

        if isinstance(data, dict) and isinstance(data.get("preset"), str):
            try:
                return {**preset_keys(data["preset"]), **data}
            except ValueError:
                pass  # the field validator names the unknown preset
        return data

    @field_validator("preset")
    @classmethod
    def _known_preset(cls, v):
        from tagland.config.scenario_presets import preset_keys

        if v is not None:
            preset_keys(v)
        return v

    @field_validator("rover_speed_max")
    @classmethod
    def _max_not_below_min(cls, v, info: ValidationInfo):
        lo = info.data.get("rover_speed_min")
        if v is not None and lo is not None and v < lo and not _one_key(info):
            raise ValueError(f"below rover_speed_min ({lo:g})")
        return v

    @field_validator("rover_waypoints")
    @classmethod
    def _waypoint_file(cls, v, info: ValidationInfo):
        if v is None:
            if info.data.get("rover_path") == "waypoints" and not _one_key(info):
                raise ValueError("rover_path 'waypoints' needs rover_waypoints = FILE.csv")
            return v
        load_waypoints(v)
        return str(Path(v).resolve())  # resolved once, here: a batch's workers read the same file

    @field_validator("faults")
    @classmethod
    def _faults_inside_the_flight(cls, v, info: ValidationInfo):
        limit = None if _one_key(info) else info.data.get("max_duration")
        for i, f in enumerate(v):
            if limit is not None and f.end_s > limit:
                raise ValueError(f"fault {i} ({f.kind} at {f.at_s:g} s for {f.duration_s:g} s) ends after the flight "
                                 f"(max_duration {limit:g} s)")
        return v


def _one_key(info: ValidationInfo) -> bool:
    """Validating one key alone (`tagland batch --set K=V`, `context={"one_key": True}`): the rules
    between keys wait for the whole scenario (the batch validates one per arm before any run)."""
    return bool(info.context and info.context.get("one_key"))
