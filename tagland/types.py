"""The data that flows one way: frame -> detections -> observation -> pilot -> setpoint -> vehicle.

Frames used everywhere in tagland (say which one in every name or docstring):

- world: NED (x north, y east, z down), origin at the vehicle's home on the ground;
- body: FRD (x forward, y right, z down); roll/pitch/yaw are the ZYX Euler angles of body in
  world, positive pitch = nose up, positive roll = right wing down;
- camera: OpenCV (x right, y down, z out of the lens). The gimbal holds the camera nadir with
  image up = body forward, image right = body right.
- pixels: OpenCV convention, the centre of the top-left pixel is (0, 0).

All types here are immutable values; nothing in this module does I/O.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np


@dataclass(frozen=True)
class TagPose:
    """Pose of a tag (or the board) in the camera frame: p_camera = R @ p_tag + t.

    Tag frame: origin at the tag centre, x right and y down as the tag is printed, z into the tag
    (the OpenCV/IPPE_SQUARE convention). `t` is in metres.
    """

    R: np.ndarray  # 3x3 rotation, camera <- tag
    t: np.ndarray  # (3,) translation of the tag centre in camera coordinates, metres
    reprojection_error_px: float = 0.0

    @property
    def range_m(self) -> float:
        return float(np.linalg.norm(self.t))

    @property
    def matrix(self) -> np.ndarray:
        """Homogeneous 4x4 T = [R t; 0 1] (paper eq. 1)."""
        T = np.eye(4)
        T[:3, :3] = self.R
        T[:3, 3] = self.t
        return T


@dataclass(frozen=True)
class Detection:
    """One AprilTag seen in one frame.

    corners: 4x2 pixels (OpenCV convention), order TL, TR, BR, BL of the tag as printed.
    pixel_width: mean side length of the quad in pixels (the paper's Pw).
    tag_size_m: the tag's black-border edge length from the board definition, if known.
    """

    tag_id: int
    corners: np.ndarray
    center: tuple[float, float]
    pixel_width: float
    decision_margin: float = 0.0
    hamming: int = 0
    family: str = "tag36h11"
    tag_size_m: float | None = None
    pose: TagPose | None = None


class FlightMode(str, Enum):
    """Autopilot modes as PX4 names them (the subset tagland uses)."""

    UNKNOWN = "unknown"
    MANUAL = "manual"
    TAKEOFF = "takeoff"
    HOLD = "hold"  # PX4 AUTO.LOITER: hold position
    POSITION = "position"  # PX4 POSCTL: a manual mode (sticks); without RC, stickless
    OFFBOARD = "offboard"
    LAND = "land"
    RTL = "rtl"


@dataclass(frozen=True)
class VehicleState:
    """What an autopilot reports about itself (the subset the pilot may use).

    roll/pitch/yaw: radians, body FRD in world NED.  velocity_ned: m/s.
    altitude_m: height above home, positive up (PX4's relative altitude).
    position_ned: the autopilot's local position estimate, world NED, m (origin: its EKF origin).
    time_s: when the autopilot's state was read, on the caller's clock (the same clock as the
        observation's `capture_time` and the pilot's `t`); None if unknown.
    body_rates_frd: angular rates of body FRD, rad/s.
    This is the one vehicle-state type of every path. The simulator's ground truth
    (`tagland.sim.world.Truth`) is another concept (what is, not what the autopilot believes) and
    stays separate; so does the 500 Hz cascade's internal estimate in `sim/flight_controller.py`.
    """

    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    velocity_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
    altitude_m: float = 0.0
    armed: bool = False
    landed: bool = True
    mode: FlightMode = FlightMode.UNKNOWN
    position_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
    time_s: float | None = None
    body_rates_frd: tuple[float, float, float] = (0.0, 0.0, 0.0)  # rad/s, as PX4's ATTITUDE reports them


@dataclass(frozen=True)
class Observation:
    """Everything the pilot is given at one step.

    detections: the board's tags found in the frame captured at `capture_time` (empty if none);
        `capture_time` is None when no frame has arrived yet.
    image_size: (width, height) of that frame in pixels.
    focal_px: the camera's focal length in pixels (fx), for range from tag size.
    board_center_px: where the board's centre projects in that frame, if the vision layer could
        compute it from the tags it saw (lets the pilot aim at the board, not at one tag).
    board_pose: camera <- board pose, if computed.
    vehicle_history: recent autopilot states (oldest first, each with `time_s`, about the last
        0.6 s), so that a frame that arrives late can be put into the world with the vehicle
        state at its own time. Empty when the caller keeps no history.
    target_hint: the rover's latest own position report (its GNSS over a link), if the caller
        has a source of them; None otherwise. Vision-only flight never needs it.
    """

    vehicle: VehicleState
    detections: tuple[Detection, ...] = ()
    capture_time: float | None = None
    image_size: tuple[int, int] = (640, 480)
    focal_px: float | None = None
    board_center_px: tuple[float, float] | None = None
    board_pose: TagPose | None = None
    vehicle_history: tuple[VehicleState, ...] = ()
    target_hint: "TargetHint | None" = None


@dataclass(frozen=True)
class TargetHint:
    """A rover's report of its own position (e.g. its GNSS sent over a telemetry link).

    Position and velocity in world NED (the vehicle's local frame), metres and m/s; `time_s` is
    when the rover measured it, on the same clock as `VehicleState.time_s`; `sigma_m` and
    `sigma_m_s` are the report's 1-sigma errors. `velocity_ne` is None when the source has none.
    """

    time_s: float
    position_ne: tuple[float, float]
    velocity_ne: tuple[float, float] | None = None
    sigma_m: float = 3.0
    sigma_m_s: float = 0.5


# ---- setpoints: what an autopilot accepts -------------------------------------------------


@dataclass(frozen=True)
class AttitudeSetpoint:
    """Offboard attitude target: angles in radians (body FRD in world NED), thrust in [0, 1]."""

    roll: float
    pitch: float
    yaw: float
    thrust: float


@dataclass(frozen=True)
class HoldSetpoint:
    """Hold the current position (PX4 HOLD / AUTO.LOITER)."""


@dataclass(frozen=True)
class TakeoffSetpoint:
    """Arm if needed and take off to `altitude_m` above home (PX4 TAKEOFF)."""

    altitude_m: float


@dataclass(frozen=True)
class LandSetpoint:
    """Land at the current position (PX4 LAND)."""


@dataclass(frozen=True)
class IdleSetpoint:
    """Nothing to command (before start, or after landing/disarm)."""


Setpoint = AttitudeSetpoint | HoldSetpoint | TakeoffSetpoint | LandSetpoint | IdleSetpoint


class PilotState(str, Enum):
    """The pilot's mission states (paper Figure 8; see tagland.control.mission)."""

    INIT = "init"
    TAKEOFF = "takeoff"
    SEARCH = "search"
    TRACK = "track"
    LOST = "lost"
    FINAL = "final"
    TOUCHDOWN = "touchdown"
    LAND = "land"
    ABORT = "abort"
    LANDED = "landed"
    GO_AROUND = "go_around"  # the deck law: climb and re-approach

    def __str__(self) -> str:  # in f-strings and logs: "track", as before it was an enum
        return self.value


@dataclass(frozen=True)
class Transition:
    """A change of the pilot's state, with the reason it happened."""

    t: float
    source: PilotState
    target: PilotState
    reason: str


@dataclass(frozen=True)
class PilotStatus:
    """What the pilot decided at its last step, for telemetry and the HUD (not for control)."""

    state: PilotState
    cell: tuple[int, int] | None = None
    pixel_width: float | None = None
    height_estimate_m: float | None = None
    tracked_tag_id: int | None = None
    command_pitch_deg: float | None = None
    command_roll_deg: float | None = None
    descent_rate_m_s: float | None = None
    transitions: tuple[Transition, ...] = field(default_factory=tuple)
    latency_estimate_s: float | None = None  # the camera latency the pilot estimated (deck law), s
