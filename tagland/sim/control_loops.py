"""The simulated autopilot's inner loops, below its modes (sim/flight_controller.py runs them):

- `VelocityLoop`: mc_pos_control's velocity PI -> specific force -> thrust vector, tilt-limited
  (MPC_TILTMAX_AIR), -> attitude setpoint about the yaw setpoint and collective thrust;
- `AttitudeRateLoop`: mc_att_control's P on the rotation error, rate-limited, then mc_rate_control's
  PI in physical units, -> body torque;
- `Allocation`: least-squares inverse of the rotor effectiveness matrix, desaturated as PX4's
  control_allocator does with MC_AIRMODE 0 (its default), -> motor commands 0..1.

The velocity loop (83 Hz) is plain floats, on 3-vectors, where numpy's per-call cost was most of
the controller's time; the attitude and rate loops and the allocation (250 Hz, every physics step)
are compiled (sim/kernels.py; `rate_step` runs both in one call). Rotations are 9-tuples,
row-major. Frames: world NED, body FRD; a rotation maps body FRD to world NED.
"""

from __future__ import annotations

import math

import numpy as np

from tagland.sim import kernels

R9 = tuple  # a 3x3 rotation as 9 floats, row-major


class VelocityLoop:
    """Velocity PI (integrator clamped to +-5 m/s^2) -> attitude setpoint and collective thrust."""

    def __init__(self, c, px4, params, thrust_model) -> None:
        self.c, self.px4, self.p, self.thrust_model = c, px4, params, thrust_model
        self.integ = [0.0, 0.0, 0.0]

    def reset(self) -> None:
        self.integ = [0.0, 0.0, 0.0]

    def step(self, v_sp: tuple[float, float, float], vel, yaw_sp: float, hold_xy: bool, dt: float) -> tuple[R9, float]:
        """v_sp, vel: world NED m/s; hold_xy (landed or on the ground): no horizontal correction."""
        c = self.c
        vn, ve, vd = v_sp
        vxy = math.hypot(vn, ve)
        if vxy > c.xy_vel_max:
            vn, ve = vn * (c.xy_vel_max / vxy), ve * (c.xy_vel_max / vxy)
        wn, we, wd = vel
        en, ee, ed = vn - wn, ve - we, vd - wd
        if hold_xy:
            en = ee = 0.0
        i0, i1, i2 = self.integ
        i0 = min(5.0, max(-5.0, i0 + c.xy_vel_i * en * dt))  # dt: the velocity loop's period
        i1 = min(5.0, max(-5.0, i1 + c.xy_vel_i * ee * dt))
        i2 = min(5.0, max(-5.0, i2 + c.z_vel_i * ed * dt))
        self.integ = [i0, i1, i2]
        g = self.p.gravity
        # specific force wanted, NED
        fn, fe, fd = c.xy_vel_p * en + i0, c.xy_vel_p * ee + i1, c.z_vel_p * ed + i2 - g
        up = -fd
        if up < 0.1 * g:
            fd = -0.1 * g
            up = 0.1 * g
        horiz = math.hypot(fn, fe)
        tmax = math.tan(math.radians(c.tilt_max_deg))
        if horiz > up * tmax:
            fn, fe = fn * (up * tmax / horiz), fe * (up * tmax / horiz)
        # Thrust along body -z: body z points opposite the wanted force.
        f = math.sqrt(fn * fn + fe * fe + fd * fd)
        zn, ze, zd = -fn / f, -fe / f, -fd / f
        cy, sy = math.cos(yaw_sp), math.sin(yaw_sp)
        yn, ye, yd = -zd * sy, zd * cy, zn * sy - ze * cy  # z_b x (cos yaw, sin yaw, 0)
        ny = math.sqrt(yn * yn + ye * ye + yd * yd)
        yn, ye, yd = yn / ny, ye / ny, yd / ny
        xn, xe, xd = ye * zd - yd * ze, yd * zn - yn * zd, yn * ze - ye * zn  # y_b x z_b
        collective = self.thrust_model.setpoint(f * self.p.mass_kg)
        return (xn, yn, zn, xe, ye, ze, xd, yd, zd), min(1.0, max(self.px4["MPC_THR_MIN"], collective))


class AttitudeRateLoop:
    """Attitude P on the rotation error, then rate PI; the torque includes the gyroscopic term."""

    def __init__(self, c, inertia_frd: np.ndarray, dt: float) -> None:
        self.c, self.dt = c, dt
        self.J = np.array(inertia_frd, dtype=float)
        self.rate_max = [math.radians(v) for v in c.rate_max_deg]
        # kernels.rate_torque's gains: att_p, rate_p, rate_i, rate_max (rad/s), the integrator's limit, dt
        self.gains = np.array([*c.att_p, *c.rate_p, *c.rate_i, *self.rate_max, c.rate_i_lim, dt], dtype=float)
        self.integ = np.zeros(3)  # the rate integrator (rad/s^2), updated in place by the kernel

    def reset(self) -> None:
        self.integ[:] = 0.0

    def torque(self, R_sp: R9, R: R9, omega, landed: bool) -> tuple[float, float, float]:
        """Body torque (FRD, N m) steering the attitude R towards R_sp; omega: body rates FRD, rad/s."""
        return kernels.rate_torque(R_sp, R, tuple(omega), landed, self.integ, self.gains, self.J)


class Allocation:
    """[collective force, tx, ty, tz] (FRD) -> six motor commands 0..1, through the motor law w = sqrt(f / kf).

    Saturation is handled as PX4's ControlAllocationSequentialDesaturation::mixAirmodeDisabled
    (MC_AIRMODE 0, PX4's default), on rotor forces in [0, max_rotor_thrust]: roll and pitch are mixed
    with the collective; the collective may only be reduced to unsaturate (never raised); then the
    roll and then the pitch demand are scaled back until the rotors fit; yaw is added last, with 15 %
    headroom above the maximum, and the collective is reduced again if needed. So at zero thrust (on
    the ground, or cut at touchdown) a torque demand spins no rotor up: it is scaled to what fits,
    about nothing. (Shifting the collective up to make room for torque, as this did before, is
    PX4's airmode, which it leaves off: the vehicle then pushed itself about on its skids.)
    PX4 skips rotors whose share of an axis is below 0.2 of its normalised mix; here below 0.2 of
    that column's largest share.
    """

    def __init__(self, params, rotor_frd: np.ndarray) -> None:
        dirs = np.array(params.rotor_dir, dtype=float)
        A = np.vstack([np.ones(6), -rotor_frd[:, 1], rotor_frd[:, 0], dirs * params.moment_constant])
        self.matrix = np.linalg.pinv(A)  # 6x4: [F, tx, ty, tz] -> rotor thrusts
        self.effectiveness = A  # 4x6: rotor thrusts -> [F, tx, ty, tz]
        self.cols = np.ascontiguousarray(self.matrix.T)  # 4x6: the columns F, tx, ty, tz
        self.weak = np.array([0.2 * max(abs(v) for v in col) for col in self.cols.tolist()])
        self.p = params
        self.f_max = params.max_rotor_thrust

    def rotor_forces(self, total_force: float, tx: float, ty: float, tz: float) -> list[float]:
        """Rotor thrusts (N, each in [0, max_rotor_thrust]) for the demand, desaturated as PX4 does."""
        return kernels.rotor_forces(total_force, tx, ty, tz, self.cols, self.weak, self.f_max).tolist()

    def motor_commands(self, total_force: float, tx: float, ty: float, tz: float) -> list[float]:
        """Motor commands 0..1 of `rotor_forces`."""
        f = kernels.rotor_forces(total_force, tx, ty, tz, self.cols, self.weak, self.f_max)
        return kernels.motor_commands(f, self.p.motor_constant, self.p.idle_rot_velocity, self.p.max_rot_velocity).tolist()


def rate_step(loop: AttitudeRateLoop, allocation: Allocation, R_sp: R9, R: R9, omega, landed: bool,
              total_force: float) -> np.ndarray:
    """One rate-loop step: `loop.torque`, then `allocation.motor_commands` of it (six, 0..1), in one compiled call."""
    p = allocation.p
    return kernels.rate_loop_and_mix(R_sp, R, tuple(omega), landed, loop.integ, loop.gains, loop.J, total_force,
                                     allocation.cols, allocation.weak, allocation.f_max, p.motor_constant,
                                     p.idle_rot_velocity, p.max_rot_velocity)
