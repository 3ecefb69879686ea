"""Several physics steps in one compiled call (kernels.run_steps, MuJoCo's mj_step called from it) give the
same floats, to the bit, as the same steps taken one at a time in Python; and the runner's flight is the same
whether it steps the physics between its events in one call or one step at a time."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.config.scenario import ScenarioConfig
from tagland.sim import kernels, mujoco_native
from tagland.sim.faults import FaultSchedule
from tagland.sim.runner import simulate
from tagland.sim.world import SimWorld

_F = st.floats(-50.0, 50.0, allow_nan=False, width=64)


def _state(w: SimWorld) -> bytes:
    fc = w.autopilot
    parts = [w.data.qpos, w.data.qvel, w.data.xfrc_applied, w.motor_w, w._w_ref, w._wind_ned, fc.attitude_loop.integ,
             [w.time, fc.now, w._up_before], fc._est.pos, fc._est.vel, fc._est.R, fc._est.omega]
    return b"".join(np.asarray(p, dtype=np.float64).tobytes() for p in parts) + repr(w._contacts).encode()


def _fly(chunk: int, **scenario) -> list[bytes]:
    """Take off, hold, fly offboard attitude targets, land: stepping `chunk` steps a call; the state every 0.1 s."""
    w = SimWorld(ScenarioConfig(seed=3, **scenario))
    fc, seen = w.autopilot, []
    fc.takeoff(4.0)
    for i in range(110):
        left = 25
        while left:
            left -= w.step_physics(min(chunk, left))
        if i == 40:
            fc.set_attitude_target(0.04, -0.03, 0.2, 0.42, w.time)
            fc.start_offboard()
        elif 40 < i < 60:
            fc.set_attitude_target(0.04, -0.03, 0.2, 0.40, w.time)
        elif i == 60:
            fc.land()
        seen.append(_state(w))
    return seen


@pytest.mark.parametrize("scenario", [{}, {"wind": 3.0, "gust": 1.0}, {"deck_heave_m": 0.2, "deck_roll_deg": 3.0}])
def test_chunked_steps_are_the_single_steps_to_the_bit(scenario):
    one = _fly(1, **scenario)
    assert _fly(25, **scenario) == one
    assert _fly(7, **scenario) == one


def test_the_chunks_run_compiled_and_stop_at_contact():
    w = SimWorld(ScenarioConfig(seed=3))
    w.autopilot.takeoff(4.0)
    w.step_physics(2500)
    assert not w.in_contact and w._run_out[18] >= 0  # flying: the rate loop ran in the compiled steps
    assert mujoco_native.ncon_view(w.data)[0] == w.data.ncon == 0
    w.autopilot.land()
    ran = w.step_physics(10000, until_contact=True)
    assert w.in_contact and ran < 10000 and w.data.ncon == mujoco_native.ncon_view(w.data)[0] > 0


@settings(max_examples=60, deadline=None)
@given(st.lists(_F, min_size=12, max_size=12), st.lists(_F, min_size=6, max_size=6))
def test_the_deck_joints_kernel_is_its_source(joints, q):
    a, b = np.zeros(6), np.zeros(6)
    kernels.deck_joint_velocities(np.array(joints), np.array(q), a)
    kernels.deck_joint_velocities.py_func(np.array(joints), np.array(q), b)
    assert a.tobytes() == b.tobytes()


def test_run_steps_is_its_source():
    """The whole compiled loop against its own source run by the interpreter (ctypes calls the same mj_step)."""
    worlds = [SimWorld(ScenarioConfig(seed=5, wind=2.0, gust=0.5)) for _ in range(2)]
    for w in worlds:
        w.autopilot.takeoff(4.0)
        w.step_physics(600)
    real = kernels.run_steps
    try:
        kernels.run_steps = real.py_func
        worlds[1].step_physics(40)
    finally:
        kernels.run_steps = real
    worlds[0].step_physics(40)
    assert _state(worlds[0]) == _state(worlds[1])


@pytest.mark.slow
def test_a_flight_is_the_same_when_the_runner_steps_one_step_at_a_time(monkeypatch, tmp_path):
    """The runner steps the physics between its events in one call; with faults it steps one at a time (its
    loop then acts on every step). An empty fault schedule made to look active gives the one-step flight."""
    sc = ScenarioConfig(seed=2, max_duration=30.0)
    a = simulate(sc, tmp_path / "a", video=False)
    monkeypatch.setattr(FaultSchedule, "__bool__", lambda self: True)
    b = simulate(sc, tmp_path / "b", video=False)
    assert (tmp_path / "a" / "telemetry.csv").read_bytes() == (tmp_path / "b" / "telemetry.csv").read_bytes()
    clocks = ("wall_time_s", "real_time_factor", "cpu_time_s", "files")
    assert {k: v for k, v in a.items() if k not in clocks} == {k: v for k, v in b.items() if k not in clocks}
