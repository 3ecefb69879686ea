"""The fault schedule of a flight (`scenario.faults`, see `tagland.config.faults`): what is active when,
and which faults fired and when (for the summary; a fault whose start the flight never reached
did not fire). Times are simulated seconds."""

from __future__ import annotations

import math

import numpy as np

from tagland.config.faults import GPS_GLITCH_DEFAULT_M


class FaultSchedule:
    def __init__(self, faults):
        self.faults = list(faults)
        self.fired: list[float | None] = [None] * len(self.faults)
        self.ended: list[float | None] = [None] * len(self.faults)

    def __bool__(self) -> bool:
        return bool(self.faults)

    def kinds_at(self, t: float) -> tuple[str, ...]:
        return tuple(f.kind for f in self.faults if f.active(t))

    def update(self, t: float) -> tuple[str, ...]:
        """Mark what fired / ended by t; the kinds active at t."""
        for i, f in enumerate(self.faults):
            if self.fired[i] is None and f.active(t):
                self.fired[i] = t
            if self.fired[i] is not None and self.ended[i] is None and t >= f.end_s:
                self.ended[i] = t
        return self.kinds_at(t)

    def gps_offset_ned(self, t: float) -> np.ndarray:
        """The jump of the autopilot's position estimate at t (sum of the active gps glitches), NED m."""
        off = np.zeros(3)
        for f in self.faults:
            if f.kind == "gps_glitch" and f.active(t):
                a = math.radians(f.direction_deg or 0.0)
                m = f.magnitude_m if f.magnitude_m is not None else GPS_GLITCH_DEFAULT_M
                off += (m * math.cos(a), m * math.sin(a), 0.0)
        return off

    def summary(self) -> list[dict]:
        out = []
        for f, a, b in zip(self.faults, self.fired, self.ended):
            d = f.model_dump(exclude_none=True)
            d.update(fired=a is not None, fired_s=None if a is None else round(a, 3), ended_s=None if b is None else round(b, 3))
            out.append(d)
        return out
