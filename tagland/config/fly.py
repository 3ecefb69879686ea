"""`tagland fly`: connection, camera, pilot preset, watchdog and ending, as typed configuration.

Every flag of `tagland fly` lands here (through `tagland.config.validate`), so a bad value is one
line naming the flag's field.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator

from tagland.config.base import StrictModel
from tagland.config.pilot import DEFAULT_CONTROLLER


class WatchdogConfig(StrictModel):
    """MAVSDK re-sends the last offboard setpoint forever: fly's own watchdog (see companion/watchdog.py)."""

    pilot_limit_s: float = Field(
        0.25, gt=0.0, le=5.0,
        description="Pilot loop silent this long (2.5 periods at 10 Hz; the loop's worst gap measured under a "
        "load average of 6 on 2 cores was 0.113 s) -> level, then HOLD, s.",
    )
    camera_limit_s: float = Field(
        1.0, gt=0.0, le=10.0,
        description="No camera frame this long -> level, then HOLD, s. Longer than the pilot's own limits: the pilot "
        "already levels when the target is missing for mission.track_hold_s (0.3 s) and ignores frames older than "
        "safety.max_observation_age_s (0.5 s); this is the backstop for a camera that is gone.",
    )
    level_s: float = Field(0.5, ge=0.0, le=5.0, description="Level hover this long before HOLD, s.")
    period_s: float = Field(0.02, gt=0.0, le=0.5, description="Check period of the watchdog thread, s.")


class FlyConfig(StrictModel):
    connect: str = Field(..., description="MAVSDK connection URL of the autopilot, e.g. udpin://0.0.0.0:14540.")
    camera: str = Field(..., description="Camera device (0, /dev/video0), video file, or stream URL.")
    board: str | None = Field(None, description="Board file (default: the project's 3 m x 1 m board).")
    calibration: str | None = Field(None, description="Camera calibration file (default: the default camera).")
    out: str | None = Field(None, description="Directory for telemetry.csv and summary.json.")
    controller: str = Field(DEFAULT_CONTROLLER, description="Pilot preset (tagland.config.pilot.PRESETS).")
    profile: Literal["linear", "table"] = Field("linear", description="Matrix-law profile.")
    connect_timeout_s: float = Field(10.0, gt=0.0, le=300.0, description="Wait this long for an autopilot, s.")
    camera_timeout_s: float = Field(5.0, gt=0.0, le=60.0, description="Wait this long for the first frame, s.")
    pilot_hz: float = Field(10.0, ge=1.0, le=50.0, description="Pilot loop rate, Hz (paper: a command every 0.1 s).")
    max_duration_s: float = Field(600.0, gt=0.0, le=7200.0, description="Give up (HOLD) after this long, s.")
    on_interrupt: Literal["hold", "land"] = Field("hold", description="Ctrl-C leaves offboard into this mode.")
    use_vehicle_hover: bool = Field(
        True, description="Seed the pilot's hover thrust with the thrust PX4 commands while it holds still in HOLD "
        "(ATTITUDE_TARGET), measured before the switch to OFFBOARD (MPC_THR_HOVER is a static parameter)."
    )
    set_failsafe: Literal["hold", "land"] | None = Field(
        None, description="If the vehicle's COM_OBL_RC_ACT is not Hold (5) or Land (4), set it to this for the flight "
        "and put it back at exit (otherwise fly refuses to start)."
    )
    decimate: float = Field(1.0, ge=1.0, le=4.0, description="Detector quad_decimate for full-frame acquisition.")
    landing_target_only: bool = Field(False, description="Only send LANDING_TARGET; never arm or fly offboard.")
    landing_target_frame: Literal["px4", "ardupilot"] = Field(
        "px4", description="'px4' = MAV_FRAME_LOCAL_NED x/y/z; 'ardupilot' = MAV_FRAME_BODY_FRD angles + distance."
    )
    target_hint: str | None = Field(
        None, description="udpin://HOST:PORT where the rover sends its own position (MAVLink GLOBAL_POSITION_INT or "
        "FOLLOW_TARGET); put into the vehicle's local frame through its EKF origin (companion/target_hint.py)."
    )
    foxglove: bool = Field(False, description="Also serve the flight live to Foxglove (ws://127.0.0.1:8765).")
    watchdog: WatchdogConfig = WatchdogConfig()

    @field_validator("controller")
    @classmethod
    def _known_preset(cls, v: str) -> str:  # checked with the flags, before anything connects
        from tagland.config.pilot import PRESETS

        if v not in PRESETS:
            raise ValueError(f"unknown pilot preset '{v}' (choose from {', '.join(PRESETS)})")
        return v
