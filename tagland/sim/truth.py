"""Truth: the simulator's ground truth at one instant (world NED, body FRD), what SimWorld.truth() returns.

What is, not what the autopilot believes (tagland.types.VehicleState): the judge (tagland.sim.outcome) and the
telemetry's truth columns read it, and only the simulator's paths have it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from tagland.frames import ned_to_heading
from tagland.sim.deck_motion import DeckAttitude
from tagland.sim.rover import RoverState


@dataclass(frozen=True)
class Truth:
    t: float
    pos_ned: np.ndarray  # vehicle base_link origin
    vel_ned: np.ndarray
    R_ned_frd: np.ndarray
    euler: tuple[float, float, float]  # roll, pitch, yaw, rad
    omega_frd: np.ndarray
    rover: RoverState
    deck_down: float  # NED down of the board's top centre (negative: above ground; heave included)
    gear_on_deck: bool
    gear_on_ground: bool
    body_contact: bool  # the body box (not the gear) touches something
    motor_w: np.ndarray  # rotor speeds, rad/s
    wind_ned: np.ndarray
    deck: DeckAttitude  # heave (up), roll and pitch of the deck on the rover
    # NED down velocity at the start of the last physics step: on the step that makes first contact
    # it is the approach speed (MuJoCo's solver has absorbed the impact by the step's end, by an amount
    # that depends on the step size), so the touchdown speed is judged on it.
    approach_vel_down: float = 0.0
    diverged: str | None = None  # set when the physics went NaN/inf (SimWorld.diverged)

    @property
    def tilt_deg(self) -> float:
        return math.degrees(math.acos(max(-1.0, min(1.0, self.R_ned_frd[2, 2]))))

    @property
    def height_above_deck(self) -> float:
        return self.deck_down - self.pos_ned[2]

    def offset_in_deck_frame(self) -> tuple[float, float]:
        """Vehicle position relative to the board centre, in the deck frame (x forward, y right), m."""
        return self._deck_offset

    @functools.cached_property
    def _deck_offset(self) -> tuple[float, float]:  # read by two telemetry columns and the judge
        n, e = self.pos_ned[:2].tolist()
        return ned_to_heading(n - self.rover.north, e - self.rover.east, self.rover.yaw)
