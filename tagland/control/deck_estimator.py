"""The deck's state in world NED from timestamped measurements: an extended Kalman filter.

    est = DeckEstimator(cfg); est.update(measurement) -> accepted?; est.predict(t) -> DeckEstimate

Pure and synchronous like the pilot: no clock of its own, time comes with each measurement and
each query. State (world NED, SI units):

    x = [n, e, d, v, psi, w, a, vd]

n, e, d the deck centre's position; v its speed along its heading psi (rad from north, towards
east: a rover drives where it points, so its velocity is v (cos psi, sin psi)); w = dpsi/dt the
turn rate; a = dv/dt the along-track acceleration; vd the vertical speed (a heaving deck). This is
the constant-turn-rate-and-acceleration model (CTRA): a deck on a circle has constant v and w,
one that brakes has a < 0. a, w and vd are mean-reverting (time constants in the config), so a
deck that is not seen coasts on a bounded prediction while its covariance grows.

Measurements (`DeckMeasurement`): any of position (n, e, d), heading (the board's yaw) and
horizontal velocity (a rover's GNSS hint), each with its standard deviation, at its own time.
One that is late (older than the newest fused one, by up to `max_lag_s`) is fused at its own time
and the later ones are fused again after it (the filter keeps its posteriors of the last
`max_lag_s`). Each is gated by its normalised innovation squared (NIS) against the chi-square
99.9 % bound of its dimension; a track that rejects everything for `reinit_after_s` starts again
from the newest measurement (it was the track that was wrong, not the world). A rover's GNSS hint
wanders (correlated over ~30 s): it may move the position only while the track is less sure than
the hint, and only frames clear a frame's rejection (fused as white noise, hundreds of hints had
made a centimetre-sure track 3 m off that gated out every frame of the car in `city`). A restart
on a frame must agree with a recent hint; hints rejected for `reinit_after_s` restart the track
from the hint, and a still track the moving hints disowned was a decoy (a copy of the board's tag
on the ground): frames near it are dropped for the rest of the flight (tagland.control.deck_hint).

Every output is finite and bounded: states are clamped to physical limits and the covariance to
`max_position_var` and friends; a non-finite result restarts the track.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tagland.config.pilot import EstimatorConfig
from tagland.control.deck_hint import HintVetting

N, E, D, V, PSI, W, A, VD = range(8)
_DIM = 8
# chi-square 99.9 % quantiles by degrees of freedom (1..6)
CHI2_999 = (10.828, 13.816, 16.266, 18.467, 20.515, 22.458)
_LIMITS = np.array([1e5, 1e5, 1e3, 40.0, math.inf, 3.0, 15.0, 10.0])
_MAX_SUBSTEP_S = 0.05
_MAX_PREDICT_S = 60.0
_MAX_SUBSTEPS = 200
_RESTART_GAP_S = 10.0
_AXIS = {"n": N, "e": E}


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _ok(x) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


@dataclass(frozen=True)
class DeckMeasurement:
    """What one frame (or one hint) says about the deck, world NED, at time `t` (the caller's clock).

    Any of the groups may be None; a measurement with none of them says nothing.
    """

    t: float
    position_ned: tuple[float, float, float] | None = None
    position_sigma_m: tuple[float, float, float] = (0.1, 0.1, 0.1)
    yaw: float | None = None  # the board's heading, rad from north
    yaw_sigma_rad: float = 0.1
    velocity_ne: tuple[float, float] | None = None  # m/s (a hint: the rover's GNSS)
    velocity_sigma_m_s: float = 0.3
    source: str = "vision"


@dataclass(frozen=True)
class DeckEstimate:
    """The deck at time `t`: world NED, with the covariance of x = [n, e, d, v, psi, w, a, vd]."""

    t: float
    position_ned: tuple[float, float, float]
    speed_m_s: float
    heading_rad: float
    turn_rate_rad_s: float
    accel_m_s2: float
    vertical_speed_m_s: float
    covariance: np.ndarray
    age_s: float  # since the newest measurement fused

    @property
    def velocity_ne(self) -> tuple[float, float]:
        return self.speed_m_s * math.cos(self.heading_rad), self.speed_m_s * math.sin(self.heading_rad)

    @property
    def accel_ne(self) -> tuple[float, float]:
        """Along-track acceleration plus the centripetal one (w x v), world NE, m/s^2."""
        c, s = math.cos(self.heading_rad), math.sin(self.heading_rad)
        v, w, a = self.speed_m_s, self.turn_rate_rad_s, self.accel_m_s2
        return a * c - v * w * s, a * s + v * w * c

    @property
    def position_sigma_m(self) -> float:
        """1-sigma horizontal position uncertainty (root of the larger eigenvalue), m."""
        P = self.covariance[:2, :2]
        return float(math.sqrt(max(np.linalg.eigvalsh(P)[-1], 0.0)))


class DeckEstimator:
    def __init__(self, cfg: EstimatorConfig) -> None:
        self.cfg = cfg
        c = cfg
        self._q = np.diag([c.q_position, c.q_position, c.q_position, c.q_speed, c.q_heading, c.q_turn, c.q_accel,
                           c.q_heave])
        self.vetting = HintVetting(cfg.reinit_after_s)
        self.starts = 0  # tracks started so far (a new one may follow another object)
        self.reset()

    def reset(self) -> None:
        self._clear_track()
        self.vetting.reset()

    def _clear_track(self) -> None:
        self._log: list[tuple[float, np.ndarray, np.ndarray, DeckMeasurement | None]] = []  # posteriors, in time
        self._rejected_since: float | None = None
        self._frame_rejected = False  # a frame (not a hint) was rejected since the last accepted frame
        self.last_nis: float | None = None
        self.accepted = 0
        self.rejected = 0

    @property
    def initialised(self) -> bool:
        return bool(self._log)

    @property
    def last_update_t(self) -> float | None:
        return self._log[-1][0] if self._log else None

    # ---- queries ---------------------------------------------------------------------------

    def predict(self, t: float) -> DeckEstimate | None:
        """The deck at time t (never earlier than the newest fused measurement); None before the first."""
        if not self._log or not _ok(t):
            return None
        t0, x, P, _ = self._log[-1]
        dt = min(max(t - t0, 0.0), _MAX_PREDICT_S)
        x, P = self._propagate(x, P, dt)
        return DeckEstimate(t=t0 + dt, position_ned=(float(x[N]), float(x[E]), float(x[D])), speed_m_s=float(x[V]),
                            heading_rad=float(x[PSI]), turn_rate_rad_s=float(x[W]), accel_m_s2=float(x[A]),
                            vertical_speed_m_s=float(x[VD]), covariance=P, age_s=dt)

    # ---- measurements ----------------------------------------------------------------------

    def update(self, m: DeckMeasurement) -> bool:
        """Fuse m at its own time; False if it was rejected (gate, too late, nothing usable)."""
        if not isinstance(m, DeckMeasurement) or not _ok(m.t) or not _rows(m):
            return False
        if m.source != "hint" and m.position_ned is not None and self.vetting.near_decoy(m.position_ned):
            return False
        self.vetting.note(m)
        if not self._log:
            self._start(m)
            return True
        newest = self._log[-1][0]
        if m.t - newest > _RESTART_GAP_S and m.position_ned is not None:  # not seen for long: a new acquisition
            self._restart(m)
            return self.initialised
        if m.t >= newest:
            ok = self._fuse_after(len(self._log) - 1, m)
        elif m.t < newest - self.cfg.max_lag_s:
            return False
        else:
            ok = self._fuse_late(m)
        self._count(ok, m)
        return ok

    def _count(self, ok: bool, m: DeckMeasurement) -> None:
        hint = m.source == "hint"
        if hint:
            x = self._log[-1][1] if self._log else None
            if self.vetting.hints_disown(ok, m, None if x is None else (x[N], x[E], x[V])):
                self.rejected += 1
                self._restart(m)
                return
        if ok:
            self.accepted += 1
            if not (hint and self._frame_rejected):
                self._rejected_since, self._frame_rejected = None, False
            return
        self.rejected += 1
        self._rejected_since = m.t if self._rejected_since is None else self._rejected_since
        self._frame_rejected = self._frame_rejected or not hint
        if (m.position_ned is not None and m.t - self._rejected_since >= self.cfg.reinit_after_s
                and self.vetting.agrees(m)):
            self._restart(m)  # the track, not the world, was wrong: start again here

    def _restart(self, m: DeckMeasurement) -> None:
        """A new track from m; the newest hint and the known decoys are kept."""
        self._clear_track()
        self.vetting.restarted()
        self._start(m)

    def disown(self) -> None:
        """The track is not the deck (a decoy): end it and drop frames at its place for the rest of the flight."""
        if self._log:
            x = self._log[-1][1]
            self.vetting.decoys.append((float(x[N]), float(x[E])))
        self._clear_track()
        self.vetting.restarted()

    def _start(self, m: DeckMeasurement) -> None:
        c = self.cfg
        self.starts += 1
        x = np.zeros(_DIM)
        P = np.diag([c.init_position_var] * 3 + [c.init_speed_sigma_m_s ** 2, math.pi ** 2, c.init_turn_sigma_rad_s ** 2,
                                                 c.init_accel_sigma_m_s2 ** 2, 0.25])
        # start at what the first measurement says, as uncertain as it is (a 3 m GNSS hint is not a 1 m prior)
        got = {kind: (val, sig) for val, kind, sig in _rows(m)}
        for k, kind in ((N, "n"), (E, "e"), (D, "d")):
            if kind in got:
                x[k], P[k, k] = got[kind][0], max(P[k, k], got[kind][1] ** 2)
        if "vn" in got and "ve" in got and math.hypot(got["vn"][0], got["ve"][0]) > 0.3:
            x[V], x[PSI] = math.hypot(got["vn"][0], got["ve"][0]), math.atan2(got["ve"][0], got["vn"][0])
        x, P = _clamped(x, P, c)
        self._log = [(m.t, x, P, None)]
        if not self._fuse_after(0, m, gate=False):
            self._clear_track()  # the track only: the decoys found stay known

    def _fuse_after(self, i: int, m: DeckMeasurement, gate: bool = True) -> bool:
        t0, x, P, _ = self._log[i]
        x, P = self._propagate(x, P, m.t - t0)
        res = self._correct(x, P, m, gate)
        if res is None:
            return False
        x, P = res
        self._log.insert(i + 1, (m.t, x, P, m))
        self._trim()
        return True

    def _fuse_late(self, m: DeckMeasurement) -> bool:
        """Roll back to the posterior before m.t, fuse m, then fuse again every later measurement."""
        i = max(k for k, entry in enumerate(self._log) if entry[0] <= m.t) if self._log[0][0] <= m.t else None
        if i is None:
            return False
        later = [entry[3] for entry in self._log[i + 1:] if entry[3] is not None]
        kept = self._log[:i + 1]
        self._log = kept
        ok = self._fuse_after(len(self._log) - 1, m)
        for old in later:  # already accepted once: fused again without the gate
            self._fuse_after(len(self._log) - 1, old, gate=False)
        return ok

    def _trim(self) -> None:
        """Keep the posteriors of the last max_lag_s, and one older (the base a late measurement starts from)."""
        horizon = self._log[-1][0] - self.cfg.max_lag_s
        k = 0
        while k + 1 < len(self._log) and self._log[k + 1][0] <= horizon:
            k += 1
        del self._log[:k]

    # ---- the filter ------------------------------------------------------------------------

    def _propagate(self, x: np.ndarray, P: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        c = self.cfg
        x, P = x.copy(), P.copy()
        dt = min(dt, _MAX_PREDICT_S)
        steps = min(max(1, math.ceil(dt / _MAX_SUBSTEP_S)), _MAX_SUBSTEPS) if dt > 0 else 0
        for _ in range(steps):
            h = dt / steps
            v, psi = x[V], x[PSI]
            cs, sn = math.cos(psi), math.sin(psi)
            F = np.eye(_DIM)
            F[N, V], F[N, PSI] = cs * h, -v * sn * h
            F[E, V], F[E, PSI] = sn * h, v * cs * h
            F[D, VD], F[V, A], F[PSI, W] = h, h, h
            ka, kw, kvd = math.exp(-h / c.accel_tau_s), math.exp(-h / c.turn_tau_s), math.exp(-h / c.heave_tau_s)
            F[A, A], F[W, W], F[VD, VD] = ka, kw, kvd
            x[N] += v * cs * h
            x[E] += v * sn * h
            x[D] += x[VD] * h
            x[V] += x[A] * h
            x[PSI] = _wrap(psi + x[W] * h)
            x[A] *= ka
            x[W] *= kw
            x[VD] *= kvd
            P = F @ P @ F.T + self._q * h
        return _clamped(x, P, c)

    def _correct(self, x: np.ndarray, P: np.ndarray, m: DeckMeasurement, gate: bool):
        rows = _rows(m)
        if m.source == "hint":  # its error wanders: it may not make the track surer of the position than it is itself
            rows = [r for r in rows if not (r[1] in _AXIS and P[_AXIS[r[1]], _AXIS[r[1]]] < r[2] ** 2)]
            if not rows:
                return x, P
        z = np.array([r[0] for r in rows])
        pred = np.array([_h(x, r[1]) for r in rows])
        H = np.array([_jac(x, r[1]) for r in rows])
        Rm = np.diag([r[2] ** 2 for r in rows])
        y = z - pred
        for k, r in enumerate(rows):
            if r[1] == "yaw":
                y[k] = _wrap(y[k])
        S = H @ P @ H.T + Rm
        try:
            Sinv = np.linalg.inv(S)
        except np.linalg.LinAlgError:
            return None
        nis = float(y @ Sinv @ y)
        if not math.isfinite(nis):
            return None
        self.last_nis = nis
        if gate and nis > CHI2_999[min(len(rows), len(CHI2_999)) - 1] * self.cfg.gate_scale:
            return None
        K = P @ H.T @ Sinv
        x = x + K @ y
        x[PSI] = _wrap(x[PSI])
        IKH = np.eye(_DIM) - K @ H
        P = IKH @ P @ IKH.T + K @ Rm @ K.T  # Joseph form: stays symmetric positive semi-definite
        x, P = _clamped(x, P, self.cfg)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(P))):
            return None
        return x, P


def _rows(m: DeckMeasurement) -> list[tuple[float, str, float]]:
    """(value, kind, sigma) for every finite scalar the measurement carries."""
    out: list[tuple[float, str, float]] = []

    def sig(s) -> float | None:
        return min(max(float(s), 1e-4), 1e3) if _ok(s) and s > 0 else None

    try:
        if m.position_ned is not None:
            for k, (val, s) in enumerate(zip(m.position_ned, m.position_sigma_m)):
                if _ok(val) and sig(s) and abs(val) < 1e5:
                    out.append((float(val), "ned"[k], sig(s)))
        if m.yaw is not None and _ok(m.yaw) and sig(m.yaw_sigma_rad):
            out.append((_wrap(float(m.yaw)), "yaw", sig(m.yaw_sigma_rad)))
        if m.velocity_ne is not None and sig(m.velocity_sigma_m_s):
            for k, val in enumerate(m.velocity_ne):
                if _ok(val) and abs(val) < 100.0:
                    out.append((float(val), ("vn", "ve")[k], sig(m.velocity_sigma_m_s)))
    except (TypeError, ValueError):
        return []
    return out


def _h(x: np.ndarray, kind: str) -> float:
    if kind == "n":
        return x[N]
    if kind == "e":
        return x[E]
    if kind == "d":
        return x[D]
    if kind == "yaw":
        return x[PSI]
    if kind == "vn":
        return x[V] * math.cos(x[PSI])
    return x[V] * math.sin(x[PSI])  # "ve"


def _jac(x: np.ndarray, kind: str) -> np.ndarray:
    row = np.zeros(_DIM)
    idx = {"n": N, "e": E, "d": D, "yaw": PSI}
    if kind in idx:
        row[idx[kind]] = 1.0
    elif kind == "vn":
        row[V], row[PSI] = math.cos(x[PSI]), -x[V] * math.sin(x[PSI])
    else:
        row[V], row[PSI] = math.sin(x[PSI]), x[V] * math.cos(x[PSI])
    return row


def _clamped(x: np.ndarray, P: np.ndarray, c: EstimatorConfig) -> tuple[np.ndarray, np.ndarray]:
    if not np.all(np.isfinite(x)):
        x = np.nan_to_num(x, nan=0.0, posinf=0.0, neginf=0.0)
    x = np.clip(x, -_LIMITS, _LIMITS)
    x[PSI] = _wrap(x[PSI])
    P = 0.5 * (P + P.T)
    caps = _caps(c.max_position_var)
    d = P.diagonal()
    if not np.all(np.isfinite(P)) or np.any(d <= 0):
        return x, np.diag(caps)
    if np.any(d > caps):  # shrink rows and columns whose variance passes its cap
        scale = np.sqrt(np.minimum(caps / d, 1.0))
        P = P * np.outer(scale, scale)
    return x, P


_CAPS: dict[float, np.ndarray] = {}


def _caps(max_position_var: float) -> np.ndarray:
    if max_position_var not in _CAPS:
        _CAPS[max_position_var] = np.array([max_position_var] * 3 + [100.0, math.pi ** 2, 4.0, 100.0, 25.0])
    return _CAPS[max_position_var]
