"""Deck motion on top of the rover's path: heave, roll and pitch, as a ship's deck or a truck bed.

Each channel is a seeded sum of `N_WAVES` sinusoids with periods drawn around `deck_period_s`
(x 0.7 .. 1.4) and random phases, scaled so that its peak over the flight (sampled at 20 Hz over
`max_duration`) is exactly the configured amount: `deck_heave_m` (up, m), `deck_roll_deg` (right
side down, about the deck's forward axis), `deck_pitch_deg` (bow up, about its right axis).
Angles are the deck's own (ZYX: yaw from the path, then pitch, then roll, as NED body angles),
pivoting about the centre of the board's top surface, so the board's centre moves only by the heave.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

N_WAVES = 3
PEAK_SAMPLE_HZ = 20.0


@dataclass(frozen=True)
class DeckAttitude:
    heave: float  # m, up
    roll: float  # rad
    pitch: float  # rad
    heave_rate: float
    roll_rate: float
    pitch_rate: float


_LEVEL = DeckAttitude(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # a still deck's (immutable: shared)


class DeckMotion:
    def __init__(self, heave_m: float, roll_deg: float, pitch_deg: float, period_s: float, duration_s: float,
                 seed: int = 0):
        rng = np.random.default_rng([seed, 0x4445434B])
        self.still = heave_m == 0.0 and roll_deg == 0.0 and pitch_deg == 0.0
        self._channels = []
        for peak in (heave_m, math.radians(roll_deg), math.radians(pitch_deg)):
            w = 2.0 * math.pi / (period_s * rng.uniform(0.7, 1.4, N_WAVES))
            ph = rng.uniform(0.0, 2.0 * math.pi, N_WAVES)
            amp = rng.uniform(0.5, 1.0, N_WAVES)
            ts = np.arange(0.0, max(duration_s, period_s) + 1e-9, 1.0 / PEAK_SAMPLE_HZ)
            top = float(np.max(np.abs(np.sin(np.outer(ts, w) + ph) @ amp)))
            amp = amp * (peak / top if top > 0 else 0.0)
            self._channels.append((tuple(w), tuple(ph), tuple(amp)))

    @staticmethod
    def _eval(ch, t: float) -> tuple[float, float]:
        x = dx = 0.0
        for w, ph, a in zip(*ch):
            x += a * math.sin(w * t + ph)
            dx += a * w * math.cos(w * t + ph)
        return x, dx

    def at(self, t: float) -> DeckAttitude:
        if self.still:
            return _LEVEL
        (h, dh), (r, dr), (p, dp) = (self._eval(ch, t) for ch in self._channels)
        return DeckAttitude(h, r, p, dh, dr, dp)


def deck_motion_from_scenario(sc) -> DeckMotion:
    return DeckMotion(sc.deck_heave_m, sc.deck_roll_deg, sc.deck_pitch_deg, sc.deck_period_s, sc.max_duration, sc.seed)
