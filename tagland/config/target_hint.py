"""The rover's own position reports (its GNSS over a telemetry link): `target_hint = {...}` in a scenario.

A real mission that lands on a truck or a boat knows roughly where it is: the rover sends its
GNSS fix. Off by default (the paper's vision-only flight). When set, the simulator fills
`Observation.target_hint` (tagland.types.TargetHint) with the rover's true deck position and
velocity plus seeded errors, measured every 1 / `rate_hz` s and delivered `latency_s` later.

The errors: each report's position error is a slowly wandering GNSS error (a first-order
Gauss-Markov process, time constant `error_tau_s`, stationary 1-sigma `sigma_m` per axis) and its
velocity error is white with 1-sigma `sigma_m_s` per axis.
"""

from __future__ import annotations

from pydantic import Field

from tagland.config.base import StrictModel


class TargetHintConfig(StrictModel):
    rate_hz: float = Field(5.0, gt=0.0, le=50.0, description="Reports per second (a GNSS receiver's 1-10 Hz).")
    sigma_m: float = Field(1.5, ge=0.0, le=50.0, description="1-sigma position error per horizontal axis, m (consumer GNSS: 1-3).")
    sigma_m_s: float = Field(0.2, ge=0.0, le=10.0, description="1-sigma velocity error per horizontal axis, m/s.")
    latency_s: float = Field(0.2, ge=0.0, le=5.0, description="From the rover's measurement to the pilot, s (radio link).")
    error_tau_s: float = Field(
        30.0, gt=0.0, le=3600.0, description="Time constant of the wandering position error, s (GNSS errors drift slowly).")
