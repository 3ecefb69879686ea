"""A PX4-like flight controller for the simulated hexacopter; implements `tagland.flight.autopilot.Autopilot`.

Structure follows PX4's multicopter stack (mc_pos_control -> mc_att_control -> mc_rate_control
-> control allocation; the loops below the modes are in sim/control_loops.py, the rate loop and
the mixer compiled in sim/kernels.py),
with PX4's default parameters where they carry over:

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
sim/px4_navigator.py), return (climb in place to PX4's return altitude, fly home at it, land).
Offboard loss: PX4's chain from COM_OBL_RC_ACT (flight/failsafe.py). Arming can be refused
(`arm_refusal`). Land detector: PX4's (sim/land_detector.py), in every mode, at its own 50 Hz;
auto-disarm COM_DISARM_LAND after landed.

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
from typing import Sequence

import numpy as np

from tagland.flight.failsafe import offboard_lost, setpoint_overdue
from tagland.frames import euler_of_rows, euler_to_R
from tagland.sim.control_loops import R9, Allocation, AttitudeRateLoop, VelocityLoop, rate_step
from tagland.sim.hexacopter import HexacopterParams
from tagland.sim.kernels import matmul9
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
# PX4's land detector runs on its own 50 Hz schedule (LandDetector.h LAND_DETECTOR_UPDATE_INTERVAL
# 20 ms), not on every gyro sample; its hysteresis times advance 20 ms a run.
LAND_DETECTOR_HZ = 50.0
ESTIMATE_ERROR_PERIOD_S = 0.02


@dataclass
class Kinematics:
    """Vehicle truth handed to the controller each step: world NED, body FRD; plain floats."""

    pos: tuple[float, float, float]
    vel: tuple[float, float, float]
    R: R9  # world NED <- body FRD, 9 floats row-major
    omega: tuple[float, float, float]  # body rates, FRD, rad/s


def _rotation9(roll: float, pitch: float, yaw: float) -> R9:
    return tuple(euler_to_R(roll, pitch, yaw).ravel().tolist())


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
        self.allocation = Allocation(params, self.rotor_frd)
        self.J = np.array(params.inertia_flu) * np.outer(S, S)  # FLU -> FRD
        self.velocity_loop = VelocityLoop(self.c, self.px4, params, self.thrust_model)
        self.attitude_loop = AttitudeRateLoop(self.c, self.J, dt)
        self.land_detector = MulticopterLandDetector(self.px4, self.hover)
        rng = np.random.default_rng([seed, 0xFC])
        b = np.radians(self.c.attitude_bias_std_deg) * rng.normal(size=2)
        self.R_bias = _rotation9(b[0], b[1], 0.0)
        self._est_rng = rng
        self._est_sigma = np.array([self.c.position_error_std_m] * 3 + [self.c.velocity_error_std_m_s] * 3)
        self._est_err_f = (self._est_sigma * rng.normal(size=6)).tolist()  # plain floats: updated at 50 Hz
        self._est_sigma_f = self._est_sigma.tolist()
        self._est_err_t = 0.0
        self.position_glitch_ned = (0.0, 0.0, 0.0)  # a gps_glitch fault (tagland.sim.faults) shifts the estimate
        self.home = np.zeros(3)
        self.now = 0.0
        self.armed = False
        self.mode = FlightMode.HOLD
        self.landed = True
        self._target = None  # offboard attitude target (roll, pitch, yaw, thrust)
        self._target_t = -1e9
        self._pos_sp = np.zeros(3)
        self._rtl_climbing = False  # RTL's first leg (sim/px4_navigator.py)
        self._yaw_sp = 0.0
        self._takeoff_alt = 0.0
        self._collective = 0.0
        self._est: Kinematics | None = None
        self.ground_contact = False
        self._vz_sp: float | None = None  # the position loop's vertical velocity setpoint (NED)
        self._landed_at = None
        self._takeoff_t = -1e9
        self.events: list[tuple[float, str]] = []
        self._target_R = self._target_R_key = None
        self._level_R = self._level_R_key = None
        self._pos_due = 0.0
        self._land_due = 0.0
        self._pos_out = None
        self._pos_mode = None
        self._R_sp: R9 = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
        self.rate_input: tuple[R9, bool, float] | None = None  # the last rate loop's (R_sp, landed, force)

    # ---- Autopilot protocol ----------------------------------------------------------------
    def state(self) -> VehicleState:
        k = self._est
        if k is None:
            return VehicleState(armed=self.armed, landed=self.landed, mode=self.mode, time_s=self.now)
        r, p, y = euler_of_rows(k.R)
        return VehicleState(
            roll=r, pitch=p, yaw=y, velocity_ned=k.vel,
            altitude_m=float(self.home[2] - k.pos[2]), armed=self.armed, landed=self.landed, mode=self.mode,
            position_ned=k.pos, time_s=self.now,
        )

    def arm(self) -> bool:
        if self.arm_refusal is not None and not self.armed:
            return False  # PX4: preflight check failed (commander answers TEMPORARILY_REJECTED)
        if not self.armed:
            self.armed = True
            if self._est is not None and self.landed:
                self.home = np.array(self._est.pos)  # PX4 sets home where it arms
            if self.landed:  # armed on the ground (MAVSDK arms, then takes off): COM_DISARM_PRFLT
                self._landed_at = self.now + self.px4["COM_DISARM_PRFLT"] - self.px4["COM_DISARM_LAND"]
            self.attitude_loop.reset()
            self.velocity_loop.reset()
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
        self._pos_sp = np.array(self._est.pos)
        self._takeoff_alt = float(altitude_m)
        self._yaw_sp = euler_of_rows(self._est.R)[2]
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
        self._pos_sp = np.array(self._est.pos)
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
    def update(self, t: float, kin: Kinematics) -> Sequence[float]:
        """One control step at time t. Returns the six motor commands in 0..1 (0 when disarmed).

        Called at `RATE_HZ` (every `dt`): attitude and rate control run every call, position control
        every `POSITION_EVERY`-th (`POSITION_HZ`), as PX4 runs mc_pos_control on each local-position estimate.
        """
        self.now = t
        if self._estimate_error_due(t):  # EKF error: Gauss-Markov at 50 Hz
            phi = math.exp(-(t - self._est_err_t) / self.c.estimate_error_tau_s)
            c, noise = math.sqrt(1 - phi * phi), self._est_rng.normal(size=6).tolist()
            self._est_err_f = [phi * e + c * s * n for e, s, n in zip(self._est_err_f, self._est_sigma_f, noise)]
            self._est_err_t = t
        est = self._est = self._estimate(kin)
        if not self.armed:
            self._collective = 0.0
            self._pos_due = 0.0
            return [0.0] * 6
        if offboard_lost(self.mode, self._target_t, t, self.px4["COM_OF_LOSS_T"]):
            self._offboard_lost()
            if not self.armed:
                return [0.0] * 6

        if self.mode == FlightMode.OFFBOARD:
            if self._target_R_key != self._target:
                self._target_R, self._target_R_key = _rotation9(*self._target[:3]), self._target
            R_sp, collective = self._target_R, self._target[3]
            self._pos_due = 0.0
        else:
            if self._position_due(t):
                self._pos_out = self._position_control(est)
                self._pos_mode = self.mode
                self._pos_due = t + 1.0 / POSITION_HZ
            R_sp, collective = self._pos_out
            if self.landed:  # mc_pos_control idles on the ground (TakeoffHandling: no take-off asked for)
                collective = 0.0
        if self._land_detector_due(t):
            self._land_due = t + 1.0 / LAND_DETECTOR_HZ
            self._land_detector(est, collective)
            if not self.armed:
                return [0.0] * 6
        if self.ground_contact and self.mode == FlightMode.LAND:
            if self._level_R_key != self._yaw_sp:  # PX4 stops horizontal control on ground contact
                self._level_R, self._level_R_key = _rotation9(0.0, 0.0, self._yaw_sp), self._yaw_sp
            R_sp = self._level_R
        if self.landed:
            collective = 0.0
        self._collective = collective
        self._R_sp = R_sp
        force = self.thrust_model.force(collective) if collective > 0 else 0.0
        self.rate_input = (R_sp, self.landed, force)
        return rate_step(self.attitude_loop, self.allocation, R_sp, est.R, est.omega, self.landed, force)

    # ---- the rate loop alone between the slower loops (sim/world.py runs it compiled, kernels.run_steps) ----
    def holds(self, t: float) -> bool:
        """Whether `update(t, kin)`, called next with nothing else called in between, would only run the rate
        loop on the last update's `rate_input` (R_sp, landed, collective force): armed, no estimate error,
        offboard check, position step or land detector step due at t, and the offboard target unchanged."""
        if not self.armed or self._estimate_error_due(t) or self._land_detector_due(t):
            return False
        if offboard_lost(self.mode, self._target_t, t, self.px4["COM_OF_LOSS_T"]):
            return False
        if self.mode == FlightMode.OFFBOARD:
            return self._target_R_key == self._target
        return not self._position_due(t)

    def resume(self, t: float, kin: Kinematics) -> None:
        """The state `update(t, kin)` leaves when it `holds(t)`, after its rate loop ran elsewhere."""
        self.now = t
        self._est = self._estimate(kin)

    def _estimate(self, kin: Kinematics) -> Kinematics:
        """The EKF's estimate: truth plus the estimate error, the position glitch and the attitude bias."""
        e0, e1, e2, e3, e4, e5 = self._est_err_f
        (pn, pe, pd), (vn, ve, vd), (gn, ge, gd) = kin.pos, kin.vel, self.position_glitch_ned
        return Kinematics((pn + e0 + gn, pe + e1 + ge, pd + e2 + gd), (vn + e3, ve + e4, vd + e5),
                          matmul9(kin.R, self.R_bias), kin.omega)

    def _estimate_error_due(self, t: float) -> bool:
        return t - self._est_err_t >= ESTIMATE_ERROR_PERIOD_S - 1e-9

    def _position_due(self, t: float) -> bool:
        return t >= self._pos_due - 1e-9 or self._pos_out is None or self._pos_mode != self.mode

    def _land_detector_due(self, t: float) -> bool:
        return t >= self._land_due - 1e-9

    def _position_control(self, k: Kinematics) -> tuple[R9, float]:
        """mc_pos_control: this mode's velocity setpoint (NED) from the position setpoint, then the velocity loop."""
        c = self.c
        sn, se, sd = self._pos_sp.tolist()  # this step's setpoint, before a mode change below moves it
        pn, pe, pd = k.pos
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
            if self.mode == FlightMode.RTL:
                self._rtl_advance(pn, pe, pd)  # navigator RTL: the climb, then home, then land
            vn, ve = c.xy_p * (sn - pn), c.xy_p * (se - pe)
            vd = max(-c.z_vel_max_up, min(self.px4["MPC_Z_VEL_MAX_DN"], c.z_p * (sd - pd)))
        self._vz_sp = float(vd)
        return self.velocity_loop.step((vn, ve, vd), k.vel, self._yaw_sp, self.landed or self.ground_contact,
                                       1.0 / POSITION_HZ)

    @property
    def hover(self) -> float:
        return self.thrust_model.hover

    # ---- land detector ---------------------------------------------------------------------
    def _land_detector(self, k: Kinematics, collective: float) -> None:
        if self.now - self._takeoff_t < 2.0 or self.mode == FlightMode.TAKEOFF:
            self.ground_contact = False  # spooling up and climbing out: PX4's takeoff state machine
            self.land_detector.reset()
            return
        climb = self.mode != FlightMode.OFFBOARD  # offboard attitude: no climb-rate control
        ld = self.land_detector
        ld.hover = self.hover
        landed = ld.update(LandDetectorInput(1.0 / LAND_DETECTOR_HZ, self.armed, climb, self._vz_sp if climb else None,
                                             collective, k.vel, k.omega))
        self.ground_contact = ld.ground_contact.state
        if landed and not self.landed:
            self.landed = True
            self._landed_at = self.now
            self._log("landed")
        elif not landed and self.landed and self.armed:
            self.landed = False
        # commander: auto-disarm COM_DISARM_LAND after landing
        if self.landed and self.armed and self.now - self._landed_at >= self.px4["COM_DISARM_LAND"] - 1e-9:
            self.disarm()

    # ---- helpers ---------------------------------------------------------------------------
    def _enter_hold(self) -> None:
        self._set_mode(FlightMode.HOLD)
        if self._est is not None:
            self._pos_sp = np.array(self._est.pos)
            self._yaw_sp = euler_of_rows(self._est.R)[2]

    def _set_mode(self, mode: FlightMode) -> None:
        if mode != self.mode:
            self._log(f"mode {self.mode.value} -> {mode.value}")
            self.mode = mode

    def _log(self, what: str) -> None:
        self.events.append((round(self.now, 4), what))

    @property
    def attitude_setpoint(self) -> tuple[float, float, float]:
        """The attitude the controller is steering to (roll, pitch, yaw, rad)."""
        return euler_of_rows(self._R_sp)

    @property
    def collective(self) -> float:
        return self._collective
