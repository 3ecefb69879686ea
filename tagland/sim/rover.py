"""The rover's path: where its deck is (world NED) at time t, and how fast it moves.

Paths, at ground speed `speed` (m/s), heading along the direction of travel:

- `circle`: radius R about the centre, driven clockwise seen from above (north -> east), the
  paper's scenario (R = 5 m at 1 m/s). The phase is the angle of the start point, degrees from
  north, measured about the centre.
- `line`: a straight line through the centre heading along the phase direction; the rover starts
  R before the centre and keeps going.
- `figure8`: two tangent circles of radius R that meet at the centre (clockwise then
  counter-clockwise); the phase rotates the whole figure about the centre. The rover starts at
  the far point of the first lobe (2R from the centre, where the vehicle usually starts) and
  crosses the centre after half a lobe.

The deck's yaw rate steps where the figure-8 changes lobes; the deck's joints follow it exactly.
With `max_accel` (m/s^2) the rover starts from rest and speeds up at that rate along the same path
(None: at speed from t = 0, the paper). `random` manoeuvres are in `tagland.sim.rover_random`,
recorded `waypoints` tracks in `tagland.sim.rover_track`; `tagland.sim.rover_paths` picks the
scenario's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RoverState:
    north: float
    east: float
    yaw: float  # heading, rad, NED (0 = north, +pi/2 = east)
    v_north: float
    v_east: float
    yaw_rate: float  # rad/s


@dataclass(frozen=True)
class RoverPath:
    kind: str = "circle"
    speed: float = 1.0
    radius: float = 5.0
    center_north: float = 0.0
    center_east: float = 0.0
    phase_deg: float = 0.0
    max_accel: float | None = None

    def state(self, t: float) -> RoverState:
        """Where the deck is at t: the constant-speed path, re-timed by the speed-up from rest."""
        if self.max_accel is None or self.speed <= 0.0:
            return self._at_speed(t)
        v, a = self.speed, self.max_accel
        t_ramp = v / a
        if t >= t_ramp:
            return self._at_speed(t - 0.5 * t_ramp)  # the ramp covers the distance of t_ramp / 2 at speed
        s = self._at_speed(0.5 * a * t * t / v)
        k = a * t / v  # speed now / cruise speed
        return RoverState(s.north, s.east, s.yaw, k * s.v_north, k * s.v_east, k * s.yaw_rate)

    def _at_speed(self, t: float) -> RoverState:
        v, R = self.speed, self.radius
        ph = math.radians(self.phase_deg)
        if self.kind == "circle":
            return self._arc(v * t, R, v, ph, +1, self.center_north, self.center_east)
        if self.kind == "line":
            s = -R + v * t
            cn, ce = math.cos(ph), math.sin(ph)
            return RoverState(self.center_north + s * cn, self.center_east + s * ce, ph, v * cn, v * ce, 0.0)
        if self.kind == "figure8":
            # Lobe A centred at +R along the phase-perpendicular axis, lobe B at -R; the rover starts
            # at the centre heading along `ph`, each lobe is a full circle of length 2 pi R.
            lobe = 2.0 * math.pi * R
            s = (v * t + 0.5 * lobe) % (2.0 * lobe)  # start at the far point of the first lobe
            first = s < lobe
            s_l = s if first else s - lobe
            side = +1 if first else -1  # +1: turning right (clockwise) about a centre to the right
            right = ph + math.pi / 2.0
            cn = self.center_north + side * R * math.cos(right)
            ce = self.center_east + side * R * math.sin(right)
            # start angle of the centre -> rover vector, about the lobe centre
            a0 = math.atan2(self.center_east - ce, self.center_north - cn)
            return self._arc(s_l, R, v, a0, side, cn, ce)
        raise ValueError(f"unknown rover path {self.kind!r}")

    @staticmethod
    def _arc(s: float, R: float, v: float, a0: float, turn: int, cn: float, ce: float) -> RoverState:
        """s metres along a circle about (cn, ce) from angle a0 (from north), turn +1 clockwise seen from above."""
        w = turn * v / R
        a = a0 + turn * s / R
        n, e = cn + R * math.cos(a), ce + R * math.sin(a)
        vn, ve = -R * w * math.sin(a), R * w * math.cos(a)
        yaw = math.atan2(ve, vn) if v > 0 else a + turn * math.pi / 2.0
        return RoverState(n, e, yaw, vn, ve, w)
