"""The target's horizontal motion relative to the vehicle, from its image motion (for damping).

Each new frame gives the aim point's offset from the image centre in metres at the target's depth
(offset_px x metres_per_px; camera axes: x right, y down). Differencing successive offsets gives
the relative velocity (target minus vehicle; the gimbal keeps the camera level, so attitude does
not leak in), smoothed by a first-order low-pass. Restarted when the aim source changes (the aim
point jumps) or frames are too far apart.
"""

from __future__ import annotations

import math

_MAX_GAP_S = 0.5


class RelativeVelocity:
    def __init__(self, tau_s: float) -> None:
        self.tau = tau_s
        self.reset()

    def reset(self) -> None:
        self._last: tuple[float, float, float, str] | None = None  # (t, x_m, y_m, source)
        self.velocity: tuple[float, float] | None = None  # (right, down) in the image, m/s

    def update(self, t: float, x_m: float, y_m: float, source: str) -> tuple[float, float] | None:
        if not (math.isfinite(t) and math.isfinite(x_m) and math.isfinite(y_m)):
            return self.velocity
        last = self._last
        self._last = (t, x_m, y_m, source)
        if last is None or last[3] != source or not (1e-4 < t - last[0] <= _MAX_GAP_S):
            self.velocity = None
            return None
        dt = t - last[0]
        v = ((x_m - last[1]) / dt, (y_m - last[2]) / dt)
        if self.velocity is None:
            self.velocity = v
        else:
            a = dt / (self.tau + dt)
            self.velocity = (self.velocity[0] + a * (v[0] - self.velocity[0]),
                             self.velocity[1] + a * (v[1] - self.velocity[1]))
        return self.velocity
