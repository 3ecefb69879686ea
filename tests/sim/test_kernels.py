"""The compiled per-step kernels (sim/kernels.py) compute the same floats, to the bit, as their own Python
source run by the interpreter: no fast-math, no fused multiply-add, NaN passed on where Python passes it."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.sim import kernels
from tagland.sim.flight_controller import FlightController
from tagland.sim.hexacopter import HexacopterParams
from tagland.sim.world import SimWorld
from tagland.config.scenario import ScenarioConfig

_P = HexacopterParams()
_FC = FlightController(_P)
_ALLOC, _LOOP = _FC.allocation, _FC.attitude_loop
_WK = SimWorld(ScenarioConfig())._wrench_k
_F = st.floats(-1e3, 1e3, allow_nan=False, width=64)
_ANY = st.floats(allow_nan=True, allow_infinity=True, width=64)


def _bits(x) -> bytes:
    return np.asarray(x, dtype=np.float64).tobytes()


def _same(compiled, *args):
    """compiled(*args) and its interpreted source (py_func) on copies of the array arguments: outputs and
    in-place updates equal bit for bit."""
    a = [x.copy() if isinstance(x, np.ndarray) else x for x in args]
    b = [x.copy() if isinstance(x, np.ndarray) else x for x in args]
    ra, rb = compiled(*a), compiled.py_func(*b)
    assert _bits(ra if ra is not None else 0.0) == _bits(rb if rb is not None else 0.0)
    assert all(_bits(x) == _bits(y) for x, y in zip(a, b) if isinstance(x, np.ndarray))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=9, max_size=9), st.lists(_F, min_size=9, max_size=9),
       st.lists(st.floats(0.0, 1600.0), min_size=6, max_size=6))
def test_rotor_wrench_compiled_equals_its_python(R, v, w):
    _same(kernels.rotor_wrench, np.array(R), np.array(v[:6]), np.array(v[6:]), np.array(w), _WK)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=18, max_size=18), st.lists(st.floats(-20.0, 20.0), min_size=6, max_size=6),
       st.booleans(), st.floats(0.0, 120.0))
def test_rate_loop_and_mixer_compiled_equal_their_python(Rs, wi, landed, force):
    R_sp, R, omega, integ = tuple(Rs[:9]), tuple(Rs[9:]), tuple(wi[:3]), np.array(wi[3:])
    _same(kernels.rate_torque, R_sp, R, omega, landed, integ, _LOOP.gains, _LOOP.J)
    tx, ty, tz = kernels.rate_torque(R_sp, R, omega, landed, integ.copy(), _LOOP.gains, _LOOP.J)
    args = (_ALLOC.cols, _ALLOC.weak, _ALLOC.f_max)
    _same(kernels.rotor_forces, force, 10 * tx, 10 * ty, tz, *args)
    f = kernels.rotor_forces(force, 10 * tx, 10 * ty, tz, *args)
    _same(kernels._saturated, f + 30.0 * (tx - ty), _ALLOC.f_max)
    for axis in range(4):
        _same(kernels._gain, f - 20.0 * tx, _ALLOC.cols[axis], _ALLOC.weak[axis], _ALLOC.f_max)
        _same(kernels._desaturate, f - 20.0 * tx, _ALLOC.cols, _ALLOC.weak, axis, _ALLOC.f_max, axis == 0)
    _same(kernels.motor_commands, f, _P.motor_constant, _P.idle_rot_velocity, _P.max_rot_velocity)
    _same(kernels.rate_loop_and_mix, R_sp, R, omega, landed, integ, _LOOP.gains, _LOOP.J, force, *args,
          _P.motor_constant, _P.idle_rot_velocity, _P.max_rot_velocity)


@settings(max_examples=60, deadline=None)
@given(st.lists(_ANY, min_size=6, max_size=6), st.lists(st.floats(0.0, 1600.0), min_size=6, max_size=6), st.booleans())
def test_motor_references_and_lag_compiled_equal_their_python(u, w, armed):
    up, down = 1.0 - math.exp(-0.004 / 0.0125), 1.0 - math.exp(-0.004 / 0.025)
    _same(kernels.motor_references, np.array(u), armed, 1500.0, 100.0, np.zeros(6))
    _same(kernels.motors_follow, np.array(w), np.array(u), up, down)


def test_nan_commands_reach_the_motor_references_as_nan():
    """As the Python min() did: a NaN command is not capped to the maximum speed (the physics then diverges)."""
    w_ref = np.zeros(6)
    kernels.motor_references(np.array([math.nan, 2.0, 0.5, 0.0, -1.0, 1.0]), True, 1500.0, 100.0, w_ref)
    assert math.isnan(w_ref[0]) and w_ref[1:].tolist() == [1500.0, 850.0, 100.0, -1400.0, 1500.0]
