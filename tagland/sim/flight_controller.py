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
  shifting collective thrust (roll/pitch first); the collective through PX4's THR_MDL_FAC and the
  Gazebo motor model (sim/thrust_model.py). The model hovers at `hover` (~0.41), where PX4's
  hover-thrust estimator converges; a client reads the parameter MPC_THR_HOVER (0.5).

PX4 parameters are read live from `px4` (sim/px4_params.PX4Params; the MAVLink server serves them).
Modes: takeoff (MPC_TKO_SPEED; done within NAV_MC_ALT_RAD, then hold at the take-off altitude),
hold, position (POSCTL without sticks: hold), offboard attitude, land (PX4's LAND speed profile,
sim/px4_navigator.py), return (home at the current altitude, then land). Offboard loss: PX4's chain
from COM_OBL_RC_ACT (flight/failsafe.py). Arming can be refused (`arm_refusal`). Land detector:
PX4's (sim/land_detector.py), in every mode; auto-disarm COM_DISARM_LAND after landed.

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
from tagland.sim.land_detector import LandDetectorInput, MulticopterLandDetector
from tagland.sim.px4_navigator import Px4ModesMixin, land_speed, takeoff_reached
from tagland.sim.px4_params import FlightControllerParams, PX4Params
from tagland.sim.thrust_model import ThrustModel
from tagland.types import FlightMode, VehicleState

# PX4's loop rates as PX4 SITL runs them on Gazebo Classic, whose worlds step at 250 Hz and whose
# IMU plugin publishes every step: the rate and attitude loops run on each gyro sample (250 Hz),
# position control on each EKF2 output (EKF2_PREDICT_US 10 ms rounded to whole 4 ms IMU samples:
# every 3rd, 83.3 Hz). The physics steps at the same 250 Hz (sim/runner.py PHYSICS_HZ); a faster
# physics rate holds the motor commands between rate-loop updates.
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


class FlightController(Px4ModesMixin):
    """PX4-like autopilot. `update(t, kin)` runs the whole cascade once and returns motor commands."""

    def __init__(self, params: HexacopterParams, fc: FlightControllerParams | None = None, seed: int = 0,
                 dt: float = 1.0 / RATE_HZ, px4: PX4Params | None = None, arm_refusal: str | None = None,
                 position_without_rc: bool = False):
        self.p = params
        self.c = fc or FlightControllerParams()
        self.px4 = px4 or PX4Params()
        self.thrust_model = ThrustModel(params, self.px4)
        self.arm_refusal = arm_refusal  # e.g. "Preflight Fail: ekf2 missing data": arming is refused
        self.position_without_rc = position_without_rc  # offboard loss 0 -> POSCTL (PX4 <= 1.16.0)
        self.failsafe: str | None = None  # the last offboard-loss chain taken, in words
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
        self.land_detector = MulticopterLandDetector(self.px4, self.hover)
        rng = np.random.default_rng([seed, 0xFC])
        b = np.radians(self.c.attitude_bias_std_deg) * rng.normal(size=2)
        self.R_bias = euler_to_R(b[0], b[1], 0.0)
        self._est_rng = rng
        self._est_sigma = np.array([self.c.position_error_std_m] * 3 + [self.c.velocity_error_std_m_s] * 3)
        self._est_err = self._est_sigma * rng.normal(size=6)
        self._est_err_t = 0.0
        self.position_glitch_ned = np.zeros(3)  # a gps_glitch fault (tagland.sim.faults) shifts the estimate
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
        self.ground_contact = False
        self._vz_sp: float | None = None  # the position loop's vertical velocity setpoint (NED)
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
            roll=r, pitch=p, yaw=y, velocity_ned=tuple(k.vel.tolist()),
            altitude_m=float(self.home[2] - k.pos[2]), armed=self.armed, landed=self.landed, mode=self.mode,
            position_ned=tuple(k.pos.tolist()), time_s=self.now,
        )

    def arm(self) -> bool:
        if self.arm_refusal is not None and not self.armed:
            return False  # PX4: preflight check failed (commander answers TEMPORARILY_REJECTED)
        if not self.armed:
            self.armed = True
            if self._est is not None and self.landed:
                self.home = self._est.pos.copy()  # PX4 sets home where it arms
            if self.landed:  # armed on the ground (MAVSDK arms, then takes off): COM_DISARM_PRFLT
                self._landed_at = self.now + self.px4["COM_DISARM_PRFLT"] - self.px4["COM_DISARM_LAND"]
            self._rate_i_f = [0.0, 0.0, 0.0]
            self._vel_int[:] = 0.0
            self._log("armed")
        return True

    def disarm(self, force: bool = False) -> bool:
        # PX4 Commander::disarm: refused unless landed or maybe-landed, or forced (param2 21196)
        if self.armed and not force and not (self.landed or self.land_detector.maybe_landed.state):
            return False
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
        self.land_detector.reset()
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
        if not self.armed or self._target is None or setpoint_overdue(self._target_t, self.now, self.px4["COM_OF_LOSS_T"]):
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
        est = Kinematics(kin.pos + e[:3] + self.position_glitch_ned, kin.vel + e[3:], kin.R @ self.R_bias, kin.omega)
        self._est = est
        if not self.armed:
            self._collective = 0.0
            self._pos_due = 0.0
            return [0.0] * 6
        if offboard_lost(self.mode, self._target_t, t, self.px4["COM_OF_LOSS_T"]):
            self._offboard_lost()
            if not self.armed:
                return [0.0] * 6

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
            if self.landed:  # mc_pos_control idles on the ground (TakeoffHandling: no take-off asked for)
                collective = 0.0
        self._land_detector(est, collective)
        if not self.armed:
            return [0.0] * 6
        if self.ground_contact and self.mode == FlightMode.LAND:
            R_sp = euler_to_R(0.0, 0.0, self._yaw_sp)  # PX4 stops horizontal control on ground contact
        if self.landed:
            collective = 0.0
        self._collective = collective
        self._R_sp = R_sp
        tx, ty, tz = self._attitude_rate_control(est, R_sp)
        return self._allocate(self.thrust_model.force(collective) if collective > 0 else 0.0, tx, ty, tz)

    def _position_control(self, k: Kinematics) -> tuple[np.ndarray, float]:
        # plain floats (83 Hz, 3-vectors: numpy's per-call cost was most of it); NED throughout
        c, dt = self.c, 1.0 / POSITION_HZ
        sn, se, sd = self._pos_sp.tolist()  # this step's setpoint, before a mode change below moves it
        pn, pe, pd = k.pos.tolist()
        if self.mode == FlightMode.TAKEOFF:
            target_z = float(self.home[2]) - self._takeoff_alt
            if takeoff_reached(self.px4, pd - target_z):  # then loiter at the take-off altitude
                self._log("takeoff done")
                self._enter_hold()
                self._pos_sp[2] = target_z
            vn, ve = c.xy_p * (sn - pn), c.xy_p * (se - pe)
            vd = max(-c.takeoff_speed, min(self.px4["MPC_Z_VEL_MAX_DN"], c.z_p * (target_z - pd)))
        elif self.mode == FlightMode.LAND:
            vn, ve, vd = c.xy_p * (sn - pn), c.xy_p * (se - pe), land_speed(self.px4, float(self.home[2]) - pd)
        else:
            if self.mode == FlightMode.RTL and math.hypot(sn - pn, se - pe) < 1.0:
                self.land()  # navigator RTL: over home, land (the climb to RTL_RETURN_ALT is not modelled)
            vn, ve = c.xy_p * (sn - pn), c.xy_p * (se - pe)
            vd = max(-c.z_vel_max_up, min(self.px4["MPC_Z_VEL_MAX_DN"], c.z_p * (sd - pd)))
        self._vz_sp = float(vd)
        vxy = math.hypot(vn, ve)
        if vxy > c.xy_vel_max:
            vn, ve = vn * (c.xy_vel_max / vxy), ve * (c.xy_vel_max / vxy)
        wn, we, wd = k.vel.tolist()
        en, ee, ed = vn - wn, ve - we, vd - wd
        if self.landed or self.ground_contact:
            en = ee = 0.0
        i0, i1, i2 = self._vel_int.tolist()
        i0 = min(5.0, max(-5.0, i0 + c.xy_vel_i * en * dt))  # dt: position-loop period
        i1 = min(5.0, max(-5.0, i1 + c.xy_vel_i * ee * dt))
        i2 = min(5.0, max(-5.0, i2 + c.z_vel_i * ed * dt))
        self._vel_int[:] = (i0, i1, i2)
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
        cy, sy = math.cos(self._yaw_sp), math.sin(self._yaw_sp)
        yn, ye, yd = -zd * sy, zd * cy, zn * sy - ze * cy  # z_b x (cos yaw, sin yaw, 0)
        ny = math.sqrt(yn * yn + ye * ye + yd * yd)
        yn, ye, yd = yn / ny, ye / ny, yd / ny
        xn, xe, xd = ye * zd - yd * ze, yd * zn - yn * zd, yn * ze - ye * zn  # y_b x z_b
        R_sp = np.array([[xn, yn, zn], [xe, ye, ze], [xd, yd, zd]])
        collective = self.thrust_model.setpoint(f * self.p.mass_kg)
        return R_sp, min(1.0, max(self.px4["MPC_THR_MIN"], collective))

    @property
    def hover(self) -> float:
        return self.thrust_model.hover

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
        if self.now - self._takeoff_t < 2.0 or self.mode == FlightMode.TAKEOFF:
            self.ground_contact = False  # spooling up and climbing out: PX4's takeoff state machine
            self.land_detector.reset()
            return
        climb = self.mode != FlightMode.OFFBOARD  # offboard attitude: no climb-rate control
        ld = self.land_detector
        ld.hover = self.hover
        landed = ld.update(LandDetectorInput(self.dt, self.armed, climb, self._vz_sp if climb else None,
                                             collective, tuple(k.vel.tolist()), tuple(k.omega.tolist())))
        self.ground_contact = ld.ground_contact.state
        if landed and not self.landed:
            self.landed = True
            self._landed_at = self.now
            self._log("landed")
        elif not landed and self.landed and self.armed:
            self.landed = False
        # commander: auto-disarm COM_DISARM_LAND after landing
        if self.landed and self.armed and self.now - self._landed_at >= self.px4["COM_DISARM_LAND"]:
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
