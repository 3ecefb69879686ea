"""On the deck (TOUCHDOWN): a yaw setpoint that turns with the deck instead of twisting the skids.

A rover on a circle turns at speed / radius under the landed vehicle; an autopilot holding the
tracking yaw twists the skids against the deck's friction, and once they slip the vehicle slides
(above the land detector's 1.5 m/s it rides the deck armed, rotors turning, until it is judged at
rest). Following the measured yaw (world NED, rad), advanced by its measured rate over `lead_s`,
asks for no twist. Pure; the rate is from successive measurements, bounded.

Given the deck's turn rate (the deck law's estimate), the setpoint turns at that rate from the yaw
held at contact instead: differencing the vehicle's own yaw and leading it is positive feedback
(lead x the autopilot's yaw gain, 0.4 s x 2.8/s > 1), which spun a bouncing vehicle off the deck.
"""

from __future__ import annotations

import math

_MAX_RATE = 3.0  # rad/s
_MAX_GAP_S = 0.5


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class YawFollower:
    def __init__(self, lead_s: float) -> None:
        self.lead = lead_s
        self.reset()

    def reset(self) -> None:
        self._last: tuple[float, float] | None = None
        self._anchor: tuple[float, float] | None = None  # (t, yaw) at contact, with a known deck turn rate
        self.rate = 0.0

    def setpoint(self, t: float, yaw: float, deck_rate: float | None = None) -> float:
        known = deck_rate is not None and math.isfinite(deck_rate)
        if known or self._anchor is not None:  # once anchored, a deck gone from view keeps turning at its last rate
            if self._anchor is None:
                self._anchor = (t, yaw)
            if known:
                self.rate = min(max(deck_rate, -_MAX_RATE), _MAX_RATE)
            return _wrap(self._anchor[1] + self.rate * (t - self._anchor[0] + self.lead))
        last, self._last = self._last, (t, yaw)
        if last is not None and 1e-3 < t - last[0] <= _MAX_GAP_S:
            self.rate = min(max(_wrap(yaw - last[1]) / (t - last[0]), -_MAX_RATE), _MAX_RATE)
        elif last is None or t - last[0] > _MAX_GAP_S:
            self.rate = 0.0
        return _wrap(yaw + self.rate * self.lead)
