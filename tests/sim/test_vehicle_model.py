"""The simulated vehicle: parameters from the SDF, force laws, controller signs, modes, the deck."""

import math

import mujoco
import numpy as np
import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.frames import R_to_euler, euler_to_R
from tagland.sim.gimbal_camera import camera_pose
from tagland.sim.hexacopter import DEFAULT_PARAMS, SDF_LINKS, SDF_ROTORS
from tagland.sim.mjcf import DECK_TOP_M
from tagland.sim.world import SimWorld
from tagland.types import FlightMode


def _world(**kw):
    return SimWorld(ScenarioConfig(**kw))


def test_mass_is_the_sum_of_the_sdf_links_and_hover_is_physical():
    p = DEFAULT_PARAMS
    assert p.mass_kg == pytest.approx(sum(m for _, m, _, _ in SDF_LINKS) + 6 * 0.005)
    assert p.mass_kg == pytest.approx(2.665)
    w = math.sqrt(p.mass_kg * p.gravity / (6 * p.motor_constant))
    assert p.hover_thrust == pytest.approx((w - 100.0) / 1500.0)
    assert 0.35 < p.hover_thrust < 0.45
    I = np.array(p.inertia_flu)
    assert np.allclose(I, I.T) and np.all(np.linalg.eigvalsh(I) > 0)
    assert len(SDF_ROTORS) == 6 and sum(d for *_, d in SDF_ROTORS) == 0  # three each way


def test_rotor_wrench_equals_the_per_rotor_sum_in_the_world_frame():
    w = _world()
    rng = np.random.default_rng(1)
    d = w.data
    q = rng.normal(size=4)
    d.qpos[w._vq + 3 : w._vq + 7] = q / np.linalg.norm(q)
    d.qvel[w._vv : w._vv + 6] = rng.normal(size=6) * 2
    mujoco.mj_forward(w.model, d)
    w.motor_w[:] = rng.uniform(300, 1200, 6).tolist()
    w._wind_ned = np.array([1.0, 2.0, 0.3])
    p, S = w.p, np.array([1.0, -1.0, -1.0])
    R = d.xmat[w._vb].reshape(3, 3)
    omega = R @ d.qvel[w._vv + 3 : w._vv + 6]
    com = np.array(p.com_flu)
    v = d.qvel[w._vv : w._vv + 3] + np.cross(omega, R @ com) - w._wind_ned * S
    F, T, z = np.zeros(3), np.zeros(3), R[:, 2]
    for i in range(6):  # gazebo_motor_model.cpp, rotor by rotor
        r = R @ (np.array(p.rotor_pos_flu[i]) - com)
        vr = v + np.cross(omega, r)
        vperp = vr - (vr @ z) * z
        f = p.motor_constant * w.motor_w[i] ** 2
        Fi = f * np.clip(1 - abs(vr @ z) / 25, 0, 1) * z - w.motor_w[i] * p.rotor_drag_coefficient * vperp
        F += Fi
        T += np.cross(r, Fi) - z * p.rotor_dir[i] * f * p.moment_constant - w.motor_w[i] * p.rolling_moment_coefficient * vperp
    F -= 0.5 * p.air_density * p.frame_cda_m2 * np.linalg.norm(v) * v
    assert np.allclose(w._rotor_wrench(), np.concatenate([F, T]), atol=1e-12)


def test_euler_round_trip():
    for r, p, y in [(0.1, -0.2, 0.3), (-0.5, 0.4, -2.0), (0.0, 0.0, 3.0)]:
        assert np.allclose(R_to_euler(euler_to_R(r, p, y)), (r, p, y))


def test_takeoff_reaches_altitude_and_holds():
    w = _world()
    w.advance(0.5)
    assert w.truth().gear_on_ground
    assert w.autopilot.takeoff(8.0)
    w.advance(12.0)
    tr = w.truth()
    assert w.autopilot.mode is FlightMode.HOLD
    assert w.autopilot.state().altitude_m == pytest.approx(8.0, abs=0.25)
    assert math.hypot(tr.pos_ned[0], tr.pos_ned[1]) < 0.2 and tr.tilt_deg < 2.0


def _offboard_hover(w):
    w.autopilot.takeoff(5.0)
    w.advance(6.0)
    return w.autopilot.state().yaw


@pytest.mark.parametrize("roll,pitch,accel_axis,sign", [(0.0, -10.0, 0, +1), (0.0, 10.0, 0, -1), (10.0, 0.0, 1, +1)])
def test_offboard_attitude_signs(roll, pitch, accel_axis, sign):
    """Nose down (negative pitch) flies north (forward at yaw 0); right wing down flies east."""
    w = _world()
    _offboard_hover(w)
    v0 = w.truth().vel_ned.copy()
    ap = w.autopilot
    for k in range(15):  # 1.5 s of targets at 10 Hz
        ap.set_attitude_target(math.radians(roll), math.radians(pitch), 0.0, 0.41, w.time)
        assert k > 0 or ap.start_offboard()
        w.advance(w.time + 0.1)
    tr = w.truth()
    assert ap.mode is FlightMode.OFFBOARD
    dv = tr.vel_ned - v0
    assert sign * dv[accel_axis] > 0.8
    got = math.degrees(tr.euler[0] if roll else tr.euler[1])
    assert got == pytest.approx(roll or pitch, abs=1.5)


def test_attitude_follows_within_a_px4_like_lag():
    w = _world()
    _offboard_hover(w)
    ap = w.autopilot
    ap.set_attitude_target(math.radians(15.0), 0.0, 0.0, 0.41, w.time)
    assert ap.start_offboard()
    t0, reached = w.time, None
    while w.time < t0 + 1.0:
        w.step_physics()
        if reached is None and math.degrees(w.truth().euler[0]) >= 15.0 * 0.63:
            reached = w.time - t0
    assert reached is not None and 0.05 < reached < 0.3  # ~0.15 s attitude time constant


def test_start_offboard_needs_a_streamed_target_and_loss_fails_safe_to_hold():
    w = _world()
    _offboard_hover(w)
    ap = w.autopilot
    ap.px4.set("COM_OBL_RC_ACT", 5)  # Hold (PX4's default 0 runs the chain: tests/sim/test_px4_conformance.py)
    assert not ap.start_offboard()
    ap.set_attitude_target(0.0, 0.0, 0.0, 0.41, w.time)
    assert ap.start_offboard() and ap.mode is FlightMode.OFFBOARD
    w.advance(w.time + 0.9)
    assert ap.mode is FlightMode.OFFBOARD
    w.advance(w.time + 0.3)  # past COM_OF_LOSS_T = 1 s since the last target
    assert ap.mode is FlightMode.HOLD and any("offboard lost" in e for _, e in ap.events)


def test_non_finite_targets_are_ignored():
    w = _world()
    _offboard_hover(w)
    ap = w.autopilot
    ap.set_attitude_target(0.0, 0.0, 0.0, 0.41, w.time)
    ap.set_attitude_target(float("nan"), 0.0, 0.0, 0.41, w.time)
    assert ap._target == (0.0, 0.0, 0.0, 0.41)


def test_land_descends_detects_touchdown_and_disarms():
    w = _world()
    w.autopilot.takeoff(3.0)
    w.advance(5.0)
    assert w.autopilot.land()
    w.advance(17.0)  # ~4 s down at 0.7 m/s, ~3.5 s to detect, COM_DISARM_LAND 2 s
    st = w.autopilot.state()
    assert st.landed and not st.armed
    assert w.truth().gear_on_ground
    assert any(e == "landed" for _, e in w.autopilot.events)


@pytest.mark.parametrize("physics_hz", [250.0, 500.0])
@pytest.mark.parametrize("command, start, tau", [(1.0, 100.0, 0.0125), (0.0, 1500.0, 0.025)])  # up, down
def test_motor_lag_is_the_sdf_time_constant_at_any_physics_rate(physics_hz, command, start, tau):
    w = SimWorld(ScenarioConfig(), physics_hz=physics_hz)
    w.autopilot.arm()
    w.motor_w[:] = [start] * 6
    w.autopilot.update = lambda t, k: [command] * 6  # w_ref = 1500 u + 100, capped at 1500 rad/s
    ref = min(1500.0 * command + 100.0, 1500.0)
    w.step_physics(round(0.012 / w.dt))  # 12 ms: a whole number of steps at both rates
    frac = (w.motor_w[0] - start) / (ref - start)
    assert frac == pytest.approx(1 - math.exp(-0.012 / tau), rel=1e-9)  # exact discretisation, not Euler


def test_joint_driven_deck_carries_a_resting_vehicle():
    """A disarmed vehicle placed on the moving deck goes round with it (a mocap deck would not)."""
    w = _world()
    s = w.path.state(0.0)
    d = w.data
    d.qpos[w._vq : w._vq + 3] = [s.north, -s.east, DECK_TOP_M - DEFAULT_PARAMS.gear_bottom_flu + 0.005]
    mujoco.mj_forward(w.model, d)
    w.advance(1.0)
    x0 = w.truth().offset_in_deck_frame()
    w.advance(8.0)
    tr = w.truth()
    assert tr.gear_on_deck and not tr.gear_on_ground
    x1 = tr.offset_in_deck_frame()
    assert math.hypot(x1[0] - x0[0], x1[1] - x0[1]) < 0.05
    assert math.hypot(tr.pos_ned[0] - s.north, tr.pos_ned[1] - s.east) > 5.0  # it really moved


def test_gimbal_camera_is_nadir_with_image_up_forward():
    R_body = euler_to_R(0.2, -0.1, math.radians(30))
    pos, R_wc = camera_pose(np.zeros(3), R_body, np.array([0.0, 0.0, 0.162]))
    assert np.allclose(R_wc[:, 2], [0, 0, 1])  # optical axis straight down
    fwd = np.array([math.cos(math.radians(30)), math.sin(math.radians(30)), 0.0])
    assert np.allclose(-R_wc[:, 1], fwd)  # image up = heading
    assert np.allclose(R_wc[:, 0], [-fwd[1], fwd[0], 0.0])  # image right = right of heading
    assert pos[2] > 0.1  # below the body origin
