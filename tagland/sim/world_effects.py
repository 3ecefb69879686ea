"""What the world does to a flight besides the physics: the vision link and the faults.

The lockstep runner's hooks, in one place:

    fx = WorldEffects(scenario, frame_period)
    fx.on_capture(k, t)          # a frame was captured at true time t
    fx.step(t, autopilot)        # every physics step: faults on / off, frames that arrived by t
    fx.latest                    # the newest frame delivered to the pilot (LinkFrame) or None
    fx.pilot_runs                # False during a pilot_stall
    fx.setpoints_reach_autopilot # False during a link_loss
    fx.row()                     # WorldRow: what telemetry records (tagland.flight.record's frame_* / faults)
    fx.summary()                 # {"faults": [...], "vision_link": {...}}

A frame's `stamp` (arrival) is what the pilot gets as `Observation.capture_time`; the true capture
time and the latency are telemetry only (see tagland.sim.vision_link).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from tagland.sim.faults import FaultSchedule
from tagland.sim.vision_link import LinkFrame, VisionLink


@dataclass(frozen=True)
class WorldRow:
    """The world's effects at one instant: the newest frame delivered (None before the first) and faults."""

    frame: LinkFrame | None
    frames_lost: int
    faults: tuple[str, ...]


class WorldEffects:
    def __init__(self, sc, frame_period: float):
        self.faults = FaultSchedule(sc.faults)
        self.link = VisionLink(sc, frame_period, self.faults)
        self._pending: deque[LinkFrame] = deque()  # captured, not yet arrived (stamps in order)
        self.latest: LinkFrame | None = None
        self.active: tuple[str, ...] = ()

    def on_capture(self, k: int, t: float) -> None:
        f = self.link.frame(k, t)
        if f.arrives:
            self._pending.append(f)

    def step(self, t: float, autopilot) -> None:
        if self.faults:
            self.active = self.faults.update(t)
            autopilot.position_glitch_ned = self.faults.gps_offset_ned(t)
        while self._pending and self._pending[0].stamp <= t + 1e-9:
            self.latest = self._pending.popleft()

    @property
    def pilot_runs(self) -> bool:
        return "pilot_stall" not in self.active

    @property
    def setpoints_reach_autopilot(self) -> bool:
        return "link_loss" not in self.active

    def row(self) -> WorldRow:
        return WorldRow(self.latest, self.link.lost, self.active)

    def summary(self) -> dict:
        return {"faults": self.faults.summary(), "vision_link": self.link.summary()}
