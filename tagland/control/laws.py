"""The one law interface inside the pilot: what a steering law tells the pilot each step.

The pilot owns the clock, the input hygiene, the mission and the vertical-speed loop; a law owns how
the vehicle is steered in the states that steer (track, final, go-around, lost, search) and what it
believes about the target (when it was last seen, whether to commit, go around or decline). The
pilot chooses its law once, from the configuration (`tagland.control.pilot.make_law`):

- `ImageLaw` (tagland.control.image_law): steers on the latest frame's image -- the matrix law
  (presets paper, tagland) or, with `pursuit.enabled`, the pursuit law (preset pursuit);
- `DeckLaw` (tagland.control.deck_law): steers on the deck estimate (preset deck).

Commands: pitch/roll in degrees (body FRD in world NED, positive pitch = nose up), the downward
speed for the vertical loop in m/s (negative = climb), yaw in rad or None (the pilot's yaw rule).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from tagland.control.safety import CleanVehicle
from tagland.types import Observation, Setpoint


@dataclass(frozen=True)
class Steer:
    pitch_deg: float
    roll_deg: float
    rate_m_s: float  # downward speed asked of the vertical loop
    yaw: float | None = None  # None: the pilot's yaw rule (grid.yaw)


@dataclass(frozen=True)
class Verdicts:
    """What the law concludes about the target at one step (None / False: nothing to say)."""

    target_age_s: float | None  # since the capture of the last frame the law accepted
    final_trigger: str | None = None  # commit to the final approach, with the reason
    go_around: str | None = None  # climb and re-approach, with the reason
    resume: str | None = None  # the go-around is over: approach again
    decline: str | None = None  # this deck cannot be landed on safely: abort
    dropped: str | None = None  # the target was dropped (not the deck: a decoy), with the reason


@dataclass(frozen=True)
class LawStatus:
    """For telemetry and the HUD."""

    cell: tuple[int, int] | None = None
    pixel_width: float | None = None
    height_m: float | None = None
    tag_id: int | None = None
    latency_s: float | None = None


class Law(Protocol):
    def reset(self) -> None: ...

    def observe(self, obs: Observation, t: float, veh: CleanVehicle, dets: list | None, size) -> None:
        """Every step: the observation; `dets` are the usable detections of a new frame (None: no new frame)."""

    def verdicts(self, t: float, state, veh: CleanVehicle) -> Verdicts: ...

    def entered(self, state, before, veh: CleanVehicle, t: float) -> None: ...

    def track(self, t: float, veh: CleanVehicle) -> Steer: ...

    def final(self, t: float, veh: CleanVehicle, age: float | None, height_m: float | None) -> Steer: ...

    def go_around(self, t: float, veh: CleanVehicle) -> Steer: ...

    def lost(self, t: float, veh: CleanVehicle) -> Steer | None:
        """None: the pilot's default (level or braking, hold the altitude)."""

    def search(self, t: float, veh: CleanVehicle) -> Steer | None:
        """None: the pilot's default (climb back, then HOLD)."""

    def home(self, t: float, veh: CleanVehicle) -> Setpoint | Steer | None:
        """ABORT with abort_action 'home': the way home (None: not supported, hold)."""

    def contact_height(self) -> tuple[float, float] | None:
        """(height above the deck m, its time) to refresh the contact detector with; None: nothing new."""

    def deck_turn_rate(self, t: float) -> float | None:
        """The deck's turn rate (rad/s, world NED yaw) for the touchdown yaw; None: not known (follow the vehicle's)."""

    def status(self, active: bool) -> LawStatus: ...

