"""The simulator's source of rover position reports (`scenario.target_hint`, tagland.config.target_hint).

    hints = TargetHints(sc.target_hint, seed, rover_state_at)   # rover_state_at(t) -> RoverState (truth)
    hints.latest(t)   # the newest TargetHint delivered by time t, or None

Report j is measured at t_j = j / rate_hz from the rover's true deck state (world NED) plus seeded
errors and arrives at t_j + latency_s; its `time_s` is t_j (the rover stamps its fix), on the
simulator's clock, which is the vehicle's (`VehicleState.time_s`). The position error is a
first-order Gauss-Markov process per axis (stationary std sigma_m, time constant error_tau_s);
the velocity error is white (sigma_m_s). Reports are drawn in order, one per period, so a seed
gives the same reports whatever asks for them and when.
"""

from __future__ import annotations

import math

import numpy as np

from tagland.types import TargetHint


class TargetHints:
    def __init__(self, cfg, seed: int, rover_state_at):
        self.cfg, self._state_at = cfg, rover_state_at
        self._rng = np.random.default_rng([seed, 7])
        self._period = 1.0 / cfg.rate_hz
        self._next = 0  # index of the next report to measure
        self._err = self._rng.standard_normal(2) * cfg.sigma_m  # start in the stationary distribution
        self._latest: TargetHint | None = None
        self.sent = 0

    def latest(self, t: float) -> TargetHint | None:
        """The newest report that has arrived by t (measures the ones due, in order)."""
        cfg = self.cfg
        while self._next * self._period + cfg.latency_s <= t + 1e-9:
            self._latest = self._measure(self._next * self._period)
            self._next += 1
        return self._latest

    def _measure(self, tj: float) -> TargetHint:
        cfg = self.cfg
        if self._next > 0:  # Gauss-Markov step over one period, std kept at sigma_m
            a = math.exp(-self._period / cfg.error_tau_s)
            self._err = a * self._err + math.sqrt(1.0 - a * a) * cfg.sigma_m * self._rng.standard_normal(2)
        dv = self._rng.standard_normal(2) * cfg.sigma_m_s
        s = self._state_at(tj)
        self.sent += 1
        return TargetHint(
            time_s=tj,
            position_ne=(s.north + float(self._err[0]), s.east + float(self._err[1])),
            velocity_ne=(s.v_north + float(dv[0]), s.v_east + float(dv[1])),
            sigma_m=cfg.sigma_m,
            sigma_m_s=cfg.sigma_m_s,
        )

    def summary(self) -> dict:
        return {"reports": self.sent, **self.cfg.model_dump()}
