"""The lean's push while descending (tagland.control.deck_descent), counted once: the law asks for the descent's
loss, and the gust observer, reading the push with the same model, does not see that loss as the air's."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest
from hypothesis import given, settings, strategies as st

from tagland.config.pilot import pilot_config
from tagland.control.deck_descent import descent_accel, lean_push
from tagland.control.deck_law import DeckLaw
from tagland.control.disturbance import DisturbanceObserver
from tagland.control.mission import State
from tagland.control.planar import G
from tests.control.test_deck_final import _moving_geometry

K = 1.3  # the airframe's rotor drag, per m/s (the drag fit's)


def test_the_push_is_the_lift_left_less_the_descent_drag_and_the_inverse_gives_it_back():
    tn, te = 3.0, -1.0  # G tan(tilt), NE
    assert lean_push(tn, te, K, 0.0, 0.0) == pytest.approx((tn, te))  # holding height: G tan(tilt)
    tilt = math.atan(math.hypot(tn, te) / G)
    p = math.hypot(tn, te) * (1.0 - 2.0 / G) - K * 1.0 * math.sin(tilt) * math.cos(tilt)
    assert math.hypot(*lean_push(tn, te, K, 1.0, 2.0)) == pytest.approx(p)
    asked = descent_accel(tn, te, K, 1.0, 2.0)
    assert asked[0] / asked[1] == pytest.approx(tn / te)  # the same direction, leaning further
    assert lean_push(*asked, K, 1.0, 2.0) == pytest.approx((tn, te), rel=1e-3)
    assert descent_accel(0.0, 0.0, K, 1.0, 2.0) == (0.0, 0.0)
    assert descent_accel(tn, te, K, 1.0, 1e9) == pytest.approx(descent_accel(tn, te, K, 1.0, G))  # lift bounded


@settings(max_examples=300, deadline=None)
@given(st.floats(-50, 50), st.floats(-50, 50), st.floats(-10, 10), st.floats(-10, 10), st.floats(-30, 30))
def test_the_descent_never_asks_for_less_nor_turns_the_lean_and_is_undone_by_the_push(an, ae, k, vz, a_down):
    n, e = descent_accel(an, ae, k, vz, a_down)
    assert math.isfinite(n) and math.isfinite(e)
    assert math.hypot(n, e) >= math.hypot(an, ae) - 1e-9
    assert n * an >= 0.0 and e * ae >= 0.0
    pn, pe = lean_push(n, e, k, vz, a_down)
    assert math.hypot(pn - an, pe - ae) <= 1e-3 * math.hypot(an, ae) + 1e-9


def _descend(obs, t_end=2.0, v=2.0, rate=1.0, ramp=2.0, wind_push=0.0):
    """A vehicle keeping 2 m/s north in still air (or in a push of `wind_push` m/s^2 north) while its descent
    ramps at `ramp` m/s^2 to `rate`, leaning exactly as the physics asks; the observer fed at 10 Hz."""
    t, vd = 0.0, 0.0
    while t <= t_end + 1e-9:
        a_down = ramp if vd < rate else 0.0
        tn, _ = descent_accel(K * v - wind_push, 0.0, K, vd, a_down)  # the lean that holds the speed
        obs.update(t, v, 0.0, 0.0, -math.atan(tn / G), 0.0, K, vd)
        vd, t = min(vd + ramp * 0.1, rate), t + 0.1
    return obs


def test_the_observer_does_not_read_the_descent_as_a_push_of_the_air():
    still = _descend(DisturbanceObserver(0.2, 8.0))
    assert still.value == pytest.approx((0.0, 0.0), abs=0.05)  # before: the descent's loss, read as the air's
    assert still.vz == pytest.approx(1.0) and still.a_down == pytest.approx(0.0)
    blown = _descend(DisturbanceObserver(0.2, 8.0), wind_push=1.0)
    assert blown.value[0] == pytest.approx(-1.0, abs=0.05)  # the air's push still read, with the wind fit's sign


def test_the_final_approach_asks_for_the_descent_once():
    law = DeckLaw(pilot_config("deck", None, None))
    law.drag = SimpleNamespace(k=K, b=(0.0, 0.0))
    _descend(law.gust)  # the vehicle's own history: descending at 1 m/s, keeping pace with a deck at 2 m/s
    law._g = _moving_geometry(0.5, need=math.degrees(math.atan(K * 2.0 / G))) | dict(need_ne=(K * 2.0, 0.0))
    law._g["est"].velocity_ne = (2.0, 0.0)
    law.entered(State.FINAL, State.TRACK, SimpleNamespace(vz=1.0), 10.0)
    s = law.final(10.0, SimpleNamespace(vz=1.0, roll=0.0, pitch=0.0), 0.1, 0.5)
    want = -math.degrees(math.atan(descent_accel(K * 2.0, 0.0, K, 1.0, 0.0)[0] / G))
    assert s.pitch_deg == pytest.approx(want, abs=0.1)  # nose down by what keeping pace needs while descending
    assert s.pitch_deg < -math.degrees(math.atan(K * 2.0 / G)) - 0.5  # further than holding the height needs
