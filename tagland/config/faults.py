"""Faults injected into a simulated flight: `faults = [{kind, at_s, duration_s, ...}]` in a scenario.

Kinds (each active on [at_s, at_s + duration_s) of simulated time):
- `camera_freeze`: the camera driver delivers the last frame before the fault again and again,
  with fresh stamps (what a hung capture buffer does);
- `camera_blackout`: no frames arrive at all;
- `link_loss`: setpoints do not reach the autopilot, so its offboard-loss failsafe acts
  (COM_OF_LOSS_T later);
- `gps_glitch`: the autopilot's position estimate jumps by `magnitude_m` towards `direction_deg`
  (degrees from north) and jumps back at the end;
- `pilot_stall`: the pilot is not called; the autopilot keeps getting the last setpoint, as MAVSDK
  re-sends it forever.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from tagland.config.base import StrictModel

FaultKind = Literal["camera_freeze", "camera_blackout", "link_loss", "gps_glitch", "pilot_stall"]


class FaultSpec(StrictModel):
    kind: FaultKind = Field(description="What fails (see tagland.config.faults).")
    at_s: float = Field(ge=0.0, le=3600.0, description="When it starts, simulated seconds since the flight began.")
    duration_s: float = Field(gt=0.0, le=3600.0, description="How long it lasts, s.")
    magnitude_m: float | None = Field(None, gt=0.0, le=1000.0, description="gps_glitch only: the jump, m [default 5].")
    direction_deg: float | None = Field(None, ge=-360.0, le=360.0, description="gps_glitch only: the jump's direction, degrees from north [default 0].")

    @model_validator(mode="after")
    def _glitch_keys_only_on_a_glitch(self):
        if self.kind != "gps_glitch" and (self.magnitude_m is not None or self.direction_deg is not None):
            raise ValueError(f"magnitude_m / direction_deg belong to a gps_glitch, not a {self.kind}")
        return self

    @property
    def end_s(self) -> float:
        return self.at_s + self.duration_s

    def active(self, t: float) -> bool:
        return self.at_s <= t < self.end_s


GPS_GLITCH_DEFAULT_M = 5.0
