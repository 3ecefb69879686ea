"""SimWorld: the one steppable simulator (MuJoCo physics, PX4-like autopilot, rover, wind, camera).

Both drivers use it: the lockstep runner (`tagland.sim.runner.simulate`, far faster than real
time) and the real-time MAVLink vehicle (`tagland sim --mavlink`). API:

    world = SimWorld(scenario)          # tagland.config.scenario.ScenarioConfig
    world.autopilot                     # FlightController, a tagland.flight.autopilot.Autopilot
    world.step_physics(n=1)             # n physics steps of world.dt (default 1/250 s, PX4's Gazebo step)
    world.step_physics(n, until_contact=True)  # the same, stopping after a step that ends in contact
    world.advance(t)                    # step until world.time >= t
    world.time                          # simulated seconds since start
    world.truth()                       # Truth: vehicle and rover ground truth (world NED)
    world.camera_pose()                 # (position NED, R_world_from_camera) of the gimbal camera
    world.render_camera(rng=None)       # gray uint8 HxW frame of the onboard camera, now

Every physics step: the rover's deck joints get their velocities from the path; the autopilot
runs its cascade on the vehicle's state and returns motor commands; the motors follow with
first-order lag; the rotor forces (thrust, rotor drag, yaw reaction, rolling moment) and frame
drag, computed from the air-relative velocity (wind included), are applied to the vehicle body;
MuJoCo integrates and resolves the landing-gear contacts.

Frames: world NED and body FRD outside this module; MuJoCo works in NWU / FLU inside it.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from tagland.frames import R_to_euler
from tagland.sim.flight_controller import RATE_HZ, FlightController, Kinematics
from tagland.sim.px4_params import FlightControllerParams
from tagland.sim import kernels, mujoco_native
from tagland.sim.gimbal_camera import camera_pose
from tagland.sim.hexacopter import DEFAULT_PARAMS, HexacopterParams
from tagland.sim.deck_motion import DeckAttitude, deck_motion_from_scenario
from tagland.sim.mjcf import DECK_TOP_M, build_mjcf
from tagland.sim.rover import RoverState
from tagland.sim.rover_paths import path_from_scenario
from tagland.sim.shared_renderer import renderer_for_seed
from tagland.sim.takeoff_clearance import check_takeoff_clearance
from tagland.sim.truth import Truth  # what truth() returns (importers of world's Truth keep working)
from tagland.sim.wind import Wind

_S = np.array([1.0, -1.0, -1.0])  # NWU <-> NED and FLU <-> FRD are both diag(1, -1, -1)
_S6 = np.concatenate([_S, _S])  # a free joint's (linear, angular) velocity


_NO_CONTACT = (False, False, False)


class SimWorld:
    def __init__(self, scenario, params: HexacopterParams = DEFAULT_PARAMS, physics_hz: float = 250.0,
                 fc_params: FlightControllerParams | None = None):
        self.scenario = scenario
        self.p = params
        self.dt = 1.0 / physics_hz
        self.model = mujoco.MjModel.from_xml_string(build_mjcf(params, timestep=self.dt))
        self.data = mujoco.MjData(self.model)
        m = self.model
        # A NaN/inf in the physics must end the trial as `crashed`, not be reset away: MuJoCo's
        # auto-reset would silently put the vehicle back at home on the ground.
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
        self._bad_qacc = self.data.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)]
        self.diverged: str | None = None  # why the physics stopped (then it holds still)
        self._vb = m.body("vehicle").id
        self._vq = m.joint("vehicle").qposadr[0]
        self._vv = m.joint("vehicle").dofadr[0]
        rover_joints = ("rover_x", "rover_y", "rover_yaw", "deck_heave", "deck_pitch", "deck_roll")
        rq, rv = [int(m.joint(n).qposadr[0]) for n in rover_joints], [int(m.joint(n).dofadr[0]) for n in rover_joints]
        if rq != list(range(rq[0], rq[0] + 6)) or rv != list(range(rv[0], rv[0] + 6)):
            raise AssertionError("the rover's six joints must be consecutive in qpos and qvel (mjcf.py's body chain)")
        self._rq_view = self.data.qpos[rq[0] : rq[0] + 6]  # views: MjData's buffers never move
        self._rv_view = self.data.qvel[rv[0] : rv[0] + 6]
        self._gear = {m.geom(n).id for n in ("skid_left", "skid_right", "strut_left", "strut_right")}
        self._box = m.geom("body_box").id
        self._deck = {m.geom("board").id, m.geom("rover_body").id}
        self._ground = m.geom("ground").id
        self.path = path_from_scenario(scenario)
        self.deck_motion = deck_motion_from_scenario(scenario)
        check_takeoff_clearance(self.path, scenario.start_north, scenario.start_east)
        self.wind = Wind(scenario.wind, scenario.wind_direction_deg, scenario.gust, scenario.seed)
        self._wind_ned = self.wind.step(0.0)
        self._gusty = bool(self.wind.sigma[0] > 0.0)  # Wind.step draws gusts only then
        # the autopilot runs its rate loop every `_fc_every` physics steps; the motors hold its commands
        self._fc_every = max(1, round(physics_hz / RATE_HZ))
        self.autopilot = FlightController(params, fc_params, seed=scenario.seed, dt=self._fc_every * self.dt)
        self.time = 0.0
        self._steps = 0
        self.motor_w = np.zeros(6)  # rotor speeds, rad/s
        self._w_ref = np.zeros(6)  # rotor speed references of the last motor commands, rad/s
        self._rotor_flu = np.array(params.rotor_pos_flu) - np.array(params.com_flu)
        self._com_flu = np.array(params.com_flu)
        self._dirs = np.array(params.rotor_dir, dtype=float)
        self._cam_offset_frd = np.array(params.camera_pos_flu) * _S
        self._precompute_arms()
        self._lag_up = 1.0 - math.exp(-self.dt / params.time_constant_up)  # exact first-order step
        self._lag_down = 1.0 - math.exp(-self.dt / params.time_constant_down)
        self._SS = np.outer(_S, _S)
        # start: vehicle at its start position on the ground, rover at its path start
        self.data.qpos[self._vq] = scenario.start_north
        self.data.qpos[self._vq + 1] = -scenario.start_east
        self._rover, self._rover_t = self.path.state(0.0), 0.0
        self._deck_att, self._deck_t = None, None
        self._set_rover(self._rover, snap=True)
        mujoco.mj_forward(self.model, self.data)  # body poses read zero until this has run
        # views into MjData (its buffers never move): the step reads and writes them without indexing
        self._R_view = self.data.xmat[self._vb]
        self._qv_view = self.data.qvel[self._vv : self._vv + 6]
        self._qp_view = self.data.qpos[self._vq : self._vq + 3]
        self._xfrc_view = self.data.xfrc_applied[self._vb]
        # what kernels.run_steps takes besides those: MuJoCo's mj_step and the counters it watches
        self._mj_step = mujoco_native.mj_step_function()
        self._model_addr, self._data_addr = self.model._address, self.data._address
        self._ncon, self._warnings = mujoco_native.ncon_view(self.data), mujoco_native.warning_counts(self.data)
        self._bad_index = int(mujoco.mjtWarning.mjWARN_BADQACC)
        self._lags = np.array([self._lag_up, self._lag_down])
        a = self.autopilot.allocation  # the rate loop's mixer and motor law (control_loops.rate_step's)
        self._rotor_consts = np.array([a.f_max, a.p.motor_constant, a.p.idle_rot_velocity, a.p.max_rot_velocity])
        self._run_out = np.zeros(20)
        self._up_before = 0.0
        self._renderer = None
        self.decoys: tuple = ()  # decoy tags on the ground (tagland.sim.decoys), placed with the renderer
        self._contacts = _NO_CONTACT
        self._update_contacts()
        self.autopilot.update(0.0, self._fc_kinematics())

    # ---- stepping --------------------------------------------------------------------------
    def step_physics(self, n: int = 1, until_contact: bool = False) -> int:
        """n physics steps, or (until_contact) fewer: up to the first that ends with the vehicle `in_contact`.
        Returns how many ran."""
        done = 0
        while done < n and not (until_contact and done and self.in_contact):
            done += self._steps_from_here(n - done)
        return done

    def advance(self, t: float) -> None:
        n = 0
        while (self._steps + n) * self.dt < t - 1e-9:  # the steps until self.time >= t - 1e-9
            n += 1
        self.step_physics(n)

    def _steps_from_here(self, n: int) -> int:
        """Up to n physics steps; returns how many ran. The first is `_step`, the whole autopilot update in
        Python; the ones after it, while the autopilot's rate loop holds its setpoint (FlightController.holds),
        nothing touches and the physics is sound, run compiled in one call (kernels.run_steps), to the same floats."""
        self._step()
        fc, k = self.autopilot, 0
        if n == 1 or self.diverged is not None or self._contacts is not _NO_CONTACT or fc.rate_input is None:
            return 1
        while k < n - 1 and ((self._steps + k) % self._fc_every or fc.holds((self._steps + k) * self.dt)):
            k += 1
        return 1 + (self._run_compiled(k) if k else 0)

    def _run_compiled(self, k: int) -> int:
        steps0, dt, rows = self._steps, self.dt, []
        for j in range(k):
            t = (steps0 + j) * dt
            rows += self._deck_joints(self.path.state(t), self.deck_motion.at(t))
        joints = np.array(rows).reshape(k, 12)
        if self._gusty:
            wind_state = self.wind.rng.bit_generator.state, self.wind.gust
            winds = [self.wind.step(dt) for _ in range(k)]
            wind_rows = np.array(winds)
        else:
            wind_rows = self._wind_ned.reshape(1, 3)
        fc = self.autopilot
        R_sp, landed, force = fc.rate_input
        loop, alloc = fc.attitude_loop, fc.allocation
        out = self._run_out
        done = kernels.run_steps(k, self._mj_step, self._model_addr, self._data_addr, steps0 % self._fc_every,
                                 self._fc_every, self._rq_view, self._rv_view, joints, wind_rows, self._R_view,
                                 self._qv_view, self._qp_view, self._xfrc_view, self._ncon, self._warnings,
                                 self._bad_index, self.motor_w, self._w_ref, self._lags, self._wrench_k, R_sp,
                                 fc.R_bias, landed, force, loop.integ, loop.gains, loop.J, alloc.cols, alloc.weak,
                                 self._rotor_consts, out)
        if self._gusty:
            if done < k:  # the steps not run have drawn their gusts: draw again only the ones that ran
                self.wind.rng.bit_generator.state, self.wind.gust = wind_state
                winds = [self.wind.step(dt) for _ in range(done)]
            self._wind_ned = winds[done - 1]
        last_fc = int(out[18])
        if last_fc >= 0:
            o = out.tolist()
            fc.resume((steps0 + last_fc) * dt, Kinematics(*kernels.ned_state(o[0:3], o[3:9], o[9:18])))
        self._up_before = out[19]
        self._steps += done
        self.time = self._steps * dt
        if self._bad_qacc.number:
            self.diverged = f"the physics diverged at t = {(self._steps - 1) * dt:.3f} s (NaN/inf or huge acceleration)"
        if self.data.ncon:
            self._update_contacts()
        return done

    def _step(self) -> None:
        if self.diverged is not None:  # nothing moves any more: the judge ends the flight
            self._steps += 1
            self.time = self._steps * self.dt
            return
        self._set_rover(self._rover_now())  # the truth read at this time may have computed it already
        if self._steps % self._fc_every == 0:  # the autopilot's rate loop
            self._set_motor_refs(self.autopilot.update(self.time, self._fc_kinematics()))
        self._motors_follow()
        if self._gusty:  # steady wind: the same air velocity every step
            self._wind_ned = self.wind.step(self.dt)
        self._xfrc_view[:] = self._rotor_wrench()
        self._up_before = self._qv_view[2]  # NWU up velocity before the step (Truth.approach_vel_down)
        mujoco.mj_step(self.model, self.data)
        if self._bad_qacc.number:
            self.diverged = f"the physics diverged at t = {self.time:.3f} s (NaN/inf or huge acceleration)"
        self._steps += 1
        self.time = self._steps * self.dt
        if self.data.ncon or self._contacts is not _NO_CONTACT:
            self._update_contacts()

    def _set_motor_refs(self, u) -> None:
        """Reference speeds of the motor commands u (0..1): gazebo_mavlink_interface's w = 1500 u + 100."""
        p = self.p
        kernels.motor_references(np.asarray(u, dtype=float), self.autopilot.armed, p.max_rot_velocity,
                                 p.idle_rot_velocity, self._w_ref)

    def _motors_follow(self) -> None:
        """One physics step of each motor's first-order lag towards its reference (exact for the step)."""
        kernels.motors_follow(self.motor_w, self._w_ref, self._lag_up, self._lag_down)

    def _rotor_wrench(self) -> tuple[float, ...]:
        """Force and torque (world NWU, about the body CoM) of the six rotors and the frame drag (kernels.rotor_wrench)."""
        return kernels.rotor_wrench(self._R_view, self._qv_view, self._wind_ned, np.asarray(self.motor_w, dtype=float),
                                    self._wrench_k)

    @staticmethod
    def _skew(v) -> np.ndarray:
        return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])

    def _precompute_arms(self) -> None:
        # w x r = -[r]x w ; sum_i r_i x F_i = [[r_0]x ... [r_5]x] @ (F_0 ... F_5)
        self._com_cross_neg = -self._skew(self._com_flu)
        self._rotor_cross_neg = np.vstack([-self._skew(r) for r in self._rotor_flu])  # 18x3
        self._rotor_moment_arm = np.hstack([self._skew(r) for r in self._rotor_flu])  # 3x18
        self._frame_drag = 0.5 * self.p.air_density * self.p.frame_cda_m2
        self._com_tuple = tuple(float(v) for v in self._com_flu)
        p = self.p
        self._rotor_laws = (p.motor_constant, p.rotor_drag_coefficient, p.rolling_moment_coefficient,
                            p.thrust_zero_airspeed, p.moment_constant)
        self._rotor_tuples = [(*map(float, r), float(di)) for r, di in zip(self._rotor_flu, self._dirs)]
        self._wrench_k = kernels.wrench_constants(self._com_tuple, self._rotor_laws, self._frame_drag, self._rotor_tuples)

    @staticmethod
    def _deck_joints(s: RoverState, k: DeckAttitude) -> tuple[float, ...]:
        """The deck joints' six targets and six feed-forward velocities, of the rover's path and the deck's
        motion. MuJoCo NWU / FLU: east and yaw flip; heave is up; a +y hinge pitches the bow down."""
        return (s.north, -s.east, -s.yaw, k.heave, -k.pitch, k.roll,
                s.v_north, -s.v_east, -s.yaw_rate, k.heave_rate, -k.pitch_rate, k.roll_rate)

    def _set_rover(self, s: RoverState, snap: bool = False) -> None:
        joints = np.array(self._deck_joints(s, self._deck_now()))
        if snap:
            self._rq_view[:] = self._rq_view + kernels.deck_joint_errors(joints[:6], self._rq_view)
            self._rv_view[:] = joints[6:] + 10.0 * 0.0
            return
        kernels.deck_joint_velocities(joints, self._rq_view, self._rv_view)  # joint-driven deck: every step

    def _update_contacts(self) -> None:
        deck = ground = body = False
        if self.data.ncon:
            for g1, g2 in self.data.contact.geom.tolist():
                other, mine = (g2, g1) if g1 in self._gear or g1 == self._box else (g1, g2)
                if mine == self._box:
                    body = True
                elif mine in self._gear:
                    if other in self._deck:
                        deck = True
                    elif other == self._ground:
                        ground = True
        self._contacts = (deck, ground, body) if deck or ground or body else _NO_CONTACT

    # ---- reading ---------------------------------------------------------------------------
    def _kinematics(self) -> Kinematics:
        v = self._qv_view * _S6
        return Kinematics(pos=self._qp_view * _S, vel=v[:3], R=self._R_view.reshape(3, 3) * self._SS, omega=v[3:])

    def _fc_kinematics(self) -> Kinematics:
        """The same as `_kinematics`, in the plain floats the flight controller takes (no numpy per step)."""
        return Kinematics(*kernels.ned_state(self._qp_view.tolist(), self._qv_view.tolist(), self._R_view.tolist()))

    def truth(self) -> Truth:
        k = self._kinematics()
        return Truth(
            t=self.time, pos_ned=k.pos, vel_ned=k.vel, R_ned_frd=k.R, euler=R_to_euler(k.R), omega_frd=k.omega,
            rover=self._rover_now(), deck_down=-DECK_TOP_M - self._deck_now().heave,
            gear_on_deck=self._contacts[0], gear_on_ground=self._contacts[1], body_contact=self._contacts[2],
            motor_w=np.array(self.motor_w), wind_ned=self._wind_ned.copy(), deck=self._deck_now(),
            diverged=self.diverged, approach_vel_down=-float(self._up_before),
        )

    def _deck_now(self) -> DeckAttitude:
        if self._deck_t != self.time:
            self._deck_att, self._deck_t = self.deck_motion.at(self.time), self.time
        return self._deck_att

    def _rover_now(self) -> RoverState:
        if self._rover_t != self.time:
            self._rover, self._rover_t = self.path.state(self.time), self.time
        return self._rover

    @property
    def in_contact(self) -> bool:
        """Anything of the vehicle touches the ground or the deck (after the last step)."""
        return self.diverged is not None or any(self._contacts)

    def camera_pose(self) -> tuple[np.ndarray, np.ndarray]:
        k = self._kinematics()
        return camera_pose(k.pos, k.R, self._cam_offset_frd)

    def deck_pose(self) -> tuple[float, float, float, float, float, float]:
        """(north, east, down of the board's top centre, yaw, roll, pitch) in world NED, rad."""
        s, k = self._rover_now(), self._deck_now()
        return (s.north, s.east, -DECK_TOP_M - k.heave, s.yaw, k.roll, k.pitch)

    def render_camera(self, rng: np.random.Generator | None = None) -> np.ndarray:
        return self.render_at(*self.camera_pose(), self.deck_pose(), rng=rng)

    def build_renderer(self) -> None:
        """Build (or take from the process's cache) the renderer: sets `camera`, `board`, `decoys`."""
        if self._renderer is None:
            from tagland.sim.decoys import place_decoys

            self._renderer = renderer_for_seed(self.scenario.seed)
            self.camera, self.board = self._renderer.camera, self._renderer.board
            self.decoys = place_decoys(self.scenario, self.path, self.board)

    def render_at(self, cam_pos, R_wc, deck_pose, rng=None, extent: tuple[int, int] | None = None) -> np.ndarray:
        """The frame seen from this pose; extent (x1, y1): only its top-left part (PlanarRenderer.render)."""
        self.build_renderer()
        sc = self.scenario
        return self._renderer.render(cam_pos, R_wc, deck_pose=deck_pose, rng=rng, noise_std=sc.image_noise,
                                     blur_px=sc.image_blur, exposure=sc.exposure, decoys=self.decoys, extent=extent)
