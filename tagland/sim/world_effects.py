"""What the world does to a flight besides the physics: the vision link and the faults.

The hooks of both simulator paths, in one place (the lockstep runner and `sim --mavlink`, which
publishes each arrived frame that is not lost on its camera stream and drops the setpoints the
served vehicle receives during a link_loss):

    fx = WorldEffects(scenario, frame_period, rover_state_at)
    fx.on_capture(k, t)          # a frame was captured at true time t: its LinkFrame (fate decided)
    fx.step(t, autopilot)        # every physics step: faults on / off; the frames that arrived by t
    fx.latest                    # the newest frame delivered to the pilot (LinkFrame) or None
    fx.pilot_runs                # False during a pilot_stall
    fx.setpoints_reach_autopilot # False during a link_loss
    fx.target_hint(t)            # the rover's newest own position report by t (scenario.target_hint), or None
    fx.row()                     # WorldRow: what telemetry records (tagland.flight.record's frame_* / faults)
    fx.summary()                 # {"faults": [...], "vision_link": {...}[, "target_hint": {...}]}

A frame's `stamp` (arrival) is what the pilot gets as `Observation.capture_time`; the true capture
time and the latency are telemetry only (see tagland.sim.vision_link).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from tagland.sim.faults import FaultSchedule
from tagland.sim.target_hint import TargetHints
from tagland.sim.vision_link import LinkFrame, VisionLink


@dataclass(frozen=True)
class WorldRow:
    """The world's effects at one instant: the newest frame delivered (None before the first) and faults."""

    frame: LinkFrame | None
    frames_lost: int
    faults: tuple[str, ...]


class WorldEffects:
    def __init__(self, sc, frame_period: float, rover_state_at=None):
        self.faults = FaultSchedule(sc.faults)
        self.link = VisionLink(sc, frame_period, self.faults)
        on = sc.target_hint is not None and rover_state_at is not None
        self.hints = TargetHints(sc.target_hint, sc.seed, rover_state_at) if on else None
        self._pending: deque[LinkFrame] = deque()  # captured, not yet arrived (stamps in order)
        self.latest: LinkFrame | None = None
        self.active: tuple[str, ...] = ()

    def on_capture(self, k: int, t: float) -> LinkFrame:
        f = self.link.frame(k, t)
        if f.arrives:
            self._pending.append(f)
        return f

    def step(self, t: float, autopilot) -> list[LinkFrame]:
        if self.faults:
            self.active = self.faults.update(t)
            autopilot.position_glitch_ned = tuple(self.faults.gps_offset_ned(t).tolist())
        arrived = []
        while self._pending and self._pending[0].stamp <= t + 1e-9:
            self.latest = self._pending.popleft()
            arrived.append(self.latest)
        return arrived

    def oldest_content_needed(self) -> int | None:
        """The oldest frame whose image may still be delivered (pending or the newest arrived one)."""
        ks = [f.content for f in self._pending] + ([self.latest.content] if self.latest is not None else [])
        return min(ks) if ks else None

    @property
    def pilot_runs(self) -> bool:
        return "pilot_stall" not in self.active

    @property
    def setpoints_reach_autopilot(self) -> bool:
        return "link_loss" not in self.active

    def target_hint(self, t: float):
        return self.hints.latest(t) if self.hints is not None else None

    def row(self) -> WorldRow:
        return WorldRow(self.latest, self.link.lost, self.active)

    def summary(self) -> dict:
        out = {"faults": self.faults.summary(), "vision_link": self.link.summary()}
        if self.hints is not None:
            out["target_hint"] = self.hints.summary()
        return out
