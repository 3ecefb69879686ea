"""Wind in world NED: a steady component plus seeded gusts.

Gusts are a first-order Gauss-Markov process per horizontal axis (a Dryden-like low-pass of
white noise) with standard deviation `gust` m/s and correlation time `tau` s; vertical gusts are
half as strong. Same seed -> same wind. The wind enters the physics through the air-relative
velocity of the rotors (rotor drag, thrust loss) and of the frame (frame drag).
"""

from __future__ import annotations

import math

import numpy as np


class Wind:
    def __init__(self, speed: float = 0.0, from_deg: float = 0.0, gust: float = 0.0, seed: int = 0, tau: float = 2.0):
        # "from" direction: wind blowing from the north moves air towards the south.
        a = math.radians(from_deg)
        self.steady = np.array([-speed * math.cos(a), -speed * math.sin(a), 0.0])
        self.sigma = np.array([gust, gust, 0.5 * gust])
        self.tau = tau
        self.rng = np.random.default_rng([seed, 0x57494E44])
        self.gust = self.rng.normal(0.0, 1.0, 3) * self.sigma if gust > 0 else np.zeros(3)

    def step(self, dt: float) -> np.ndarray:
        """Advance by dt and return the air velocity (NED, m/s)."""
        if self.sigma[0] > 0.0:
            phi = math.exp(-dt / self.tau)
            self.gust = phi * self.gust + math.sqrt(1.0 - phi * phi) * self.sigma * self.rng.normal(0.0, 1.0, 3)
        return self.steady + self.gust
