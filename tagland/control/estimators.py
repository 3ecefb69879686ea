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
_TICK_SLACK_S = 1e-6  # s: a duration counted in ticks is met when float rounding leaves it a hair short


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


class DeckContact:
    """Height above the tag between sightings, and 'are we on the deck?' for track-to-touchdown.

    The height is the last vision estimate minus the measured descent since its capture (the
    deck moves horizontally only). Contact: in the final approach, after the vehicle has really
    been descending (>= half the commanded rate), it descends slower than `touchdown_speed_fraction`
    of the commanded rate for `touchdown_confirm_s` while the dead-reckoned height is below
    `touchdown_height_m` -- something is holding it up.
    """

    def __init__(self, height_limit_m: float, speed_fraction: float, confirm_s: float) -> None:
        self.limit, self.fraction, self.confirm = height_limit_m, speed_fraction, confirm_s
        self.reset()

    def reset(self) -> None:
        self.height_m: float | None = None
        self._t: float | None = None
        self._slow_since: float | None = None
        self._descending = False

    def observe(self, height_m: float, capture_t: float) -> None:
        self.height_m, self._t = height_m, capture_t

    def update(self, t: float, vz: float | None, rate: float, active: bool) -> str | None:
        """Advance to t; return a reason string when contact is detected (only if `active`)."""
        if self.height_m is not None and self._t is not None:
            dt = min(max(t - self._t, 0.0), 0.5)
            self.height_m -= (vz if vz is not None else rate) * dt
        self._t = t
        if not active or vz is None or rate <= 0.0:
            self._slow_since, self._descending = None, self._descending and active
            return None
        if vz >= 0.5 * rate:
            self._descending = True
        if vz >= self.fraction * rate:
            self._slow_since = None
            return None
        self._slow_since = t if self._slow_since is None else self._slow_since
        low = self.height_m is not None and self.height_m < self.limit
        # the pilot's ticks are 0.1 s apart in floats: 19.7 - 19.6 < 0.1 made a one-tick confirmation take two,
        # and the law pushed on with 20-40 % thrust for another 0.1 s with the skids on the deck (wind, tuning)
        if self._descending and low and t - self._slow_since >= self.confirm - _TICK_SLACK_S:
            return (f"descending {vz:.2f} m/s < {self.fraction:g} x {rate:g} m/s for {self.confirm:g} s "
                    f"at {self.height_m:.2f} m")
        return None


class OffsetIntegral:
    """Integral of the aim point's offset from the image centre, metres x seconds (camera x right, y down).

    Following a deck that moves needs a steady tilt (against drag); a proportional law gets it
    only from a steady offset. Integrating the offset supplies that tilt instead. Clamped so that
    `gain x integral` stays within `limit_deg` (anti-windup); restarted for every new acquisition.
    """

    def __init__(self, gain_deg_per_m_s: float, limit_deg: float) -> None:
        self.gain, self.limit = gain_deg_per_m_s, limit_deg
        self.reset()

    def reset(self) -> None:
        self.value = (0.0, 0.0)
        self._t: float | None = None

    def update(self, t: float, x_m: float, y_m: float, max_dt: float) -> tuple[float, float]:
        """Accumulate up to t; returns the (roll, pitch) contribution in degrees."""
        if self.gain > 0.0 and math.isfinite(x_m) and math.isfinite(y_m):
            dt = 0.0 if self._t is None else min(max(t - self._t, 0.0), max_dt)
            cap = self.limit / self.gain
            self.value = (min(max(self.value[0] + x_m * dt, -cap), cap), min(max(self.value[1] + y_m * dt, -cap), cap))
        self._t = t
        return self.contribution

    def pause(self) -> None:
        """No accumulation across the gap that follows (target missing, not tracking)."""
        self._t = None

    @property
    def contribution(self) -> tuple[float, float]:
        return self.gain * self.value[0], self.gain * self.value[1]
