"""Where to wait for a deck the vehicle cannot follow now (tagland.control.deck_law): the intercept.

In wind, keeping pace on the deck's leg into it can need more lean than the pilot has: on a 5 m
circle at 1 m/s in 4.5 m/s of wind the upwind leg asks ~38 deg at the steady wind and ~45 with a
one-sigma gust; the vehicle falls behind downwind, loses the deck and, searching into the wind,
never finds it again (wind tuning: every trial above 3.8 m/s missed so). So every step the law
asks whether the deck's predicted path can be followed from now through a landing; when it cannot,
it flies (or holds) to where the predicted deck will be reachable and followable down to a
touchdown, and waits there with the camera's footprint over the path.

The model is the law's (tagland.control.pursuit): a point mass with linear drag k and the air's
push b (DragFit's; b = -k w in a steady wind w). Holding a ground velocity v while accelerating by
a takes the lean's push `keep_pace_accel` = k v + b + a (one definition: the law's need is it).
The ground velocities a lean limit allows are a disk about the wind w = -b/k of radius
v_air = g tan(limit) / k, so the points the vehicle reaches in tau lie within v_air tau of
x + w tau (the drift field's reachable set, Zermelo's problem): the deck's predicted p(tau) is
reachable once |p(tau) - x - w tau| <= v_air tau.

The deck's path is the estimator's coordinated turn with its speed and turn rate held (its
along-track acceleration left out: it decays within 2 s), sampled every `step_s` to `horizon_s`, and
used while the estimate's position error now stays within the camera footprint's half width at the
search altitude. Not the error predicted at tau: the linearised error of the estimator's turn rate
(~0.12 rad/s on a 5 m circle at 1 m/s, its heading measured to 0.2 rad from 8 m) grows as tau^2 to
the circle's size within 12 s, while the plan is made again every step from an estimate the camera
keeps fresh (the wait climbs until its footprint reaches the deck). Following it from tau for
the landing is possible when keeping pace needs at most `follow_deg` all the way with a one-sigma
gust on the steady wind (the spread of the air's push about its average; the physics bound,
tools/physics_bound.py, judges a path followable so) and a commit fits the touchdown tilt less the
commit's margin at some point of the wait at the commit height (the leg a commit is taken on).
The intercept is the earliest tau where that holds and p(tau) is reachable. None (the law follows the deck as before) when keeping pace from now through a landing
stays within `follow_deg`: the intercept acts only where the deck outruns the lean limit; and None
when no such tau lies within the horizon (the law keeps to what it did: follow, decline). Pure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tagland.control.deck_commit import commit_tilt_margin_deg
from tagland.control.deck_estimator import DeckEstimate
from tagland.control.laws import Steer
from tagland.control.planar import G, accel_of_tilt_deg
from tagland.control.search import SearchPattern, steer_to
from tagland.frames import ned_to_heading

_V, _PSI, _W = 3, 4, 5  # the speed's, heading's and turn rate's indices in the estimator's state
_STRAIGHT_RAD_S = 1e-6  # below this turn rate the path is a straight line


def keep_pace_accel(k: float, v_ne, push_ne, a_ne) -> tuple[float, float]:
    """The lean's push (world NE, m/s^2) that holds ground velocity `v_ne` while accelerating by `a_ne`, against
    the linear drag `k` and the air's push `push_ne` (the law's b: -k x the wind)."""
    return k * v_ne[0] + push_ne[0] + a_ne[0], k * v_ne[1] + push_ne[1] + a_ne[1]


def air_model(fit_k: float, push_ne, v_ne, k_air: float) -> tuple[float, tuple[float, float]]:
    """(k, push) for `keep_pace_accel` at other velocities than `v_ne`: the drag fit's push at `v_ne` (fit_k v + push)
    kept, the slope at least the airframe's `k_air` (a fit around a slow deck cannot tell drag from wind)."""
    k = max(fit_k, k_air)
    return k, (push_ne[0] + (fit_k - k) * v_ne[0], push_ne[1] + (fit_k - k) * v_ne[1])


@dataclass(frozen=True)
class Intercept:
    tau_s: float  # when the deck is predicted at the point
    point_ne: tuple[float, float]  # where to wait, world NE
    sigma_m: float  # the prediction's 1-sigma position error there


def deck_path(est: DeckEstimate, taus: np.ndarray):
    """(positions (n, 2), velocities (n, 2), accelerations (n, 2), headings (n,)) world NE along the coordinated
    turn from the estimate, speed and turn rate held."""
    v, w, psi0 = est.speed_m_s, est.turn_rate_rad_s, est.heading_rad
    psi = psi0 + w * taus
    c, s = np.cos(psi), np.sin(psi)
    if abs(w) > _STRAIGHT_RAD_S:
        dn, de = v / w * (s - math.sin(psi0)), -v / w * (c - math.cos(psi0))
    else:
        dn, de = v * taus * math.cos(psi0), v * taus * math.sin(psi0)
    pos = np.stack([est.position_ned[0] + dn, est.position_ned[1] + de], axis=1)
    vel = np.stack([v * c, v * s], axis=1)
    acc = np.stack([-v * w * s, v * w * c], axis=1)
    return pos, vel, acc, psi


def path_sigma(est: DeckEstimate, taus: np.ndarray) -> np.ndarray:
    """The predicted position's 1-sigma error (m) at each tau: the position's, and the speed's, heading's and turn
    rate's spread carried along (independent, to first order)."""
    P = est.covariance
    sv, sp, sw = (math.sqrt(max(float(P[i, i]), 0.0)) for i in (_V, _PSI, _W))
    v = abs(est.speed_m_s)
    return np.sqrt(est.position_sigma_m ** 2 + (sv * taus) ** 2 + (v * sp * taus) ** 2
                   + (0.5 * v * sw * taus ** 2) ** 2)


def intercept(est: DeckEstimate, vehicle_ne, k: float, push_ne, follow_deg: float, commit_deg,
              landing: tuple[float, float, float], horizon_s: float, step_s: float, reach_m: float,
              gust_m_s2: float = 0.0) -> Intercept | None:
    """Where to wait for the deck (module docstring), or None: follow it as before.

    `commit_deg(need_ne, heading_rad)` is the most keeping pace may need at a commit with the need `need_ne` (world
    NE, m/s^2) and the yaw on `heading_rad`; `landing` (the descent to the commit height, the wait there for a
    commit, the final approach), s: a start is good when a commit fits at some point of the wait and the deck can
    be followed from the start through that commit's final approach; `reach_m` the footprint's half width the
    prediction is trusted to; `gust_m_s2` a gust's push (one sigma) that following must have room for."""
    vals = (k, push_ne[0], push_ne[1], vehicle_ne[0], vehicle_ne[1], *landing, horizon_s, step_s, follow_deg,
            gust_m_s2)
    if not all(math.isfinite(float(x)) for x in vals) or k <= 0.0 or step_s <= 0.0 or follow_deg <= 0.0:
        return None
    n_desc, n_wait, n_final = (max(int(math.ceil(max(x, 0.0) / step_s)), 0) for x in landing)
    n_land = n_desc + n_wait + n_final
    n_h = int(min(horizon_s, 1e3) / step_s)
    taus = step_s * np.arange(n_h + n_land + 1, dtype=float)
    pos, vel, acc, psi = deck_path(est, taus)
    if not np.all(np.isfinite(pos)):
        return None
    nn, ne = keep_pace_accel(k, (vel[:, 0], vel[:, 1]), push_ne, (acc[:, 0], acc[:, 1]))
    need = np.degrees(np.arctan(np.hypot(nn, ne) / G))
    room = accel_of_tilt_deg(follow_deg) - max(gust_m_s2, 0.0)  # the lean's push left beside a gust
    follow = np.hypot(nn, ne) <= room
    if bool(np.all(follow[:n_land + 1])):
        return None  # followable through a landing from now: the law follows (and commits where a commit fits)
    run = np.zeros(len(taus) + 1, dtype=int)  # run[i]: how many steps from i on can be followed
    for i in range(len(taus) - 1, -1, -1):
        run[i] = run[i + 1] + 1 if follow[i] else 0
    fits = [bool(follow[j]) and need[j] <= commit_deg((nn[j], ne[j]), psi[j]) for j in range(len(taus))]
    # a start is good when a commit fits in the wait and the deck can be followed from the start through its final
    starts = range(n_h + 1)
    good = [any(fits[j] and run[i] > j - i + n_final for j in range(i + n_desc, i + n_desc + n_wait + 1))
            for i in starts]
    wn, we = -push_ne[0] / k, -push_ne[1] / k  # the steady wind the push says
    v_air = accel_of_tilt_deg(follow_deg) / k  # reaching it, a gust comes and goes: the whole lean
    sigma = path_sigma(est, taus)
    if sigma[0] > reach_m:
        return None  # the deck is no longer where the footprint would find it
    for i in starts:
        if good[i]:
            gap = math.hypot(pos[i, 0] - vehicle_ne[0] - wn * taus[i], pos[i, 1] - vehicle_ne[1] - we * taus[i])
            if gap <= v_air * taus[i]:
                return Intercept(float(taus[i]), (float(pos[i, 0]), float(pos[i, 1])), float(sigma[i]))
    return None


def commit_tilt_fit(touchdown, margin_deg: float):
    """commit_deg for `intercept`: the touchdown tilt in the lean's direction (tagland.control.airframe.TouchdownTilt;
    the yaw on the deck's heading) less `margin_deg`."""
    def fit(need_ne, heading_rad: float) -> float:
        return touchdown.limit_deg(*ned_to_heading(need_ne[0], need_ne[1], heading_rad)) - margin_deg
    return fit


class DeckIntercept:
    """The deck law's intercept: this step's (`update`, every step the deck is estimated) and the steer to it."""

    def __init__(self, cfg, touchdown) -> None:
        self.config = cfg  # PilotConfig
        self.touchdown = touchdown  # tagland.control.airframe.TouchdownTilt
        self.plan: Intercept | None = None

    def reset(self) -> None:
        self.plan = None
        self._wind: tuple[float, float, float] | None = None  # (t, push NE at rest) with the airframe's drag
        self.gust_m_s2 = 0.0  # the push's spread about that average, one sigma per axis

    def update(self, g: dict, t: float, drag, push_ne, focal_px: float | None, size: tuple[int, int]) -> None:
        """The intercept for the deck law's geometry `g` (DeckLaw._geometry) at `t`, with its drag fit `drag` and the
        push of the air now `push_ne` (the law's: a = k v + push)."""
        c = self.config
        d = c.deck
        self.plan = None
        if not d.intercept:
            return
        k, (bn, be) = air_model(drag.k, push_ne, g["pose"].velocity_ned[:2], c.airframe.drag_per_s)
        if not (math.isfinite(bn) and math.isfinite(be)):
            return
        if self._wind is None or not 0.0 <= t - self._wind[0] <= 1.0:
            self._wind, self.gust_m_s2 = (t, bn, be), 0.0
        a = (t - self._wind[0]) / (d.intercept_wind_tau_s + t - self._wind[0])
        self._wind = (t, self._wind[1] + a * (bn - self._wind[1]), self._wind[2] + a * (be - self._wind[2]))
        spread = 0.5 * ((bn - self._wind[1]) ** 2 + (be - self._wind[2]) ** 2)
        self.gust_m_s2 = math.sqrt(self.gust_m_s2 ** 2 + a * (spread - self.gust_m_s2 ** 2))
        landing = (max(g["h"] - c.descent.final_height_m, 0.0) / d.fast_rate_m_s, d.commit_wait_s, d.intercept_final_s)
        margin = commit_tilt_margin_deg(d, math.hypot(drag.b[0], drag.b[1]))
        reach = SearchPattern.footprint_half_m(c.mission.takeoff_altitude_m, focal_px, size)
        self.plan = intercept(g["est"], g["pose"].position_ned[:2], k, self._wind[1:],
                              c.grid.max_tilt_deg - d.intercept_margin_deg, commit_tilt_fit(self.touchdown, margin),
                              landing, d.intercept_horizon_s, d.intercept_step_s, reach, self.gust_m_s2)

    def steer(self, g: dict, veh, drag, push_ne, focal_px: float | None, size: tuple[int, int]) -> Steer | None:
        """Fly to the intercept and wait there (leaning up to the law's limit, against the push now, `push_ne`, with
        the drag fit's k), climbing (up to the search altitude) until the camera's footprint reaches the deck's
        predicted position now; None without an intercept."""
        p = self.plan
        if p is None or g is None:
            return None
        c = self.config
        top = c.mission.takeoff_altitude_m
        now = g["est"].position_ned
        far = math.hypot(now[0] - p.point_ne[0], now[1] - p.point_ne[1]) + 2.0 * g["sigma"]
        see = far / max(SearchPattern.footprint_half_m(1.0, focal_px, size), 1e-3)
        alt = veh.altitude_m if veh.altitude_m is not None and math.isfinite(veh.altitude_m) else top
        k, push = air_model(drag.k, push_ne, g["pose"].velocity_ned[:2], c.airframe.drag_per_s)
        return steer_to(p.point_ne, g["pose"], veh, _Air(k, push), c, min(max(see, alt), top),
                        max_tilt_deg=c.grid.max_tilt_deg)


@dataclass(frozen=True)
class _Air:
    """The drag model steer_to flies with (DragFit's k and b)."""
    k: float
    b: tuple[float, float]
