"""The camera's latency, estimated online: the lag that makes the deck's track in the world smoothest.

A frame stamped on arrival was captured L seconds earlier. Put into the world with the vehicle's
state at stamp - L', the board lands where the deck was plus the vehicle's displacement between
stamp - L' and stamp - L: zero for the right lag, v_vehicle (L - L') for a wrong one. The deck
moves smoothly; the vehicle, while it tracks, accelerates and turns, so a wrong lag imprints the
vehicle's manoeuvres on the deck's track. For every candidate lag on a grid (0 .. latency_max_s)
each new frame adds the residual of a quadratic fit (per horizontal axis, world NED) to the deck
positions of the last `latency_window_s`, weighted by the measurement variance; the costs forget
with `latency_memory_s`, and the estimate is the minimum of the cost curve, refined by a parabola
through its neighbours. Frames: the board's position in camera OpenCV axes, the vehicle's in world
NED; no clock of its own (stamps are the caller's).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from tagland.config.deck import EstimatorConfig

_MIN_FRAMES = 6  # in a window, for a quadratic fit to leave residuals worth comparing
_MIN_WINDOWS = 15  # windows before the estimate replaces the prior
_MIN_SPAN_S = 0.6


class LatencyEstimator:
    def __init__(self, cfg: EstimatorConfig) -> None:
        self.cfg = cfg
        n = int(round(cfg.latency_max_s / cfg.latency_step_s)) + 1
        self.lags = np.arange(n) * cfg.latency_step_s
        self.reset()

    def reset(self) -> None:
        self._frames: deque = deque()  # (stamp, board centre in camera axes (3,), height)
        self.cost = np.zeros(len(self.lags))
        self.windows = 0
        self._t: float | None = None

    @property
    def estimate_s(self) -> float | None:
        """The estimated latency, or None until enough frames have been compared."""
        if self.windows < _MIN_WINDOWS:
            return None
        k = int(np.argmin(self.cost))
        if 0 < k < len(self.lags) - 1:
            a, b, c = self.cost[k - 1], self.cost[k], self.cost[k + 1]
            den = a - 2.0 * b + c
            shift = 0.5 * (a - c) / den if den > 0 else 0.0
            return float(self.lags[k] + min(max(shift, -0.5), 0.5) * self.cfg.latency_step_s)
        return float(self.lags[k])

    def add(self, stamp: float, board_t_cam, track_arrays) -> None:
        """One frame: its stamp, the board centre in camera axes, and the vehicle track as arrays.

        track_arrays: (t (M,), position NED (M, 3), roll, pitch, yaw (M,)), time-ordered, or None.
        """
        try:
            p = np.asarray(board_t_cam, dtype=float).reshape(3)
            stamp = float(stamp)
        except (TypeError, ValueError):
            return
        if not (math.isfinite(stamp) and np.all(np.isfinite(p)) and p[2] > 0.0) or track_arrays is None:
            return
        if self._frames and stamp <= self._frames[-1][0]:
            return
        self._frames.append((stamp, p, float(p[2])))
        w = self.cfg.latency_window_s
        while self._frames and self._frames[0][0] < stamp - w:
            self._frames.popleft()
        if len(self._frames) < _MIN_FRAMES or stamp - self._frames[0][0] < _MIN_SPAN_S:
            return
        tt, pos, roll, pitch, yaw = track_arrays
        stamps = np.array([f[0] for f in self._frames])
        if tt[0] > stamps[0] - self.lags[-1] or tt[-1] < stamps[-1] - 0.15:
            return  # the vehicle's history does not cover every candidate lag
        resid = self._residuals(stamps, np.array([f[1] for f in self._frames]), tt, pos, roll, pitch, yaw)
        if resid is None:
            return
        h = float(np.mean([f[2] for f in self._frames]))
        var = (self.cfg.position_sigma_m + self.cfg.position_sigma_per_m * h) ** 2
        forget = math.exp(-(stamp - self._t) / self.cfg.latency_memory_s) if self._t is not None else 1.0
        self.cost = self.cost * forget + resid / var
        self._t = stamp
        self.windows += 1

    def _residuals(self, stamps, cam, tt, pos, roll, pitch, yaw) -> np.ndarray | None:
        """Quadratic-fit residual of the deck's NE track for every candidate lag (shape: lags)."""
        times = stamps[None, :] - self.lags[:, None]  # (L, F): capture times for each candidate
        flat = times.ravel()
        n = np.interp(flat, tt, pos[:, 0])
        e = np.interp(flat, tt, pos[:, 1])
        yw = np.interp(flat, tt, np.unwrap(yaw))
        r = np.interp(flat, tt, roll)
        pt = np.interp(flat, tt, pitch)
        cy, sy, cr, sr, cp, sp = np.cos(yw), np.sin(yw), np.cos(r), np.sin(r), np.cos(pt), np.sin(pt)
        oz = self.cfg.camera_offset_frd_m[2]  # the mount's down offset turned by the attitude (x, y offsets ~0)
        ox, oy = self.cfg.camera_offset_frd_m[0], self.cfg.camera_offset_frd_m[1]
        cam_n = n + ox * cy * cp + oy * (cy * sp * sr - sy * cr) + oz * (cy * sp * cr + sy * sr)
        cam_e = e + ox * sy * cp + oy * (sy * sp * sr + cy * cr) + oz * (sy * sp * cr - cy * sr)
        cx = np.tile(cam[:, 0], len(self.lags))  # camera x = right, camera y = backward
        cyc = np.tile(cam[:, 1], len(self.lags))
        fwd, right = -cyc, cx
        pn = (cam_n + fwd * cy - right * sy).reshape(times.shape)
        pe = (cam_e + fwd * sy + right * cy).reshape(times.shape)
        s = stamps - stamps.mean()
        X = np.stack([np.ones_like(s), s, s * s], axis=1)
        try:
            hat = X @ np.linalg.pinv(X)
        except np.linalg.LinAlgError:
            return None
        M = np.eye(len(s)) - hat
        res = (pn @ M.T) ** 2 + (pe @ M.T) ** 2
        out = res.sum(axis=1)
        return out if np.all(np.isfinite(out)) else None
