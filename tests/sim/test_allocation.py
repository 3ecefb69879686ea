"""The simulated PX4's mixer: MC_AIRMODE 0 (PX4's default) desaturation on the Typhoon's six rotors."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.sim.flight_controller import FlightController
from tagland.sim.hexacopter import HexacopterParams

_P = HexacopterParams()
_ALLOC = FlightController(_P).allocation
_FMAX = _ALLOC.f_max
_HOVER = _P.mass_kg * _P.gravity


def _wrench(F, tx, ty, tz):
    return _ALLOC.effectiveness @ np.array(_ALLOC.rotor_forces(F, tx, ty, tz))


def test_unsaturated_demand_is_met_exactly():
    F, tx, ty, tz = _HOVER, 0.3, -0.2, 0.05
    assert np.allclose(_wrench(F, tx, ty, tz), [F, tx, ty, tz], atol=1e-9)


def test_zero_thrust_spins_no_rotor_up_for_torque():
    # on the deck with the thrust cut, a levelling torque must not lift the vehicle onto one skid
    for tx, ty in ((2.0, 0.0), (0.0, -3.0), (1.5, 1.5)):
        assert max(_ALLOC.rotor_forces(0.0, tx, ty, 0.0)) < 1e-9
        assert _ALLOC.motor_commands(0.0, tx, ty, 0.0) == [0.0] * 6  # every rotor at idle


def test_low_thrust_torque_is_scaled_down_not_the_collective_raised():
    F = 0.1 * _HOVER
    w = _wrench(F, 3.0, 0.0, 0.0)
    assert w[0] <= F + 1e-9  # airmode off: the collective is never raised to make room
    assert 0.0 < w[1] < 3.0  # the roll torque is what fits, in the demanded sense


def test_high_thrust_gives_up_collective_before_roll():
    F = 0.98 * 6 * _FMAX
    w = _wrench(F, 2.0, 0.0, 0.0)
    assert w[0] < F and w[1] > 1.0


@settings(max_examples=200, deadline=None)
@given(F=st.floats(0.0, 8 * _FMAX), tx=st.floats(-20, 20), ty=st.floats(-20, 20), tz=st.floats(-5, 5))
def test_forces_in_bounds_and_collective_never_raised(F, tx, ty, tz):
    f = _ALLOC.rotor_forces(F, tx, ty, tz)
    assert all(0.0 <= fi <= _FMAX for fi in f)
    w = _ALLOC.effectiveness @ np.array(f)
    assert w[0] <= max(F, 0.0) + 1e-6


@settings(max_examples=200, deadline=None)
@given(F=st.floats(0.0, 8 * _FMAX), tx=st.floats(-20, 20), ty=st.floats(-20, 20))
def test_roll_and_pitch_never_reversed_without_yaw(F, tx, ty):
    # (a yaw demand beyond the rotors' reach is clipped last, as in PX4, and may distort them)
    w = _wrench(F, tx, ty, 0.0)
    for want, got in ((tx, w[1]), (ty, w[2])):
        assert want * got >= -1e-6 * (1 + abs(want))
