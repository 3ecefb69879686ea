"""The pursuit law: follow the deck by its velocity, not by an image offset (the "pursuit" preset).

The matrix law is a proportional pull on the image position: following a deck that moves at v
needs the tilt that balances the vehicle's drag at v, which it only gets from a steady offset (and
in wind from a bigger one). This law instead models the vehicle as a point mass with linear drag,

    a = g * tan(tilt) - k * (v - wind)          (level-heading frame, per axis)

and asks for the acceleration

    a_cmd = k_hat * v_deck + b_hat + a_deck + Kp(h) * e + Kd * v_rel + I

with e the deck's offset from the vehicle (m, from the aim point's image offset x metres per
pixel), v_rel its image motion (m/s, target minus vehicle), v_deck = v_vehicle + v_rel the deck's
velocity in world NED (the vehicle's own velocity as the autopilot reports it), a_deck its filtered
derivative (the centripetal acceleration on a circle), k_hat and b_hat an online least-squares fit
of the drag and the wind's push (y = g tan(tilt) - a_vehicle = k v + b, per NED axis), and I a
bounded integral of e with anti-windup. With k_hat = k the relative motion is a damped
second-order system e'' = -Kp e - (Kd + k) e' - I, whatever the deck's speed. Kp is scheduled by
height (bounded, unlike the cell law's pull, which grows as 1/h).

Frames: e, v_rel, the commanded acceleration: level heading frame (f = body forward, r = body right,
from the camera: x right = r, y down = -f); v_deck, a_deck, the drag fit and the integral: world NED.
Tilt: pitch = -atan(a_f / g) (nose down accelerates forward), roll = atan(a_r / g).

Pure and deterministic: every input is checked, every state bounded.
"""

from __future__ import annotations

import math

from tagland.config.pursuit import PursuitConfig
from tagland.control.planar import accel_of_tilt_deg, bounded_accel, clamp, clamp_norm, tilt_accel_ned, tilt_deg_of_accel
from tagland.frames import heading_to_ned, ned_to_heading

_MAX_DT = 0.5  # longer gaps restart the derivatives and do not integrate
_MAX_SPEED = 50.0  # m/s
_MAX_ACCEL = 100.0  # m/s^2


def _finite(*xs) -> bool:
    return all(x is not None and isinstance(x, (int, float)) and math.isfinite(x) for x in xs)


def gain_schedule(c, h: float) -> float:
    """Kp at height h (m above the tag): kp_near_per_s2 at and below near_height_m, kp_far_per_s2 at and above
    far_height_m, linear between (the pursuit law's and the deck law's configs both carry these four)."""
    span = c.far_height_m - c.near_height_m
    w = min(max((h - c.near_height_m) / span, 0.0), 1.0) if span > 0 else (0.0 if h <= c.near_height_m else 1.0)
    return c.kp_near_per_s2 + w * (c.kp_far_per_s2 - c.kp_near_per_s2)


class DragFit:
    """Recursive least squares of y = k v + b per NED axis (unknowns k, b_n, b_e), with forgetting.

    y = g tan(tilt) - dv/dt. Updated only while the vehicle moves (v says something about k);
    k is kept in [k_min, k_max], |b| <= b_max, the covariance bounded (no blow-up without excitation).
    """

    def __init__(self, cfg: PursuitConfig) -> None:
        self.cfg = cfg
        self.reset()

    def reset(self) -> None:
        c = self.cfg
        self.k, self.b = c.drag_prior_per_s, [0.0, 0.0]
        self.P = [[c.drag_prior_var, 0.0, 0.0], [0.0, c.wind_prior_var, 0.0], [0.0, 0.0, c.wind_prior_var]]
        self._last: tuple[float, float, float] | None = None  # (t, vn, ve)
        self._acc: tuple[float, float] | None = None

    def update(self, t: float, vn: float, ve: float, roll: float, pitch: float, yaw: float) -> None:
        c = self.cfg
        vn, ve = clamp(vn, _MAX_SPEED), clamp(ve, _MAX_SPEED)  # an estimate beyond this is not a multirotor's
        last, self._last = self._last, (t, vn, ve)
        if last is None or not (1e-3 < t - last[0] <= _MAX_DT):
            self._acc = None
            return
        dt = t - last[0]
        raw = (clamp((vn - last[1]) / dt, _MAX_ACCEL), clamp((ve - last[2]) / dt, _MAX_ACCEL))
        a = dt / (c.drag_accel_filter_s + dt)
        self._acc = raw if self._acc is None else tuple(p + a * (r - p) for p, r in zip(self._acc, raw))
        if not c.drag_estimate or math.hypot(vn, ve) < c.drag_min_speed_m_s:
            return
        tn, te = tilt_accel_ned(roll, pitch, yaw)
        lam = math.exp(-dt / c.drag_memory_s)
        for y, phi in ((tn - self._acc[0], (vn, 1.0, 0.0)), (te - self._acc[1], (ve, 0.0, 1.0))):
            self._rls(clamp(y, 30.0), phi, lam)
        self.k = min(max(self.k, c.drag_min_per_s), c.drag_max_per_s)
        self.b = [clamp(self.b[0], c.wind_max_m_s2), clamp(self.b[1], c.wind_max_m_s2)]

    def _rls(self, y: float, phi: tuple[float, float, float], lam: float) -> None:
        P, th = self.P, [self.k, self.b[0], self.b[1]]
        Pphi = [sum(P[i][j] * phi[j] for j in range(3)) for i in range(3)]
        den = lam + sum(phi[i] * Pphi[i] for i in range(3))
        gain = [p / den for p in Pphi]
        err = y - sum(phi[i] * th[i] for i in range(3))
        th = [th[i] + gain[i] * err for i in range(3)]
        P = [[(P[i][j] - gain[i] * Pphi[j]) / lam for j in range(3)] for i in range(3)]
        cap = (self.cfg.drag_prior_var, self.cfg.wind_prior_var, self.cfg.wind_prior_var)
        for i in range(3):  # bounded covariance: forgetting without excitation must not wind it up
            if P[i][i] > cap[i]:
                s = math.sqrt(cap[i] / P[i][i])
                for j in range(3):
                    P[i][j] *= s
                    P[j][i] *= s
        if all(math.isfinite(v) for v in th) and all(math.isfinite(v) for row in P for v in row):
            self.P, self.k, self.b = P, th[0], [th[1], th[2]]


class PursuitLaw:
    def __init__(self, cfg: PursuitConfig) -> None:
        self.cfg = cfg
        self.drag = DragFit(cfg)
        self.reset()

    def reset(self) -> None:
        self.drag.reset()
        self.restart()

    def restart(self) -> None:
        """A new acquisition: forget the deck's motion and the integral (keep the drag fit)."""
        self.deck_v: tuple[float, float] | None = None  # world NED, m/s
        self.deck_a: tuple[float, float] = (0.0, 0.0)  # world NED, m/s^2 (= turn rate x velocity)
        self.turn_rate = 0.0  # rad/s, positive = turning from north to east (clockwise seen from above)
        self.integral = (0.0, 0.0)  # m*s: world NED, or (along, across) the deck's path
        self._path = 0.0  # direction of the deck's path, rad from north
        self._t: float | None = None
        self.last_accel: tuple[float, float] = (0.0, 0.0)  # commanded, heading frame (f, r)

    def observe_vehicle(self, t: float, vn, ve, roll: float, pitch: float, yaw) -> None:
        if _finite(t, vn, ve, roll, pitch, yaw):
            self.drag.update(t, vn, ve, roll, pitch, yaw)

    def gain_p(self, h: float | None) -> float:
        c = self.cfg
        if h is None or not math.isfinite(h):
            return c.kp_far_per_s2
        return gain_schedule(c, h)

    def command(self, t: float, e_fr: tuple[float, float], v_rel_fr: tuple[float, float] | None, h: float | None,
                vn, ve, yaw, max_tilt_deg: float, integrate: bool) -> tuple[float, float]:
        """(pitch_deg, roll_deg) for the offset e and relative velocity (heading frame, m and m/s)."""
        c = self.cfg
        yaw = yaw if _finite(yaw) else 0.0
        ef, er = (clamp(e_fr[0], c.offset_max_m), clamp(e_fr[1], c.offset_max_m)) if _finite(*e_fr) else (0.0, 0.0)
        vr = v_rel_fr if v_rel_fr is not None and _finite(*v_rel_fr) else None
        vr = (clamp(vr[0], 20.0), clamp(vr[1], 20.0)) if vr is not None else None
        dt = None if self._t is None else t - self._t
        dt = dt if dt is not None and 0.0 < dt <= _MAX_DT else None
        self._t = t
        # the deck's velocity and acceleration, world NED
        if vr is not None and _finite(vn, ve):
            rn, re = heading_to_ned(vr[0], vr[1], yaw)
            raw = (clamp(vn + rn, 30.0), clamp(ve + re, 30.0))
            if self.deck_v is None or dt is None:
                self.deck_v, self.deck_a, self.turn_rate = raw, (0.0, 0.0), 0.0
            else:
                self._track_deck(raw, dt)
        # feed-forward (NED): drag balance at the deck's speed, the wind's push, the deck's acceleration;
        # the deck's velocity turned ahead by lead_s (the filter's and the vehicle's response lag)
        ffn = ffe = 0.0
        if self.deck_v is not None:
            k, w = self.drag.k, self.turn_rate
            c_, s_ = math.cos(w * c.lead_s), math.sin(w * c.lead_s)
            vn_, ve_ = self.deck_v[0] * c_ - self.deck_v[1] * s_, self.deck_v[0] * s_ + self.deck_v[1] * c_
            an, ae = clamp_norm(-w * ve_, w * vn_, c.deck_accel_max_m_s2)
            self.deck_a = (an, ae)
            ffn = k * vn_ + c.accel_feedforward * an
            ffe = k * ve_ + c.accel_feedforward * ae
        if c.wind_feedforward:  # g tan(tilt) = a + k v + b: b is the tilt the wind needs at rest
            ffn += self.drag.b[0]
            ffe += self.drag.b[1]
        ff_f, ff_r = ned_to_heading(ffn, ffe, yaw)
        # feedback (heading frame): PD on the relative position, P bounded
        kp = self.gain_p(h)
        pf, pr = clamp_norm(kp * ef, kp * er, c.p_max_m_s2)
        df, dr = (c.kd_per_s * vr[0], c.kd_per_s * vr[1]) if vr is not None else (0.0, 0.0)
        # integral, anti-windup: clamped, and no growth while the command is saturated. Kept in world NED
        # (a steady push: wind) or along/across the deck's path (a lag that turns with the deck on a circle)
        en, ee = heading_to_ned(ef, er, yaw)
        path = self._path_angle() if c.integral_frame == "path" else 0.0
        ea, ex = ned_to_heading(en, ee, path)
        if integrate and dt is not None and c.ki_per_s3 > 0.0:
            cap = c.integral_max_m_s2 / c.ki_per_s3
            sat = math.hypot(*self.last_accel) >= accel_of_tilt_deg(max_tilt_deg) * 0.999
            if not sat:
                self.integral = (clamp(self.integral[0] + ea * dt, cap), clamp(self.integral[1] + ex * dt, cap))
        i_n, i_e = heading_to_ned(c.ki_per_s3 * self.integral[0], c.ki_per_s3 * self.integral[1], path)
        i_f, i_r = ned_to_heading(i_n, i_e, yaw)
        af, ar = ff_f + pf + df + i_f, ff_r + pr + dr + i_r
        af, ar = bounded_accel(af, ar, max_tilt_deg)
        self.last_accel = (af, ar)
        return tilt_deg_of_accel(af, ar)

    def _path_angle(self) -> float:
        """Direction of the deck's motion from north (rad), kept while the deck is too slow to have one."""
        v = self.deck_v
        if v is not None and math.hypot(*v) > self.cfg.turn_min_speed_m_s:
            self._path = math.atan2(v[1], v[0])
        return self._path

    def _track_deck(self, raw: tuple[float, float], dt: float) -> None:
        """Low-pass the deck velocity; its turn rate from successive headings (a circle: constant)."""
        c = self.cfg
        a = dt / (c.deck_filter_s + dt)
        old = self.deck_v
        new = (old[0] + a * (raw[0] - old[0]), old[1] + a * (raw[1] - old[1]))
        sp2 = new[0] ** 2 + new[1] ** 2
        if sp2 > c.turn_min_speed_m_s ** 2 and old[0] ** 2 + old[1] ** 2 > c.turn_min_speed_m_s ** 2:
            w_raw = math.atan2(old[0] * new[1] - old[1] * new[0], old[0] * new[0] + old[1] * new[1]) / dt
            b = dt / (c.deck_accel_filter_s + dt)
            self.turn_rate = clamp(self.turn_rate + b * (w_raw - self.turn_rate), c.turn_rate_max_rad_s)
        else:  # too slow to have a heading: no turn to feed forward
            self.turn_rate *= 1.0 - dt / (c.deck_accel_filter_s + dt)
        self.deck_v = new

    def descent_gate(self, e_fr: tuple[float, float], h: float | None) -> float:
        """1 = descend at the law's rate, 0 = hold the height: only come down when centred."""
        c = self.cfg
        if c.gate_radius_m <= 0.0 or not _finite(*e_fr):
            return 1.0 if c.gate_radius_m <= 0.0 else 0.0
        r_ok = c.gate_radius_m + c.gate_radius_per_m * (h if h is not None and math.isfinite(h) else 0.0)
        d = math.hypot(*e_fr)
        return min(max((2.0 * r_ok - d) / r_ok, 0.0), 1.0)
