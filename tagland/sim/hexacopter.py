"""The simulated hexacopter: every physical parameter, each with its source.

Source: PX4's own Gazebo model of the Typhoon H480,
`models/typhoon_h480/typhoon_h480.sdf.jinja` in `PX4/PX4-SITL_gazebo-classic` (commit 46aef29),
and the force laws of its motor plugin `src/gazebo_motor_model.cpp` in the same repository:

- thrust   f = motorConstant * w^2 * clamp(1 - |v_parallel| / 25, 0, 1)   (w in rad/s)
- yaw      tau_z(rotor frame, z up) = -turningDirection * f * momentConstant  (ccw = +1, cw = -1)
- rotor drag   F = -|w| * rotorDragCoefficient * v_perpendicular   (air-relative, at the rotor)
- rolling moment  M = -|w| * rollingMomentCoefficient * v_perpendicular
- motor lag: first-order filter of w towards its reference, timeConstantUp / timeConstantDown
- command map (gazebo_mavlink_interface): w_ref = u * input_scaling(1500) + zero_position_armed(100)

The SDF's links are rigidly merged into one body here (the legs are retractable and the gimbal
moves in the SDF; both hold still in this scenario). The SDF also includes `model://sonar` and
`model://gps`, whose few grams are not in this file and are left out.

Geometry is given as in the SDF (base_link frame, FLU: x forward, y left, z up, metres).
`tagland.sim.world` converts to world NED / body FRD at its boundary.

Frame drag: the SDF has none (`<velocity_decay/>` empty); we add a small quadratic parasitic drag
on the body with CdA from its collision box (0.67 m x 0.15 m side face, Cd 1.0), so that the
drag is not zero at high speed. At 2 m/s it is 0.25 N against ~7 N of rotor drag.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tagland.frames import yaw_matrix

# (name, mass kg, CoM position FLU m, diagonal inertia kg m^2) from the SDF <inertial> blocks.
SDF_LINKS: tuple[tuple[str, float, tuple[float, float, float], tuple[float, float, float]], ...] = (
    ("base_link", 2.02, (0.001005, 0.0, -0.0090035), (0.011, 0.015, 0.021)),
    ("cgo3_mount_link", 0.1, (-0.041, 0.0, -0.162), (0.001, 0.001, 0.001)),
    ("cgo3_vertical_arm_link", 0.1, (-0.041, 0.0, -0.162), (0.001, 0.001, 0.001)),
    ("cgo3_horizontal_arm_link", 0.1, (-0.041, 0.0, -0.081), (0.001, 0.001, 0.001)),
    ("cgo3_camera_link", 0.1, (-0.041, 0.0, -0.162), (0.001, 0.001, 0.001)),
    ("left_leg", 0.1, (0.0, -0.14314, -0.207252), (0.001, 0.001, 0.001)),
    ("right_leg", 0.1, (0.0, 0.14314, -0.207252), (0.001, 0.001, 0.001)),
    ("imu_link", 0.015, (0.0, 0.0, 0.0), (1e-05, 1e-05, 1e-05)),
)

# Rotors: (SDF link, position FLU m, yaw of the link rad, turningDirection: ccw +1 / cw -1).
SDF_ROTORS: tuple[tuple[str, tuple[float, float, float], float, int], ...] = (
    ("rotor_0", (-0.209396, 0.122762, 0.082219), 2.09439510239, -1),
    ("rotor_1", (0.211396, -0.119762, 0.082219), -2.09439510239, +1),
    ("rotor_2", (-0.209396, -0.122762, 0.082219), 2.09439510239, +1),
    ("rotor_3", (0.211396, 0.119762, 0.082219), 0.0, -1),
    ("rotor_4", (-0.00187896, 0.242705, 0.0822169), 0.0, +1),
    ("rotor_5", (-0.00187896, -0.242705, 0.0822169), -2.09439510239, -1),
)
ROTOR_MASS = 0.005  # SDF rotor_* <mass>
ROTOR_INERTIA = (9.75e-07, 0.000273104, 0.000274004)  # SDF rotor_* <inertia>, rotor link frame


def _composite_inertia() -> tuple[float, np.ndarray, np.ndarray]:
    """Total mass, CoM (FLU, base_link frame) and 3x3 inertia about the CoM of all SDF links."""
    parts = [(m, np.array(p), np.diag(i)) for _, m, p, i in SDF_LINKS]
    for _, p, yaw, _ in SDF_ROTORS:
        Rz = yaw_matrix(yaw)
        parts.append((ROTOR_MASS, np.array(p), Rz @ np.diag(ROTOR_INERTIA) @ Rz.T))
    mass = sum(m for m, _, _ in parts)
    com = sum(m * p for m, p, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, p, i_local in parts:
        d = p - com
        inertia += i_local + m * (d @ d * np.eye(3) - np.outer(d, d))  # parallel-axis theorem
    return mass, com, inertia


_MASS, _COM, _INERTIA = _composite_inertia()


@dataclass(frozen=True)
class HexacopterParams:
    """Physical constants of the simulated Typhoon H480 (FLU base_link frame, SI units)."""

    mass_kg: float = _MASS  # 2.665 kg: sum of the SDF links (base 2.02 + gimbal 0.4 + legs 0.2 + ...)
    com_flu: tuple[float, float, float] = tuple(_COM)  # composite centre of mass
    inertia_flu: tuple[tuple[float, ...], ...] = tuple(map(tuple, _INERTIA))  # about the CoM
    rotor_pos_flu: tuple[tuple[float, float, float], ...] = tuple(r[1] for r in SDF_ROTORS)
    rotor_dir: tuple[int, ...] = tuple(r[3] for r in SDF_ROTORS)  # ccw +1, cw -1 (SDF turningDirection)
    motor_constant: float = 8.54858e-06  # N/(rad/s)^2, SDF motorConstant
    moment_constant: float = 0.06  # m, SDF momentConstant (yaw torque per newton of thrust)
    rotor_drag_coefficient: float = 0.000806428  # N s/m per rad/s, SDF rotorDragCoefficient
    rolling_moment_coefficient: float = 1e-06  # SDF rollingMomentCoefficient
    max_rot_velocity: float = 1500.0  # rad/s, SDF maxRotVelocity
    idle_rot_velocity: float = 100.0  # rad/s when armed at zero command, SDF zero_position_armed
    time_constant_up: float = 0.0125  # s, SDF timeConstantUp
    time_constant_down: float = 0.025  # s, SDF timeConstantDown
    thrust_zero_airspeed: float = 25.0  # m/s axial airspeed at which thrust vanishes (motor plugin)
    frame_cda_m2: float = 0.67 * 0.15  # m^2, collision box side face x Cd 1.0 (ours, see docstring)
    air_density: float = 1.225  # kg/m^3, ISA sea level
    # Landing gear: the SDF leg collision cylinders (radius 0.012209, length 0.3 along x).
    skid_y: float = 0.14314
    skid_z: float = -0.207252
    skid_x_center: float = -0.005
    skid_half_length: float = 0.15
    skid_radius: float = 0.012209
    # Leg struts: the SDF's collision_bar cylinders (centre y = -+0.08503, z = -0.121187, tilted by
    # -+0.501318 rad about x, radius 0.00914984, length 0.176893), from the body down to the skids.
    strut_center_y: float = 0.08503
    strut_center_z: float = -0.121187
    strut_roll: float = 0.501318
    strut_radius: float = 0.00914984
    strut_half_length: float = 0.176893 / 2
    body_box_half: tuple[float, float, float] = (0.335, 0.335, 0.075)  # SDF base_link_collision box / 2
    camera_pos_flu: tuple[float, float, float] = (0.0, 0.0, -0.162)  # SDF camera sensor pose
    gravity: float = 9.80665

    @property
    def max_rotor_thrust(self) -> float:
        return self.motor_constant * self.max_rot_velocity**2  # 19.2 N

    @property
    def max_total_thrust(self) -> float:
        return len(self.rotor_pos_flu) * self.max_rotor_thrust  # 115 N

    @property
    def hover_thrust(self) -> float:
        """Normalised thrust u that hovers, with w = 1500 u + 100 on all six rotors: ~0.41."""
        w = (self.mass_kg * self.gravity / (len(self.rotor_pos_flu) * self.motor_constant)) ** 0.5
        return (w - self.idle_rot_velocity) / self.max_rot_velocity

    @property
    def gear_bottom_flu(self) -> float:
        """z of the lowest gear point below the base_link origin (negative, FLU)."""
        return self.skid_z - self.skid_radius


DEFAULT_PARAMS = HexacopterParams()
