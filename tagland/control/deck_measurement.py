"""A frame's board pose put into the world with the vehicle's state at the frame's own time.

`VehicleTrack` keeps the autopilot's recent states (`Observation.vehicle_history` and the current
`Observation.vehicle`, each with `time_s` and `position_ned`, world NED) and interpolates them:
position and velocity linearly, attitude by the shortest angle. The positions are smoothed first
(`smooth_s`): the autopilot's velocity integrated, pulled towards its position with that time
constant. An EKF's position wanders by centimetres within a fraction of a second (the simulator's:
a 0.05 m Gauss-Markov error), and every frame put into the world with it moved the deck by as
much: at 1 m/s the deck's speed estimate dipped to 0.85 m/s in the last metre (paper scenario,
tuning seed 1) and the vehicle fell 0.12 m behind before touchdown. The deck and the vehicle are
both placed in this smoothed frame, so the relative geometry the pilot steers on stays exact. `board_measurement` turns the
camera <- board pose of a frame captured at time t into a `DeckMeasurement` in world NED:

    p_deck = p_vehicle(t) + R_world<-body(t) @ camera_offset_frd + R_world<-camera(t) @ t_board

with the gimbal camera held nadir and turned with the vehicle's heading (image up = body forward,
image right = body right: camera x = right, y = backward, z = down of the heading frame), and the
deck's heading from the board's x axis (board frame: x forward, y right, z down).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from tagland.config.deck import EstimatorConfig
from tagland.control.deck_estimator import DeckMeasurement
from tagland.frames import LEVEL_FROM_CAMERA, euler_to_R, nadir_camera_rotation  # noqa: F401 (the mount, re-exported)
from tagland.types import TagPose, VehicleState

_MAX_EXTRAPOLATE_S = 0.15
_MAX_HEIGHT_M = 1e3


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _finite(*xs) -> bool:
    try:
        return all(math.isfinite(float(x)) for x in xs)
    except (TypeError, ValueError):
        return False


@dataclass(frozen=True)
class Pose:
    """The vehicle at one time: world NED position and velocity, ZYX Euler angles (body FRD in world)."""

    t: float
    position_ned: np.ndarray
    velocity_ned: np.ndarray
    roll: float
    pitch: float
    yaw: float


def _pose_of(vs: VehicleState) -> Pose | None:
    try:
        p = np.array([float(v) for v in vs.position_ned])
        v = np.array([float(x) for x in vs.velocity_ned])
        t, r, pt, y = float(vs.time_s), float(vs.roll), float(vs.pitch), float(vs.yaw)
    except (TypeError, ValueError, AttributeError):
        return None
    if p.shape != (3,) or v.shape != (3,) or not (np.all(np.isfinite(p)) and np.all(np.isfinite(v))):
        return None
    if not _finite(t, r, pt, y) or np.any(np.abs(p) > 1e6) or np.any(np.abs(v) > 1e3):
        return None
    return Pose(t, p, v, r, pt, y)


def _later_than(vs: VehicleState, t: float) -> bool:
    try:
        return float(vs.time_s) > t
    except (TypeError, ValueError, AttributeError):
        return False


class VehicleTrack:
    """The autopilot's states of the last `keep_s`, in time order, interpolated at any time inside.

    With `smooth_s` > 0 the positions are the autopilot's velocity integrated and pulled towards its
    position with that time constant, and the velocities are that frame's (see the module docstring).
    A position more than `jump_m` from the integrated one is a jump, not jitter, and is taken at once:
    eased in over seconds, a 3 m GNSS glitch looked like the deck moving (`faults`, tuning seed 11)."""

    def __init__(self, keep_s: float, smooth_s: float = 0.0, jump_m: float = 0.5) -> None:
        self.keep = keep_s
        self.smooth_s = smooth_s
        self.jump_m = jump_m
        self.reset()

    def reset(self) -> None:
        self._t: list[float] = []
        self._poses: list[Pose] = []
        self._arrays = None

    def add(self, states) -> None:
        """Append the states newer than the newest kept. The pilot passes its whole history (~31 states) at each
        step, of which one or two are new: their times are compared before a Pose is built and checked (it was
        13 % of a batch trial's CPU, speed's profile), so the same poses are kept."""
        for vs in states:
            if self._t and not _later_than(vs, self._t[-1]):
                continue  # not newer than what we have (or no time): _pose_of would not be kept either
            p = _pose_of(vs)
            if p is None:
                continue  # not a usable state (its time is float(vs.time_s), checked newer just above)
            p = self._smoothed(p)
            self._t.append(p.t)
            self._poses.append(p)
        cut = bisect.bisect_left(self._t, self._t[-1] - self.keep) if self._t else 0
        if cut:
            del self._t[:cut], self._poses[:cut]

    def _smoothed(self, p: Pose) -> Pose:
        tau = self.smooth_s
        last = self._poses[-1] if self._poses else None
        if tau <= 0.0 or last is None or p.t - last.t > tau:
            return p  # no smoothing, or a new start from the autopilot's own position
        dt = p.t - last.t
        s = last.position_ned + p.velocity_ned * dt
        if float(np.linalg.norm(p.position_ned - s)) > self.jump_m:
            return p  # a jump (a GNSS glitch, a reset), not jitter: taken at once, as the frames that see it are
        s = s + (dt / tau) * (p.position_ned - s)
        return Pose(p.t, s, p.velocity_ned + (p.position_ned - s) / tau, p.roll, p.pitch, p.yaw)

    def arrays(self):
        """(t, position NED (M, 3), roll, pitch, yaw) as arrays, for vectorised interpolation; None if < 2 states."""
        if len(self._poses) < 2:
            return None
        if self._arrays is None or self._arrays[0][-1] != self._t[-1] or len(self._arrays[0]) != len(self._t):
            ps = self._poses
            self._arrays = (np.array(self._t), np.array([p.position_ned for p in ps]), np.array([p.roll for p in ps]),
                            np.array([p.pitch for p in ps]), np.array([p.yaw for p in ps]))
        return self._arrays

    @property
    def newest(self) -> Pose | None:
        return self._poses[-1] if self._poses else None

    def at(self, t: float) -> Pose | None:
        """The state at t, interpolated; extrapolated with the velocity up to 0.15 s past the newest."""
        if not self._t or not _finite(t) or t < self._t[0]:
            return None
        k = bisect.bisect_right(self._t, t)
        if k >= len(self._t):
            last = self._poses[-1]
            dt = t - last.t
            if dt > _MAX_EXTRAPOLATE_S:
                return None
            return Pose(t, last.position_ned + last.velocity_ned * dt, last.velocity_ned, last.roll, last.pitch, last.yaw)
        a, b = self._poses[k - 1], self._poses[k]
        w = (t - a.t) / (b.t - a.t)
        return Pose(t, a.position_ned + w * (b.position_ned - a.position_ned),
                    a.velocity_ned + w * (b.velocity_ned - a.velocity_ned),
                    a.roll + w * _wrap(b.roll - a.roll), a.pitch + w * _wrap(b.pitch - a.pitch),
                    _wrap(a.yaw + w * _wrap(b.yaw - a.yaw)))


def camera_position(pose: Pose, offset_frd) -> np.ndarray:
    """The camera's position in world NED (its mount on the body turns with the body)."""
    return pose.position_ned + euler_to_R(pose.roll, pose.pitch, pose.yaw) @ np.asarray(offset_frd, dtype=float)


def board_in_world(board: TagPose, pose: Pose, cfg: EstimatorConfig) -> tuple[np.ndarray, float] | None:
    """(deck centre world NED, deck heading rad) from the camera <- board pose and the vehicle then."""
    try:
        t = np.asarray(board.t, dtype=float).reshape(3)
        R = np.asarray(board.R, dtype=float).reshape(3, 3)
    except (TypeError, ValueError, AttributeError):
        return None
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(R))) or not 0.0 < t[2] < _MAX_HEIGHT_M:
        return None
    R_wc = nadir_camera_rotation(pose.yaw)
    p = camera_position(pose, cfg.camera_offset_frd_m) + R_wc @ t
    x_axis = R_wc @ R[:, 0]  # the board's forward axis in world NED
    heading = math.atan2(x_axis[1], x_axis[0]) if math.hypot(x_axis[0], x_axis[1]) > 0.3 else math.nan
    return p, heading


def board_measurement(board: TagPose, pose: Pose, cfg: EstimatorConfig) -> DeckMeasurement | None:
    """The board seen at time pose.t as a measurement, with sigmas from the height and the vehicle's speed."""
    res = board_in_world(board, pose, cfg)
    if res is None:
        return None
    p, heading = res
    h = float(board.t[2])
    speed = float(np.linalg.norm(pose.velocity_ned))
    s_lat = speed * cfg.latency_sigma_s
    s_xy = math.hypot(cfg.position_sigma_m + cfg.position_sigma_per_m * h, s_lat)
    s_d = math.hypot(cfg.position_sigma_m + cfg.depth_sigma_per_m * h, s_lat)
    s_yaw = cfg.yaw_sigma_rad + cfg.yaw_sigma_per_m * h
    return DeckMeasurement(t=pose.t, position_ned=(float(p[0]), float(p[1]), float(p[2])),
                           position_sigma_m=(s_xy, s_xy, s_d),
                           yaw=heading if math.isfinite(heading) else None, yaw_sigma_rad=s_yaw)
