"""The final approach judges the contact across the deck down to the last decimetres (tagland.control.deck_contact):
a vehicle falling behind a deck across it balks while it can still stop; drifting along the deck it lands."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from tagland.config.pilot import pilot_config
from tagland.control.deck_contact import contact_across, contact_reason
from tagland.control.deck_law import DeckLaw
from tagland.control.mission import State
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
    x, v = contact_across(law._g, d, law.verdict.contact_h)
    assert abs(x) < d.contact_across_max_m < abs(x + v * d.contact_slide_s)
    why = law.verdicts(1.0, State.FINAL, veh).go_around
    assert why is not None and "away from" in why
    assert law.verdict.climb_to == d.balk_height_m  # the deck is right there: a balk, not a full go-around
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
