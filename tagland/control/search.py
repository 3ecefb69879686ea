"""Finding the deck: an expanding square over the camera's footprint, and steering to a point.

The pattern starts where the search starts (the vehicle's position, world NED) and flies legs north,
east, south, west of lengths s, s, 2s, 2s, 3s, ... with s = `search_overlap` x the short side of the
camera's footprint at the search altitude (2 h tan(half field of view), from the focal length and the
image size), so that neighbouring legs' footprints overlap; past `search_radius_m` it starts again.
The altitude steps down while the pattern finds nothing: the detector's range is unknown in flight (a 0.5 m tag
is ~11 px from 9.3 m and went unseen through 1.5 px of blur for 120 s of an unnamed sweep's trial, yet was seen
from 7 m), so each `search_descend_after_s` of pattern flight multiplies the altitude by `search_descend_ratio`
(the tag ~18 % wider in pixels at each step, the same ratio from any height), down to `search_floor_m` (never
below where the search began), and the legs are laid out again at the new footprint's spacing. It never climbs
back within a flight: what hid the board (blur, haze, a dim scene) does not go away.
The search never starts higher than where the board's largest tag is `search_min_tag_px` wide (`ceiling_m`): from a
12 m take-off the 0.5 m tag is ~9 px, below what AprilTag finds even in a sharp frame, so the pattern would fly a
step or two of its legs blind before it stepped down to where it can see.
`steer_to` flies to a point at the search altitude: the velocity towards it (bounded by
`search_speed_m_s`), plus the point's own velocity when it moves (a rover reporting its GNSS fix: flying
to where it is, not with it, never caught a 5 m/s car), fed forward through the drag fit, the velocity
error fed back; the tilt limit bounds the whole.
"""

from __future__ import annotations

import math

import numpy as np

from tagland.config.pilot import DEFAULT_FOCAL_PX, PilotConfig
from tagland.control.laws import Steer
from tagland.control.planar import bounded_accel, clamp_norm, tilt_deg_of_accel
from tagland.frames import ned_to_heading

_REACHED_M = 2.0
_K_POS = 0.6  # 1/s: velocity asked per metre to go
_K_VEL = 1.5  # m/s^2 per m/s of velocity error
_K_ALT = 0.8  # downward m/s per metre above the search altitude
_DIRS = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))  # north, east, south, west
_GAP_S = 0.5  # a longer gap between two pattern steps was time spent on something else (tracking, a chase)


class SearchPattern:
    def __init__(self, cfg: PilotConfig) -> None:
        self.cfg = cfg
        self.reset()

    def reset(self) -> None:
        self._centre: np.ndarray | None = None
        self._points: list[np.ndarray] = []
        self._k = 0
        self._steps = 0  # altitude steps taken down, this flight
        self._flown_s = 0.0  # pattern flight since the last step, s
        self._last_t: float | None = None

    def altitude_m(self, base_m: float) -> float:
        """The search altitude now: base_m stepped down while the pattern found nothing, m."""
        d = self.cfg.deck
        if not math.isfinite(base_m):
            return base_m
        return max(base_m * d.search_descend_ratio ** self._steps, min(d.search_floor_m, base_m))

    def ceiling_m(self, takeoff_m: float, focal_px: float | None) -> float:
        """The search's base altitude: `takeoff_m`, but no higher than where the board's largest tag is
        `search_min_tag_px` wide (focal_px: the camera's focal length, px; None: `descent.reference_focal_px`, the
        pilot's focal length for an observation that carries none), m.
        Measured from the ground, not the deck (the deck's height is not known here), so a little low: safe."""
        d = self.cfg.deck
        f = focal_px if focal_px else self.cfg.descent.reference_focal_px
        top = f * max(t.size_m for t in d.board.tags) / d.search_min_tag_px
        return min(takeoff_m, top) if math.isfinite(takeoff_m) else takeoff_m

    def restart(self, centre_ne) -> None:
        """The next pattern starts at centre_ne (world NE), or where the vehicle is when it starts (None)."""
        self._centre = None if centre_ne is None else np.array(centre_ne, dtype=float)[:2]
        self._points, self._k = [], 0

    @staticmethod
    def footprint_half_m(altitude_m: float, focal_px: float | None, size: tuple[int, int]) -> float:
        """Half the short side of the camera's footprint on the ground from altitude_m, m."""
        f = focal_px if focal_px else DEFAULT_FOCAL_PX  # the default camera's
        return altitude_m * 0.5 * min(size) / f  # the altitude x tan of the half field of view

    def spacing_m(self, altitude_m: float, focal_px: float | None, size: tuple[int, int]) -> float:
        return max(self.cfg.deck.search_overlap * 2.0 * self.footprint_half_m(altitude_m, focal_px, size), 1.0)

    def waypoint(self, pose, base_m: float, focal_px: float | None, size: tuple[int, int], t: float):
        """The point to fly to at time t (s), world NE, on the pattern flown at `altitude_m(base_m)`."""
        if self._centre is None:
            self._centre = pose.position_ned[:2].copy()
        self._count(t, base_m)
        if not self._points:
            self._points = self._legs(self.spacing_m(self.altitude_m(base_m), focal_px, size))
            near = [float(np.linalg.norm(pose.position_ned[:2] - q)) for q in self._points]
            self._k = int(np.argmin(near)) if self._k and np.all(np.isfinite(near)) else 0  # a new step: go on nearby
        p = self._points[self._k]
        if np.linalg.norm(pose.position_ned[:2] - p) < _REACHED_M:
            self._k = (self._k + 1) % len(self._points)
            p = self._points[self._k]
        return p

    def _count(self, t: float, base_m: float) -> None:
        d = self.cfg.deck
        if self._last_t is not None and 0.0 < t - self._last_t <= _GAP_S:
            self._flown_s += t - self._last_t
        self._last_t = t
        if self._flown_s >= d.search_descend_after_s:
            self._flown_s = 0.0
            if self.altitude_m(base_m) > min(d.search_floor_m, base_m):  # above the floor: a step down
                self._steps += 1
                self._points = []  # laid out again at the lower altitude's spacing

    def _legs(self, s: float) -> list[np.ndarray]:
        if not (np.all(np.isfinite(self._centre)) and math.isfinite(s) and s > 0.0):
            return [self._centre.copy()]  # no leg ever leaves a radius around a non-finite point: never lay one out
        reach = self.cfg.deck.search_radius_m * math.sqrt(2)
        pts, at = [], self._centre.copy()
        for n in range(1, int(2.0 * reach / s) + 3):  # bounded: far from the origin a leg can round to nothing
            for rep in range(2):
                d = _DIRS[len(pts) % 4]
                nxt = at + n * s * np.array(d)
                if np.linalg.norm(nxt - self._centre) > reach:
                    return pts or [self._centre.copy()]
                pts.append(nxt)
                at = nxt
        return pts or [self._centre.copy()]


def steer_to(target_ne, pose, veh, drag, cfg: PilotConfig, altitude_m: float,
             target_velocity_ne=(0.0, 0.0), max_tilt_deg: float | None = None) -> Steer:
    """Fly to a point (world NE) moving at `target_velocity_ne`, at the search altitude, holding the vehicle's yaw
    (the frame of the tilt), leaning at most `max_tilt_deg` (None: the search's limit)."""
    d = cfg.deck
    to = np.asarray(target_ne, dtype=float)[:2] - pose.position_ned[:2]
    vn_des, ve_des = clamp_norm(_K_POS * to[0], _K_POS * to[1], d.search_speed_m_s)
    tv = np.asarray(target_velocity_ne, dtype=float)[:2]
    if np.all(np.isfinite(tv)):
        vn_des, ve_des = vn_des + float(tv[0]), ve_des + float(tv[1])
    vn, ve = pose.velocity_ned[0], pose.velocity_ned[1]
    a_n = drag.k * vn_des + drag.b[0] + _K_VEL * (vn_des - vn)
    a_e = drag.k * ve_des + drag.b[1] + _K_VEL * (ve_des - ve)
    af, ar = ned_to_heading(a_n, a_e, pose.yaw)
    lim = d.search_max_tilt_deg if max_tilt_deg is None else max_tilt_deg
    pitch_deg, roll_deg = tilt_deg_of_accel(*bounded_accel(af, ar, lim))
    alt = veh.altitude_m if veh.altitude_m is not None else altitude_m
    rate = min(max(_K_ALT * (alt - altitude_m), -cfg.thrust.climb_rate_m_s), 1.0)
    return Steer(pitch_deg, roll_deg, rate, pose.yaw)
