"""Thrust setpoint -> collective force on the simulated hexacopter, through PX4's thrust model.

PX4's output stage maps the normalised thrust setpoint T to the motor command x with THR_MDL_FAC
= a: T = a x^2 + (1 - a) x (PX4-Autopilot src/lib/mixer_module/functions/FunctionMotors.hpp,
`updateValues`). The Gazebo motor plugin of the Typhoon H480 spins the rotor at w = 1500 x + 100
rad/s, and each rotor pushes motorConstant * w^2. With a = 0 (SITL's value, PX4's default) x = T.
a is read live from the vehicle's parameters, so a client setting THR_MDL_FAC changes the vehicle.
"""

from __future__ import annotations

import math

from tagland.sim.hexacopter import HexacopterParams
from tagland.sim.px4_params import PX4Params


class ThrustModel:
    def __init__(self, p: HexacopterParams, px4: PX4Params) -> None:
        self.p, self.px4 = p, px4
        self._hover: tuple[float, float] | None = None  # (THR_MDL_FAC, hover) of the last call

    def motor_command(self, u: float) -> float:
        """Motor command x of the thrust setpoint u (the positive root of a x^2 + (1 - a) x = u)."""
        a = self.px4["THR_MDL_FAC"]
        if a <= 0.0 or u <= 0.0:
            return u
        b = 1.0 - a
        return -b / (2 * a) + math.sqrt(b * b / (4 * a * a) + u / a)

    def force(self, u: float) -> float:
        """Collective force, N, of the thrust setpoint u on all six motors."""
        p = self.p
        w = min(self.motor_command(u) * p.max_rot_velocity + p.idle_rot_velocity, p.max_rot_velocity)
        return len(p.rotor_pos_flu) * p.motor_constant * w * w

    def setpoint(self, force: float) -> float:
        """The thrust setpoint (0..1) whose collective force is `force` N."""
        p = self.p
        w = math.sqrt(max(force, 0.0) / (len(p.rotor_pos_flu) * p.motor_constant))
        x = min(1.0, max(0.0, (w - p.idle_rot_velocity) / p.max_rot_velocity))
        a = self.px4["THR_MDL_FAC"]
        return a * x * x + (1.0 - a) * x

    @property
    def hover(self) -> float:
        """The thrust setpoint that hovers (what PX4's hover-thrust estimator converges to)."""
        a = self.px4["THR_MDL_FAC"]  # the only live input: a client may set it
        if self._hover is None or self._hover[0] != a:
            self._hover = (a, self.setpoint(self.p.mass_kg * self.p.gravity))
        return self._hover[1]
