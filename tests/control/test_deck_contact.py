"""The final approach judges the contact across the deck down to the last decimetres (tagland.control.deck_contact):
a vehicle falling behind a deck across it balks while it can still stop; drifting along the deck it lands."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest
from hypothesis import given, settings, strategies as st

from tagland.config.pilot import pilot_config
from tagland.control.deck_contact import contact_across, contact_reason, descent_accel
from tagland.control.deck_law import DeckLaw
from tagland.control.mission import State
from tagland.control.planar import G
from tests.control.test_deck_final import _moving_geometry


def _law():
    return DeckLaw(pilot_config("deck", None, None))


def test_a_slide_away_from_the_centre_line_balks_below_the_old_floor_one_towards_it_lands():
    law = _law()
    d = law.config.deck
    h = 0.5 * (d.contact_check_min_m + d.go_around_final_min_m)  # below where the relative speed alone turned it away
    veh = SimpleNamespace(roll=0.0, pitch=0.0)
    # wind tuning index 23 (e01d9ca) near 0.35 m: 0.15 m across the deck (east: across a deck heading north) and the
    # deck pulling away across it; the skids meet it inside the bound but slide on past it
    law._g = _moving_geometry(h, e=(0.05, -0.15), v_rel=(0.1, -0.15))
    x, v = contact_across(law._g, d, law._contact_h)
    assert abs(x) < d.contact_across_max_m < abs(x + v * d.contact_slide_s)
    why = law.verdicts(1.0, State.FINAL, veh).go_around
    assert why is not None and "away from" in why
    assert law._climb_to == d.balk_height_m  # the deck is right there: a balk, not a full go-around
    # the same slide towards the centre line comes to rest on it
    law._g = _moving_geometry(h, e=(0.05, -0.15), v_rel=(0.1, 0.15))
    assert law.verdicts(1.1, State.FINAL, veh).go_around is None
    # met far across, even sliding back towards the centre line
    law._g = _moving_geometry(h, e=(0.0, 0.1 + d.contact_across_max_m), v_rel=(0.0, -0.05))
    assert "across its centre line" in law.verdicts(1.2, State.FINAL, veh).go_around
    # the same drift along the deck (a fast circle's lag: 3 m of deck) goes on to touchdown
    law._g = _moving_geometry(h, e=(-0.3, 0.02), v_rel=(-0.5, 0.05))
    assert law.verdicts(1.3, State.FINAL, veh).go_around is None
    # below the floor a balk could not stop before the skids meet the deck: touch down
    law._g = _moving_geometry(d.contact_check_min_m - 0.05, e=(0.05, -0.15), v_rel=(0.1, -0.15))
    assert law.verdicts(1.4, State.FINAL, veh).go_around is None


def test_the_contact_is_extrapolated_across_the_heading_with_the_time_to_contact():
    d = _law().config.deck
    g = _moving_geometry(0.35, e=(0.0, 0.1), v_rel=(0.0, 0.4))
    g["pose"] = SimpleNamespace(yaw=0.0, velocity_ned=(0.0, 0.0, 1.0))
    t_c = 0.35 - 0.05
    assert contact_across(g, d, 0.05) == pytest.approx((0.1 + 0.4 * t_c, 0.4))
    g["pose"] = SimpleNamespace(yaw=0.0, velocity_ned=(0.0, 0.0, 0.0))  # still hanging: at the least rate, bounded
    t_c = min(0.3 / d.contact_min_rate_m_s, d.contact_horizon_s)
    assert contact_across(g, d, 0.05) == pytest.approx((0.1 + 0.4 * t_c, 0.4))
    g["pose"] = SimpleNamespace(yaw=0.0, velocity_ned=(0.0, 0.0, 1.0))
    g["est"].heading_rad = math.pi / 2  # the deck heads east: the same vectors are along it
    assert contact_across(g, d, 0.05) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert contact_reason(g, d, 0.05) is None
    g["est"].heading_rad = 0.0
    assert "across" in contact_reason(g, d, 0.05)
    g["age"] = d.coast_s + 0.1  # an estimate coasting this long is not judged to the centimetre
    assert contact_reason(g, d, 0.05) is None


def test_the_descent_gives_back_the_lean_push_it_takes_away():
    k, a = 1.3, (3.0, -1.0)  # the drag fit (per m/s) and the push keeping pace asks for
    assert descent_accel(*a, k, 0.0, 0.0) == pytest.approx(a)  # holding height: as asked
    n, e = descent_accel(*a, k, 1.0, 2.0)
    assert n / e == pytest.approx(a[0] / a[1])  # the same direction
    tilt = math.atan(math.hypot(*a) / G)
    # at the lean asked for, the lift left and the descent's drag leave the push keeping pace asked for
    push = G * (1.0 - 2.0 / G) * math.hypot(n, e) / G - k * 1.0 * math.sin(tilt) * math.cos(tilt)
    assert push == pytest.approx(math.hypot(*a))
    assert descent_accel(0.0, 0.0, k, 1.0, 2.0) == (0.0, 0.0)
    assert descent_accel(*a, k, 1.0, 1e9) == pytest.approx(descent_accel(*a, k, 1.0, G))  # the lift bounded below


@settings(max_examples=200, deadline=None)
@given(st.floats(-50, 50), st.floats(-50, 50), st.floats(-10, 10), st.floats(-10, 10), st.floats(-30, 30))
def test_the_descent_never_asks_for_less_nor_turns_the_lean(an, ae, k, vz, a_down):
    n, e = descent_accel(an, ae, k, vz, a_down)
    assert math.isfinite(n) and math.isfinite(e)
    assert math.hypot(n, e) >= math.hypot(an, ae) - 1e-9
    assert n * an >= 0.0 and e * ae >= 0.0


def test_the_final_approach_leans_further_while_it_descends():
    law = _law()
    law.drag = SimpleNamespace(k=1.3, b=(0.0, 0.0))
    law._g = _moving_geometry(0.5, need=15.0) | dict(need_ne=(G * math.tan(math.radians(15.0)), 0.0))
    law._g["est"].velocity_ne = (2.0, 0.0)  # keeping pace with a deck driving north at 2 m/s
    law.entered(State.FINAL, State.TRACK, SimpleNamespace(vz=0.0), 10.0)
    ramped = 10.0 + law.config.deck.fast_rate_m_s / law.config.deck.final_accel_m_s2 + 0.1  # the rate ramp is over
    hanging = law.final(ramped, SimpleNamespace(vz=0.0, roll=0.0, pitch=0.0), 0.1, 0.5)
    assert hanging.pitch_deg == pytest.approx(law.track(ramped, SimpleNamespace(roll=0.0, pitch=0.0)).pitch_deg)
    falling = law.final(ramped, SimpleNamespace(vz=1.0, roll=0.0, pitch=0.0), 0.1, 0.5)
    assert falling.pitch_deg < hanging.pitch_deg < 0.0  # nose down, further: the descent's drag
    ramping = law.final(10.2, SimpleNamespace(vz=0.0, roll=0.0, pitch=0.0), 0.1, 0.5)
    assert ramping.pitch_deg < hanging.pitch_deg  # the collective below hover
