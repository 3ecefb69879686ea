"""SimWorld: the one steppable simulator (MuJoCo physics, PX4-like autopilot, rover, wind, camera).

Both drivers use it: the lockstep runner (`tagland.sim.runner.simulate`, far faster than real
time) and the real-time MAVLink vehicle (`tagland sim --mavlink`). API:

    world = SimWorld(scenario)          # tagland.config.scenario.ScenarioConfig
    world.autopilot                     # FlightController, a tagland.vehicles.autopilot.Autopilot
    world.step_physics(n=1)             # n physics steps of world.dt (default 1/500 s)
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
from dataclasses import dataclass

import mujoco
import numpy as np

from tagland.sim.flight_controller import FlightController, FlightControllerParams, Kinematics
from tagland.sim.gimbal_camera import camera_pose
from tagland.sim.hexacopter import DEFAULT_PARAMS, HexacopterParams
from tagland.sim.mjcf import DECK_TOP_M, build_mjcf
from tagland.sim.rover import RoverState, path_from_scenario
from tagland.sim.wind import Wind

_S = np.array([1.0, -1.0, -1.0])  # NWU <-> NED and FLU <-> FRD are both diag(1, -1, -1)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (..., 3) arrays; np.cross is ~10x slower on tiny inputs."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


@dataclass(frozen=True)
class Truth:
    t: float
    pos_ned: np.ndarray  # vehicle base_link origin
    vel_ned: np.ndarray
    R_ned_frd: np.ndarray
    euler: tuple[float, float, float]  # roll, pitch, yaw, rad
    omega_frd: np.ndarray
    rover: RoverState
    deck_down: float  # NED down of the deck's top surface (negative: above ground)
    gear_on_deck: bool
    gear_on_ground: bool
    body_contact: bool  # the body box (not the gear) touches something
    motor_w: np.ndarray  # rotor speeds, rad/s
    wind_ned: np.ndarray

    @property
    def tilt_deg(self) -> float:
        return math.degrees(math.acos(max(-1.0, min(1.0, self.R_ned_frd[2, 2]))))

    @property
    def height_above_deck(self) -> float:
        return self.deck_down - self.pos_ned[2]

    def offset_in_deck_frame(self) -> tuple[float, float]:
        """Vehicle position relative to the board centre, in the deck frame (x forward, y right), m."""
        dn, de = self.pos_ned[0] - self.rover.north, self.pos_ned[1] - self.rover.east
        c, s = math.cos(self.rover.yaw), math.sin(self.rover.yaw)
        return (c * dn + s * de, -s * dn + c * de)


class SimWorld:
    def __init__(self, scenario, params: HexacopterParams = DEFAULT_PARAMS, physics_hz: float = 500.0,
                 fc_params: FlightControllerParams | None = None):
        self.scenario = scenario
        self.p = params
        self.dt = 1.0 / physics_hz
        self.model = mujoco.MjModel.from_xml_string(build_mjcf(params, timestep=self.dt))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._vb = m.body("vehicle").id
        self._vq = m.joint("vehicle").qposadr[0]
        self._vv = m.joint("vehicle").dofadr[0]
        self._rq = [m.joint(n).qposadr[0] for n in ("rover_x", "rover_y", "rover_yaw")]
        self._rv = [m.joint(n).dofadr[0] for n in ("rover_x", "rover_y", "rover_yaw")]
        self._gear = {m.geom("skid_left").id, m.geom("skid_right").id}
        self._box = m.geom("body_box").id
        self._deck = {m.geom("board").id, m.geom("rover_body").id}
        self._ground = m.geom("ground").id
        self.path = path_from_scenario(scenario)
        self.wind = Wind(scenario.wind, scenario.wind_direction_deg, scenario.gust, scenario.seed)
        self._wind_ned = self.wind.step(0.0)
        self.autopilot = FlightController(params, fc_params, seed=scenario.seed, dt=self.dt)
        self.time = 0.0
        self._steps = 0
        self.motor_w = np.zeros(6)
        self._rotor_flu = np.array(params.rotor_pos_flu) - np.array(params.com_flu)
        self._com_flu = np.array(params.com_flu)
        self._dirs = np.array(params.rotor_dir, dtype=float)
        self._cam_offset_frd = np.array(params.camera_pos_flu) * _S
        # start: vehicle at its start position on the ground, rover at its path start
        self.data.qpos[self._vq] = scenario.start_north
        self.data.qpos[self._vq + 1] = -scenario.start_east
        self._set_rover(self.path.state(0.0), snap=True)
        mujoco.mj_forward(self.model, self.data)  # body poses read zero until this has run
        self._renderer = None
        self._contacts = (False, False, False)
        self._update_contacts()
        self.autopilot.update(0.0, self._kinematics())

    # ---- stepping --------------------------------------------------------------------------
    def step_physics(self, n: int = 1) -> None:
        for _ in range(n):
            self._step()

    def advance(self, t: float) -> None:
        while self.time < t - 1e-9:
            self._step()

    def _step(self) -> None:
        d, p, dt = self.data, self.p, self.dt
        self._set_rover(self.path.state(self.time))
        u = self.autopilot.update(self.time, self._kinematics())
        # motors: reference speed from the command (gazebo_mavlink_interface), first-order lag
        w_ref = u * p.max_rot_velocity + p.idle_rot_velocity if self.autopilot.armed else np.zeros(6)
        tau = np.where(w_ref > self.motor_w, p.time_constant_up, p.time_constant_down)
        self.motor_w += (w_ref - self.motor_w) * (1.0 - np.exp(-dt / tau))
        np.minimum(self.motor_w, p.max_rot_velocity, out=self.motor_w)
        self._wind_ned = self.wind.step(dt)
        d.xfrc_applied[self._vb] = self._rotor_wrench()
        mujoco.mj_step(self.model, d)
        self._steps += 1
        self.time = self._steps * dt
        self._update_contacts()

    def _rotor_wrench(self) -> np.ndarray:
        """Force and torque (world NWU, about the body CoM) of the six rotors and the frame drag."""
        d, p = self.data, self.p
        R = d.xmat[self._vb].reshape(3, 3)  # world NWU <- body FLU
        w_body = d.qvel[self._vv + 3 : self._vv + 6]
        w_world = R @ w_body
        v_origin = d.qvel[self._vv : self._vv + 3]
        wind = self._wind_ned * _S
        v_com = v_origin + _cross(w_world, R @ self._com_flu) - wind
        r = self._rotor_flu @ R.T  # rotor positions relative to the CoM, world
        z = R[:, 2]
        v_rot = v_com + _cross(w_world[None, :], r)
        v_par = v_rot @ z
        v_perp = v_rot - np.outer(v_par, z)
        w = self.motor_w
        thrust = p.motor_constant * w * w
        scale = np.clip(1.0 - np.abs(v_par) / p.thrust_zero_airspeed, 0.0, 1.0)
        F_rot = np.outer(thrust * scale, z) - (w * p.rotor_drag_coefficient)[:, None] * v_perp
        force = F_rot.sum(axis=0)
        torque = _cross(r, F_rot).sum(axis=0)
        torque += z * float(np.sum(-self._dirs * thrust * p.moment_constant))
        torque -= (w * p.rolling_moment_coefficient) @ v_perp
        speed = float(np.linalg.norm(v_com))
        force -= 0.5 * p.air_density * p.frame_cda_m2 * speed * v_com
        return np.concatenate([force, torque])

    def _set_rover(self, s: RoverState, snap: bool = False) -> None:
        d = self.data
        target = (s.north, -s.east, -s.yaw)
        rate = (s.v_north, -s.v_east, -s.yaw_rate)
        for i in range(3):
            q = d.qpos[self._rq[i]]
            err = target[i] - q
            if i == 2:
                err = (err + math.pi) % (2.0 * math.pi) - math.pi
            if snap:
                d.qpos[self._rq[i]] = q + err
                err = 0.0
            d.qvel[self._rv[i]] = rate[i] + 10.0 * err  # joint-driven deck: velocities set every step

    def _update_contacts(self) -> None:
        d = self.data
        deck = ground = body = False
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = c.geom1, c.geom2
            other, mine = (g2, g1) if g1 in self._gear or g1 == self._box else (g1, g2)
            if mine == self._box:
                body = True
            elif mine in self._gear:
                if other in self._deck:
                    deck = True
                elif other == self._ground:
                    ground = True
        self._contacts = (deck, ground, body)

    # ---- reading ---------------------------------------------------------------------------
    def _kinematics(self) -> Kinematics:
        d = self.data
        R = d.xmat[self._vb].reshape(3, 3)
        return Kinematics(
            pos=d.qpos[self._vq : self._vq + 3] * _S,
            vel=d.qvel[self._vv : self._vv + 3] * _S,
            R=(R * _S[:, None]) * _S[None, :],
            omega=d.qvel[self._vv + 3 : self._vv + 6] * _S,
        )

    def truth(self) -> Truth:
        k = self._kinematics()
        from tagland.sim.flight_controller import R_to_euler

        return Truth(
            t=self.time, pos_ned=k.pos, vel_ned=k.vel, R_ned_frd=k.R, euler=R_to_euler(k.R), omega_frd=k.omega,
            rover=self.path.state(self.time), deck_down=-DECK_TOP_M,
            gear_on_deck=self._contacts[0], gear_on_ground=self._contacts[1], body_contact=self._contacts[2],
            motor_w=self.motor_w.copy(), wind_ned=self._wind_ned.copy(),
        )

    def camera_pose(self) -> tuple[np.ndarray, np.ndarray]:
        k = self._kinematics()
        return camera_pose(k.pos, k.R, self._cam_offset_frd)

    def deck_pose(self) -> tuple[float, float, float, float]:
        s = self.path.state(self.time)
        return (s.north, s.east, -DECK_TOP_M, s.yaw)

    def render_camera(self, rng: np.random.Generator | None = None) -> np.ndarray:
        return self.render_at(*self.camera_pose(), self.deck_pose(), rng=rng)

    def render_at(self, cam_pos, R_wc, deck_pose, rng=None) -> np.ndarray:
        if self._renderer is None:
            from tagland.sim.render import PlanarRenderer
            from tagland.vision.board import default_board
            from tagland.vision.camera import default_camera

            self.camera, self.board = default_camera(), default_board()
            self._renderer = PlanarRenderer(self.camera, self.board, ground_seed=self.scenario.seed)
        sc = self.scenario
        return self._renderer.render(cam_pos, R_wc, deck_pose=deck_pose, rng=rng, noise_std=sc.image_noise,
                                     blur_px=sc.image_blur, exposure=sc.exposure)
