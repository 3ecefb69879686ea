"""A PX4-like flight controller for the simulated hexacopter; implements `tagland.flight.autopilot.Autopilot`.

Structure follows PX4's multicopter stack (mc_pos_control -> mc_att_control -> mc_rate_control
-> control allocation), with PX4's default parameters where they carry over:

- position P (MPC_XY_P 0.95, MPC_Z_P 1.0) -> velocity PI (MPC_XY_VEL_P_ACC 1.8, MPC_XY_VEL_I_ACC 0.4,
  MPC_Z_VEL_P_ACC 4.0, MPC_Z_VEL_I_ACC 2.0; the D terms are left at 0) -> acceleration -> thrust
  vector with the hover thrust, tilt limited to MPC_TILTMAX_AIR 45 deg;
- attitude P on the rotation error (MC_ROLL_P = MC_PITCH_P 6.5, MC_YAW_P 2.8), rate limits
  MC_ROLLRATE_MAX = MC_PITCHRATE_MAX 220 deg/s, MC_YAWRATE_MAX 200 deg/s;
- rate PI in physical units (angular acceleration per rate error, times the inertia): PX4's
  MC_*RATE_P/I are normalised by the airframe's control effectiveness, ours are chosen for a
  ~20 rad/s rate loop, which with the attitude P gives the ~0.15 s attitude lag of a PX4 multicopter,
  and an integrator strong enough to hold the attitude against the rotor-drag pitching moment
  (rotors 0.125 m above the CoM: ~0.4 N m per m/s of airspeed);
- control allocation: least-squares inverse of the rotor effectiveness matrix, desaturated by
  shifting collective thrust (roll/pitch first), motor commands linear in thrust
  (PX4's THR_MDL_FAC compensation of the w^2 thrust curve).

Normalised collective thrust (offboard attitude targets, 0..1) means what it means to PX4 SITL
flying this Gazebo model with THR_MDL_FAC = 0: the motor command equals the thrust command and the
motor plugin spins the rotor at w = 1500 u + 100 rad/s, so the collective force is
6 * motorConstant * (1500 u + 100)^2. The model hovers at `params.hover_thrust` (~0.41); PX4's
hover-thrust estimator converges there, so the position modes use it directly.

Modes: takeoff (climb at MPC_TKO_SPEED 1.5 m/s to the altitude, then hold), hold (position),
offboard attitude, land (hold the horizontal position where LAND was commanded, descend at
MPC_LAND_SPEED 0.7 m/s, detect touchdown, disarm after COM_DISARM_LAND 2 s). Offboard loss: if no
target arrives for COM_OF_LOSS_T (1 s), fail safe to `offboard_loss_action` (hold or land).

Land detector after PX4's MulticopterLandDetector: ground contact (no vertical motion, horizontal
speed < LNDMC_XY_VEL_MAX 1.5 m/s, while in LAND or below 60 % of the min..hover thrust range) for
0.35 s, then maybe-landed (below 30 % of that range, rates < LNDMC_ROT_MAX 20 deg/s) for 0.25 s,
then landed after 0.3 s more; disarm COM_DISARM_LAND later. It runs in every mode, as in PX4.

State estimate (PX4's EKF stands in between truth and control): truth plus a constant attitude
bias drawn from the seed (std 0.3 deg on roll and pitch, an IMU-alignment error) and slowly
wandering position and velocity errors (first-order Gauss-Markov, std 0.05 m and 0.05 m/s,
correlation time 2 s, GPS-grade), so that runs with different seeds differ as SITL runs do.
The same estimate is what `state()` reports to the pilot.
Frames: world NED, body FRD.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tagland.flight.failsafe import offboard_lost, setpoint_overdue
from tagland.frames import R_to_euler, cross, euler_to_R
from tagland.sim.hexacopter import HexacopterParams
from tagland.sim.px4_params import FlightControllerParams
from tagland.types import FlightMode, VehicleState

# PX4's loop rates as PX4 SITL runs them on Gazebo Classic, whose worlds step at 250 Hz and whose
# IMU plugin publishes every step: the rate and attitude loops run on each gyro sample (250 Hz),
# position control on each EKF2 output (EKF2_PREDICT_US 10 ms rounded to whole 4 ms IMU samples:
# every 3rd, 83.3 Hz). The physics runs at 500 Hz and holds the motor commands in between.
RATE_HZ = 250.0
POSITION_EVERY = 3
POSITION_HZ = RATE_HZ / POSITION_EVERY
ESTIMATE_ERROR_PERIOD_S = 0.02


@dataclass
class Kinematics:
    """Vehicle truth handed to the controller each step: world NED, body FRD."""

    pos: np.ndarray
    vel: np.ndarray
    R: np.ndarray  # world NED <- body FRD
    omega: np.ndarray  # body rates, FRD, rad/s


class FlightController:
    """PX4-like autopilot. `update(t, kin)` runs the whole cascade once and returns motor commands."""

    def __init__(self, params: HexacopterParams, fc: FlightControllerParams | None = None, seed: int = 0,
                 dt: float = 1.0 / RATE_HZ):
        self.p = params
        self.c = fc or FlightControllerParams()
        self.dt = dt
        # Body-frame FRD rotor geometry relative to the CoM, and the allocation matrix.
        S = np.array([1.0, -1.0, -1.0])
        com = np.array(params.com_flu)
        self.rotor_frd = (np.array(params.rotor_pos_flu) - com) * S
        dirs = np.array(params.rotor_dir, dtype=float)
        A = np.vstack([np.ones(6), -self.rotor_frd[:, 1], self.rotor_frd[:, 0], dirs * params.moment_constant])
        self.alloc = np.linalg.pinv(A)  # 6x4: [F, tx, ty, tz] -> rotor thrusts
        self.J = np.array(params.inertia_flu) * np.outer(S, S)  # FLU -> FRD
        self.f_max = params.max_rotor_thrust
        self.hover = params.hover_thrust
        rng = np.random.default_rng([seed, 0xFC])
        b = np.radians(self.c.attitude_bias_std_deg) * rng.normal(size=2)
        self.R_bias = euler_to_R(b[0], b[1], 0.0)
        self._est_rng = rng
        self._est_sigma = np.array([self.c.position_error_std_m] * 3 + [self.c.velocity_error_std_m_s] * 3)
        self._est_err = self._est_sigma * rng.normal(size=6)
        self._est_err_t = 0.0
        self.home = np.zeros(3)
        self.now = 0.0
        self.armed = False
        self.mode = FlightMode.HOLD
        self.landed = True
        self._target = None  # offboard attitude target (roll, pitch, yaw, thrust)
        self._target_t = -1e9
        self._pos_sp = np.zeros(3)
        self._yaw_sp = 0.0
        self._takeoff_alt = 0.0
        self._vel_int = np.zeros(3)
        self._collective = 0.0
        self._est: Kinematics | None = None
        self._gc_t = self._ml_t = self._ld_t = 0.0  # land detector timers
        self.ground_contact = False
        self._landed_at = None
        self._takeoff_t = -1e9
        self.events: list[tuple[float, str]] = []
        self._alloc_f = self.alloc.tolist()
        self._J_f = self.J.tolist()
        self._rate_max = [math.radians(v) for v in self.c.rate_max_deg]
        self._rate_i_f = [0.0, 0.0, 0.0]
        self._target_R = self._target_R_key = None
        self._pos_due = 0.0
        self._pos_out = None
        self._pos_mode = None
        self._R_sp = np.eye(3)

    # ---- Autopilot protocol ----------------------------------------------------------------
    def state(self) -> VehicleState:
        k = self._est
        if k is None:
            return VehicleState(armed=self.armed, landed=self.landed, mode=self.mode, time_s=self.now)
        r, p, y = R_to_euler(k.R)
        return VehicleState(
            roll=r, pitch=p, yaw=y, velocity_ned=tuple(float(v) for v in k.vel),
            altitude_m=float(self.home[2] - k.pos[2]), armed=self.armed, landed=self.landed, mode=self.mode,
            position_ned=tuple(float(v) for v in k.pos), time_s=self.now,
        )

    def arm(self) -> bool:
        if not self.armed:
            self.armed = True
            if self._est is not None and self.landed:
                self.home = self._est.pos.copy()  # PX4 sets home where it arms
            if self.landed:  # armed on the ground (MAVSDK arms, then takes off): COM_DISARM_PRFLT 10 s
                self._landed_at = self.now + 10.0 - self.c.disarm_after_land
            self._rate_i_f = [0.0, 0.0, 0.0]
            self._vel_int[:] = 0.0
            self._log("armed")
        return True

    def disarm(self) -> bool:
        if self.armed and not self.landed:
            return False  # PX4 refuses to disarm in flight (without force)
        self.armed = False
        self._log("disarmed")
        return True

    def takeoff(self, altitude_m: float) -> bool:
        if self._est is None or not math.isfinite(altitude_m) or altitude_m <= 0.0:
            return False
        self.arm()
        self._set_mode(FlightMode.TAKEOFF)
        self._pos_sp = self._est.pos.copy()
        self._takeoff_alt = float(altitude_m)
        self._yaw_sp = R_to_euler(self._est.R)[2]
        self.landed = False
        self._takeoff_t = self.now
        return True

    def hold(self) -> bool:
        if self._est is None:
            return False
        self._enter_hold()
        return True

    def land(self) -> bool:
        if self._est is None or not self.armed:
            return False
        self._set_mode(FlightMode.LAND)
        self._pos_sp = self._est.pos.copy()
        return True

    def set_attitude_target(self, roll: float, pitch: float, yaw: float, thrust: float, t: float) -> None:
        vals = (roll, pitch, yaw, thrust)
        if not all(math.isfinite(v) for v in vals):
            return  # PX4 ignores non-finite setpoints
        self._target = (roll, pitch, yaw, min(1.0, max(0.0, thrust)))
        self._target_t = t

    def start_offboard(self) -> bool:
        if not self.armed or self._target is None or setpoint_overdue(self._target_t, self.now, self.c.offboard_loss_timeout):
            return False
        self._set_mode(FlightMode.OFFBOARD)
        return True

    # ---- the cascade -----------------------------------------------------------------------
    def update(self, t: float, kin: Kinematics) -> list[float]:
        """One control step at time t. Returns the six motor commands in 0..1 (0 when disarmed).

        Called at `RATE_HZ` (every `dt`): attitude and rate control run every call, position control
        every `POSITION_EVERY`-th (`POSITION_HZ`), as PX4 runs mc_pos_control on each local-position estimate.
        """
        self.now = t
        if t - self._est_err_t >= ESTIMATE_ERROR_PERIOD_S - 1e-9:  # EKF error: Gauss-Markov at 50 Hz
            phi = math.exp(-(t - self._est_err_t) / self.c.estimate_error_tau_s)
            self._est_err = phi * self._est_err + math.sqrt(1 - phi * phi) * self._est_sigma * self._est_rng.normal(size=6)
            self._est_err_t = t
        e = self._est_err
        est = Kinematics(kin.pos + e[:3], kin.vel + e[3:], kin.R @ self.R_bias, kin.omega)
        self._est = est
        if not self.armed:
            self._collective = 0.0
            self._pos_due = 0.0
            return [0.0] * 6
        if offboard_lost(self.mode, self._target_t, t, self.c.offboard_loss_timeout):
            self._log("offboard lost")
            self.land() if self.c.offboard_loss_action == "land" else self._enter_hold()

        if self.mode == FlightMode.OFFBOARD:
            r, p, y, thrust = self._target
            if self._target_R_key != self._target:
                self._target_R, self._target_R_key = euler_to_R(r, p, y), self._target
            R_sp, collective = self._target_R, thrust
            self._pos_due = 0.0
        else:
            if t >= self._pos_due - 1e-9 or self._pos_out is None or self._pos_mode != self.mode:
                self._pos_out = self._position_control(est)
                self._pos_mode = self.mode
                self._pos_due = t + 1.0 / POSITION_HZ
            R_sp, collective = self._pos_out
        self._land_detector(est, collective)
        if self.ground_contact and self.mode == FlightMode.LAND:
            R_sp = euler_to_R(0.0, 0.0, self._yaw_sp)  # PX4 stops horizontal control on ground contact
        if self.landed:
            collective = 0.0
        self._collective = collective
        self._R_sp = R_sp
        tx, ty, tz = self._attitude_rate_control(est, R_sp)
        return self._allocate(self.force_of_thrust(collective) if collective > 0 else 0.0, tx, ty, tz)

    def _position_control(self, k: Kinematics) -> tuple[np.ndarray, float]:
        c, dt = self.c, 1.0 / POSITION_HZ
        sp = self._pos_sp
        if self.mode == FlightMode.TAKEOFF:
            target_z = self.home[2] - self._takeoff_alt
            if abs(k.pos[2] - target_z) < 0.1:
                self._log("takeoff done")
                self._enter_hold()
            v_sp = np.array([c.xy_p * (sp[0] - k.pos[0]), c.xy_p * (sp[1] - k.pos[1]), 0.0])
            v_sp[2] = max(-c.takeoff_speed, min(c.z_vel_max_dn, c.z_p * (target_z - k.pos[2])))
        elif self.mode == FlightMode.LAND:
            v_sp = np.array([c.xy_p * (sp[0] - k.pos[0]), c.xy_p * (sp[1] - k.pos[1]), c.land_speed])
        else:
            v_sp = np.array([c.xy_p * (sp[0] - k.pos[0]), c.xy_p * (sp[1] - k.pos[1]), c.z_p * (sp[2] - k.pos[2])])
            v_sp[2] = max(-c.z_vel_max_up, min(c.z_vel_max_dn, v_sp[2]))
        vxy = math.hypot(v_sp[0], v_sp[1])
        if vxy > c.xy_vel_max:
            v_sp[:2] *= c.xy_vel_max / vxy
        err = v_sp - k.vel
        gains_p = np.array([c.xy_vel_p, c.xy_vel_p, c.z_vel_p])
        gains_i = np.array([c.xy_vel_i, c.xy_vel_i, c.z_vel_i])
        if self.landed or self.ground_contact:
            err = np.array([0.0, 0.0, err[2]])
        self._vel_int = np.clip(self._vel_int + gains_i * err * dt, -5.0, 5.0)  # dt: position-loop period
        acc = gains_p * err + self._vel_int
        g = self.p.gravity
        force = np.array([acc[0], acc[1], acc[2] - g])  # specific force wanted, NED
        up = -force[2]
        if up < 0.1 * g:
            force[2] = -0.1 * g
            up = 0.1 * g
        horiz = math.hypot(force[0], force[1])
        tmax = math.tan(math.radians(c.tilt_max_deg))
        if horiz > up * tmax:
            force[:2] *= up * tmax / horiz
        # Thrust along body -z: body z points opposite the wanted force.
        z_b = -force / np.linalg.norm(force)
        x_c = np.array([math.cos(self._yaw_sp), math.sin(self._yaw_sp), 0.0])
        y_b = cross(z_b, x_c)
        y_b /= np.linalg.norm(y_b)
        x_b = cross(y_b, z_b)
        R_sp = np.column_stack([x_b, y_b, z_b])
        collective = self.thrust_of_force(float(np.linalg.norm(force)) * self.p.mass_kg)
        return R_sp, min(1.0, max(c.thr_min, collective))

    def force_of_thrust(self, u: float) -> float:
        """Collective force, N, of a normalised thrust command (all motors at u)."""
        w = min(u * self.p.max_rot_velocity + self.p.idle_rot_velocity, self.p.max_rot_velocity)
        return 6.0 * self.p.motor_constant * w * w

    def thrust_of_force(self, force: float) -> float:
        w = math.sqrt(max(force, 0.0) / (6.0 * self.p.motor_constant))
        return min(1.0, max(0.0, (w - self.p.idle_rot_velocity) / self.p.max_rot_velocity))

    def _attitude_rate_control(self, k: Kinematics, R_sp: np.ndarray) -> tuple[float, float, float]:
        """Attitude P on the rotation error, then rate PI; returns the body torque (FRD, N m)."""
        c = self.c
        a00, a01, a02, a10, a11, a12, a20, a21, a22 = R_sp.ravel().tolist()
        b00, b01, b02, b10, b11, b12, b20, b21, b22 = k.R.ravel().tolist()
        # M = R_sp^T R; the error is vee(M - M^T) / 2
        m01 = a00 * b01 + a10 * b11 + a20 * b21
        m02 = a00 * b02 + a10 * b12 + a20 * b22
        m10 = a01 * b00 + a11 * b10 + a21 * b20
        m12 = a01 * b02 + a11 * b12 + a21 * b22
        m20 = a02 * b00 + a12 * b10 + a22 * b20
        m21 = a02 * b01 + a12 * b11 + a22 * b21
        e = (0.5 * (m21 - m12), 0.5 * (m02 - m20), 0.5 * (m10 - m01))
        w = k.omega.tolist()
        integ = self._rate_i_f
        alpha = [0.0, 0.0, 0.0]
        for i in range(3):
            lim = self._rate_max[i]
            rs = -c.att_p[i] * e[i]
            rs = lim if rs > lim else (-lim if rs < -lim else rs)
            err = rs - w[i]
            if self.landed:
                integ[i] = 0.0
            else:
                v = integ[i] + c.rate_i[i] * err * self.dt
                integ[i] = c.rate_i_lim if v > c.rate_i_lim else (-c.rate_i_lim if v < -c.rate_i_lim else v)
            alpha[i] = c.rate_p[i] * err + integ[i]
        J = self._J_f
        jw = [J[i][0] * w[0] + J[i][1] * w[1] + J[i][2] * w[2] for i in range(3)]
        ja = [J[i][0] * alpha[0] + J[i][1] * alpha[1] + J[i][2] * alpha[2] for i in range(3)]
        return (ja[0] + w[1] * jw[2] - w[2] * jw[1], ja[1] + w[2] * jw[0] - w[0] * jw[2], ja[2] + w[0] * jw[1] - w[1] * jw[0])

    def _allocate(self, total_force: float, tx: float, ty: float, tz: float) -> list[float]:
        """Rotor forces by the least-squares allocation, desaturated, then motor commands 0..1."""
        f = [a0 * total_force + a1 * tx + a2 * ty + a3 * tz for a0, a1, a2, a3 in self._alloc_f]
        hi, lo, fmax = max(f), min(f), self.f_max
        shift = 0.0
        if hi > fmax:
            shift = -min(hi - fmax, max(0.0, lo))  # give up collective before roll/pitch
        elif lo < 0.0:
            shift = min(-lo, fmax - hi)
        kf, w0, wmax = self.p.motor_constant, self.p.idle_rot_velocity, self.p.max_rot_velocity
        out = []
        for fi in f:
            fi += shift
            fi = 0.0 if fi < 0.0 else (fmax if fi > fmax else fi)
            u = (math.sqrt(fi / kf) - w0) / wmax
            out.append(0.0 if u < 0.0 else (1.0 if u > 1.0 else u))
        return out

    # ---- land detector ---------------------------------------------------------------------
    def _land_detector(self, k: Kinematics, collective: float) -> None:
        c, dt = self.c, self.dt
        if self.now - self._takeoff_t < 2.0 or self.mode == FlightMode.TAKEOFF:
            self.ground_contact = False
            self._gc_t = self._ml_t = self._ld_t = 0.0
            return
        low_thrust = collective <= c.thr_min + 0.6 * (self.hover - c.thr_min)  # PX4, hover estimate known
        minimal_thrust = collective <= c.thr_min + 0.3 * (self.hover - c.thr_min)
        descending = self.mode == FlightMode.LAND or low_thrust
        still = abs(k.vel[2]) < c.land_z_vel_max and math.hypot(k.vel[0], k.vel[1]) < c.land_xy_vel_max
        self._gc_t = self._gc_t + dt if (descending and still) else 0.0
        self.ground_contact = self._gc_t >= 0.35
        wx, wy, wz = k.omega.tolist()
        rot_ok = math.sqrt(wx * wx + wy * wy + wz * wz) < math.radians(c.land_rot_max_deg)
        self._ml_t = self._ml_t + dt if (self.ground_contact and minimal_thrust and rot_ok) else 0.0
        self._ld_t = self._ld_t + dt if self._ml_t >= 0.25 else 0.0
        if not self.landed and self._ld_t >= 0.3:
            self.landed = True
            self._landed_at = self.now
            self._log("landed")
        if self.landed and self.armed and self.now - self._landed_at >= c.disarm_after_land:
            self.disarm()

    # ---- helpers ---------------------------------------------------------------------------
    def _enter_hold(self) -> None:
        self._set_mode(FlightMode.HOLD)
        if self._est is not None:
            self._pos_sp = self._est.pos.copy()
            self._yaw_sp = R_to_euler(self._est.R)[2]

    def _set_mode(self, mode: FlightMode) -> None:
        if mode != self.mode:
            self._log(f"mode {self.mode.value} -> {mode.value}")
            self.mode = mode

    def _log(self, what: str) -> None:
        self.events.append((round(self.now, 4), what))

    @property
    def attitude_setpoint(self) -> tuple[float, float, float]:
        """The attitude the controller is steering to (roll, pitch, yaw, rad)."""
        return R_to_euler(self._R_sp)

    @property
    def collective(self) -> float:
        return self._collective
