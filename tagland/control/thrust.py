"""Vertical speed -> normalised thrust, for an autopilot that takes attitude + thrust only.

thrust = (hover + kp * (vz - vz_des)) / (cos(roll) cos(pitch)), clamped to [flight floor, max], with vz
the measured downward speed (world NED +z, m/s) and vz_des the commanded one. The loop runs only in
flight, so its floor is PX4's MPC_THR_MIN (ThrustConfig.flight_floor), not the touchdown thrust. The
acceleration it asks may be bounded (ThrustConfig.max_accel_down/up_m_s2, PX4's MPC_ACC_DOWN/UP_MAX):
hover + kp * err then stays within [hover x sqrt(1 - a_down / g), hover x (1 + a_up / g)], which keeps the
rotors' torque at any tilt. The lower bound takes the thrust to grow with the square of the setpoint (a
rotor pushes with its speed squared and an ESC sets the speed, PX4's THR_MDL_FAC 0): the linear bound
hover x (1 - a / g) let a setpoint meant for 3 m/s^2 drop the simulated airframe at ~5 m/s^2, and held
through a 1 s link loss that reached the deck from 3.6 m (faults). For any THR_MDL_FAC the square law
is the cautious reading: it never allows more than a_down. The hover-thrust estimate starts at the
config's value (like PX4's MPC_THR_HOVER) and adapts slowly: it integrates the speed error (too fast
down -> more hover thrust), bounded, frozen while the
output saturates in the direction that would wind it up, and frozen when the measured speed is not
finite.
Tilt compensation uses the commanded attitude (the one the autopilot is asked to reach).
"""

from __future__ import annotations

import math

from tagland.config.pilot import ThrustConfig
from tagland.control.planar import G

_MAX_DT = 0.2  # longer gaps between steps do not integrate (a paused caller is not an error signal)
_MIN_COS = 0.5  # tilt compensation capped at 2x (60 deg): never divide by ~0


class VerticalSpeedController:
    def __init__(self, cfg: ThrustConfig) -> None:
        self.cfg = cfg
        self.reset()

    def reset(self) -> None:
        self.hover = self.cfg.hover_thrust
        self._last_t: float | None = None

    def thrust(self, vz_des: float, vz_meas: float | None, roll: float, pitch: float, t: float) -> float:
        """Normalised thrust in [flight_floor, max_thrust] for the downward speed `vz_des` (m/s)."""
        c = self.cfg
        dt = 0.0 if self._last_t is None else min(max(t - self._last_t, 0.0), _MAX_DT)
        self._last_t = t
        vz_des = vz_des if math.isfinite(vz_des) else 0.0
        known = vz_meas is not None and math.isfinite(vz_meas)
        err = (max(min(vz_meas, 20.0), -20.0) - vz_des) if known else 0.0  # > 0: sinking too fast
        tilt = math.cos(roll) * math.cos(pitch) if math.isfinite(roll) and math.isfinite(pitch) else 1.0
        tilt = max(tilt, _MIN_COS)
        base = self.hover + c.kp_per_m_s * err  # the vertical acceleration asked, as thrust: (base / hover - 1) g
        a_down = c.max_accel_down_m_s2
        lo = self.hover * math.sqrt(1.0 - min(a_down / G, 1.0)) if a_down is not None else -math.inf
        hi = self.hover * (1.0 + c.max_accel_up_m_s2 / G) if c.max_accel_up_m_s2 is not None else math.inf
        raw = min(max(base, lo), hi) / tilt
        floor = c.flight_floor
        out = min(max(raw, floor), c.max_thrust)
        # the acceleration bounds move with the hover estimate, so they do not freeze it: a bound met is the one sign
        # left that the estimate is wrong (it starts at MPC_THR_HOVER 0.5; the simulated airframe hovers at 0.41, and
        # a frozen 0.5 climbed the vehicle at 2 m/s when asked to descend, wind tuning)
        winding_up = (raw > c.max_thrust and err > 0) or (raw < floor and err < 0)
        if known and not winding_up:
            self.hover = min(max(self.hover + c.ki_per_m * err * dt, c.hover_min), c.hover_max)
        return out
