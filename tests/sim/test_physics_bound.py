"""tools/physics_bound.py's steady state is the simulator's own force balance: the tilt it says a
deck needs is the tilt the simulated airframe needs (so a trial it calls unlandable is one)."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from tagland.sim.hexacopter import DEFAULT_PARAMS as P
from tagland.config.scenario import ScenarioConfig
from tagland.sim.world import SimWorld

_SPEC = importlib.util.spec_from_file_location("physics_bound", Path(__file__).parents[2] / "tools" / "physics_bound.py")
bound = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bound)
_WORLD = SimWorld(ScenarioConfig())


def _force_nwu(z_neu, w, air_ne, wind_ne=(0.0, 0.0)):
    """The simulator's rotor and frame force (world NWU) on a body with up axis `z_neu`, rotors at `w`, body rates 0."""
    z = np.array([z_neu[0], -z_neu[1], z_neu[2]])  # NWU
    x = np.cross([0.0, 1.0, 0.0], z)
    x = x / np.linalg.norm(x) if np.linalg.norm(x) > 1e-9 else np.array([1.0, 0.0, 0.0])
    y = np.cross(z, x)
    _WORLD._R_view = np.column_stack([x, y, z]).ravel()  # world NWU <- body FLU
    vn, ve = air_ne[0] + wind_ne[0], air_ne[1] + wind_ne[1]
    _WORLD._qv_view = np.array([vn, -ve, 0.0, 0.0, 0.0, 0.0])
    _WORLD._wind_ned = np.array([wind_ne[0], wind_ne[1], 0.0])
    _WORLD.motor_w = [w] * 6
    return np.array(_WORLD._rotor_wrench()[:3])


@settings(max_examples=60, deadline=None)
@given(st.floats(-6.0, 6.0), st.floats(-6.0, 6.0), st.floats(-4.0, 4.0), st.floats(-4.0, 4.0),
       st.floats(-3.0, 3.0), st.floats(-3.0, 3.0))
def test_the_steady_state_balances_the_simulators_forces(an, ae, vn, ve, wn, we):
    z, w = bound.steady((an, ae), (vn, ve))
    f = _force_nwu(z, w, (vn, ve), (wn, we))  # the same airspeed in any wind
    m = P.mass_kg
    assert f == pytest.approx([m * an, -m * ae, m * P.gravity], abs=0.02 * m * P.gravity)


def test_the_tilt_grows_with_the_airspeed_and_level_hover_needs_none():
    assert bound.tilt_for((0.0, 0.0), (0.0, 0.0))[0] == pytest.approx(0.0, abs=1e-9)
    tilts = [bound.tilt_for((0.0, 0.0), (s, 0.0))[0] for s in (1.0, 2.0, 3.0, 4.0, 5.0)]
    assert all(b > a for a, b in zip(tilts, tilts[1:]))
    assert 20.0 < tilts[2] < 25.0  # ~22 deg at 3 m/s (docs/RESULTS.md, the airframe's drag)


def test_a_deck_faster_than_the_airframe_can_keep_pace_with_is_not_landable():
    calm = dict(rover_path="circle", rover_speed=1.0, rover_radius=5.0, wind=0.0)
    assert bound.margins(calm)[0] > 20.0
    fast = dict(calm, rover_speed=5.0)  # 5 m/s of drag and 5 m/s^2 of turn
    assert bound.margins(fast)[0] < 0.0
    windy = dict(calm, wind=3.0, wind_direction_deg=90.0)
    assert 0.0 < bound.margins(windy)[0] < bound.margins(calm)[0]
    assert bound.margins(windy, 1.5)[0] < bound.margins(windy)[0]
    assert math.isfinite(bound.margins(dict(calm, rover_path="line"))[0])


def test_a_line_keeps_its_heading_into_the_wind_or_with_it():
    into = dict(rover_path="line", rover_speed=2.0, rover_phase_deg=0.0, wind=3.0, wind_direction_deg=0.0)
    with_it = dict(into, rover_phase_deg=180.0)  # the wind blows from the north: driving south it is astern
    assert bound.margins(into)[1] > 35.0 > 10.0 > bound.margins(with_it)[1]
