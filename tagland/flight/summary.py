"""The one flight summary (`summary.json`) of every path: one key per fact, counted one way.

`FlightSummary` lists every key, in the order it is written. A path leaves out (`OMIT`) what it
cannot know: the ground truth (`landed_on_deck`, the touchdown offsets, contacts) exists only in
the simulator's paths, the pilot's facts only where the pilot runs (`sim`, `fly`). So the lockstep
simulator's summary has every key, and no other path's summary has a key the simulator's lacks.

How each shared fact is counted, on every path:
- `first_detection_s`: capture time of the first frame with the board once the pilot has left
  take-off (paper Figure 8: detection starts at altitude);
- `touchdown_time_s`: in the simulator the first gear contact after being airborne (truth); in
  `fly`, where only the vehicle's side is known, the pilot's first step in `touchdown` or `landed`;
- `time_to_land_s`: `touchdown_time_s - first_detection_s`;
- `flight_time_s`: from the first moment the vehicle is armed to touchdown (or to the end);
- `max_tilt_deg`: the largest tilt while airborne (truth in the simulator, the autopilot's
  attitude in `fly`);
- `realtime`: what only a real-time loop has (loop gaps, link events, URLs, the watchdog);
  `None` in the lockstep simulator.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any


class Outcome(str, Enum):
    """How a flight ended (the summary's `outcome`)."""

    LANDED = "landed"
    MISSED = "missed"
    ABORTED = "aborted"
    CRASHED = "crashed"
    TIMEOUT = "timeout"
    INTERRUPTED = "interrupted"  # Ctrl-C / SIGTERM
    WATCHDOG = "watchdog"  # fly: the pilot loop or the camera stalled
    LINK_LOST = "link_lost"  # fly: no heartbeat
    REFUSED = "refused"  # fly: PX4 refused what the flight needs, or left offboard by itself
    CAMERA = "camera"  # fly: the camera stream ended

    def __str__(self) -> str:
        return self.value


class _Omit:
    def __repr__(self) -> str:
        return "OMIT"


OMIT: Any = _Omit()  # this path cannot know this fact: the key is left out


@dataclass
class FlightSummary:
    outcome: Outcome
    outcome_reason: str
    landed_on_deck: bool | None = OMIT  # truth
    touchdown_offset_m: float | None = OMIT  # truth: from the board centre, deck frame
    touchdown_offset_deck_xy_m: list[float] | None = OMIT  # truth: (forward, right)
    touchdown_on_deck: bool | None = OMIT  # truth
    touchdown_vertical_speed_m_s: float | None = OMIT  # truth, positive down
    rest_offset_m: float | None = OMIT  # truth: where it came to rest
    touchdown_time_s: float | None = None
    first_detection_s: float | None = None
    time_to_land_s: float | None = None
    flight_time_s: float | None = None
    max_tilt_deg: float | None = None
    sim_time_s: float | None = OMIT  # the simulator's clock at the end
    seed: int | None = OMIT  # the simulator's seed
    scenario: dict | None = OMIT  # the simulator's scenario
    pilot: dict | None = OMIT  # the pilot's configuration, where the pilot runs
    pilot_transitions: list[dict] | None = OMIT  # where the pilot runs
    latency_estimate_s: float | None = OMIT  # the pilot's camera-latency estimate (deck law), where the pilot runs
    touchdown_guard: list[dict] | None = OMIT  # the touchdown guard's actions {"t", "action", "reason"} (flight/core.py)
    autopilot_events: list[dict] = field(default_factory=list)  # {"t", "event"}: mode changes, commands
    physics_hz: float | None = OMIT
    camera_hz: float | None = OMIT
    pilot_hz: float | None = OMIT
    version: str = ""
    wall_time_s: float | None = None
    real_time_factor: float | None = OMIT
    cpu_time_s: float | None = OMIT
    realtime: dict | None = OMIT  # the real-time paths' own facts (None in the lockstep simulator)
    files: list[str] | None = OMIT  # what the output directory holds (when one is written)
    faults: list[dict] | None = OMIT  # simulator: each scenario fault with fired, fired_s, ended_s
    vision_link: dict | None = OMIT  # simulator: frames delivered / lost / blacked out / frozen, latency stats
    target_hint: dict | None = OMIT  # simulator: the rover's position reports sent (count) and their error model
    decoys: list[dict] | None = OMIT  # simulator: the decoy tags on the ground (id, size_m, north, east)

    def to_dict(self) -> dict:
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if v is not OMIT:
                out[f.name] = v
        return out


KEYS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(FlightSummary))


def transitions_of(status) -> list[dict]:
    """The pilot's transitions as the summary lists them."""
    return [{"t": round(tr.t, 3), "from": _value(tr.source), "to": _value(tr.target), "reason": tr.reason}
            for tr in status.transitions]


def latency_of(status) -> float | None:
    x = getattr(status, "latency_estimate_s", None)
    return round(x, 4) if x is not None else None


def _value(x):
    return x.value if isinstance(x, Enum) else x


def write_summary(directory: Path, summary: dict) -> None:
    """summary.json, with `files` listing the directory (summary.json included)."""
    summary["files"] = sorted(p.name for p in directory.iterdir() if p.name != "summary.json") + ["summary.json"]
    (directory / "summary.json").write_text(json.dumps(summary, indent=2, default=str) + "\n")
