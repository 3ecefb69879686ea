"""Where a lost deck is chased (tagland.control.deck_law): its prediction, bounded by what the estimate was sure of.

A fault can leave the deck estimate with a speed no frame ever showed: a GNSS glitch moves every
frame's deck, and a track restarted after it starts from a 3 m/s speed prior. On a `faults` tuning
trial the prediction ran at 2.9 m/s for a 1 m/s deck, and the vehicle chased it 45 m away and
searched there. So the chase
- leads the last fix (the estimate at the newest fresh frame, world NE) along the prediction by at
  most the speed the estimate was last sure of (speed sigma within `chase_speed_sigma_m_s`) times the
  time since, and moves the target at most that fast (never sure: it waits over the last fix);
- ends once the prediction's 2-sigma position error passes the camera footprint's half width at the
  search altitude (flying there no longer puts the deck in view); the search square then starts at
  the chase's last target, where the deck most likely is, not where the vehicle happens to be.
Pure: the estimate and the time are all it uses.
"""

from __future__ import annotations

import math

import numpy as np

from tagland.control.deck_estimator import DeckEstimate

_V = 3  # the speed's index in the estimator's state


class DeckChase:
    def __init__(self, speed_sigma_m_s: float) -> None:
        self.speed_sigma_m_s = speed_sigma_m_s
        self.reset()

    def reset(self) -> None:
        self._fix: tuple[float, np.ndarray] | None = None  # (t, deck NE) at the newest fresh frame
        self.sure_speed_m_s: float | None = None
        self.last_target: np.ndarray | None = None

    def note(self, est: DeckEstimate, fresh: bool, t: float) -> None:
        """Every step: a fresh estimate is the last fix; its speed counts once its sigma is small."""
        if not fresh:
            return
        self._fix = (t, np.array(est.position_ned[:2], dtype=float))
        if math.sqrt(max(float(est.covariance[_V, _V]), 0.0)) <= self.speed_sigma_m_s:
            self.sure_speed_m_s = abs(est.speed_m_s)

    def target(self, est: DeckEstimate, t: float, reach_m: float):
        """(target NE, its velocity NE) to fly to, or None when the prediction is too unsure to be worth it."""
        if self._fix is None or not 2.0 * est.position_sigma_m <= reach_m:
            return None
        t0, fix = self._fix
        speed = self.sure_speed_m_s or 0.0
        lead = np.array(est.position_ned[:2], dtype=float) - fix
        bound, n = speed * max(t - t0, 0.0), float(np.linalg.norm(lead))
        if n > bound:
            lead *= bound / n
        vel = np.array(est.velocity_ne, dtype=float)
        s = float(np.linalg.norm(vel))
        if s > speed:
            vel *= speed / s
        self.last_target = fix + lead
        return self.last_target.copy(), (float(vel[0]), float(vel[1]))
