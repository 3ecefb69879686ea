"""A lean the skids meet the deck with tips the vehicle over a skid when it brings the energy to
(tagland.control.airframe.tip_share); the final approach balks before such a contact and never commits to one."""

from __future__ import annotations

import math
from types import SimpleNamespace

from hypothesis import given, settings, strategies as st

from tagland.config.deck import AirframeConfig
from tagland.config.pilot import pilot_config
from tagland.control.airframe import tip_share
from tagland.control.deck_contact import contact_tip_share
from tagland.control.deck_law import DeckLaw
from tagland.control.mission import State
from tests.control.test_deck_final import _geometry, _moving_geometry

A = AirframeConfig()
R = math.radians


def test_realistic_tuning_8_tips_and_a_calm_contact_does_not():
    # realistic tuning 8 (3 m/s of wind): 22 deg into the wind at contact, sliding 0.3 m/s the other way, 0.85 m/s down:
    # the vehicle fell over the far skid
    assert tip_share(A, R(21.7), R(5.0), 0.0, -0.3, 0.85) > 1.0
    assert tip_share(A, R(21.7), R(5.0), 0.0, 0.0, 0.85) < 0.5  # the same lean without the slide falls to level
    assert tip_share(A, R(5.0), R(-3.0), 0.05, 0.05, 1.0) < 0.4  # calm
    assert tip_share(A, R(2.0), R(-24.0), -0.1, 0.0, 1.0) < 1.0  # a 3 m/s circle's lean along the skids
    assert tip_share(A, R(45.0), 0.0, 0.0, 0.0, 0.0) == math.inf  # past the skid: over already
    assert tip_share(A, math.nan, 0.0, 0.0, 0.0, 0.0) == math.inf


@settings(max_examples=300, deadline=None)
@given(st.floats(0.01, 0.5), st.booleans(), st.floats(-0.5, 0.5), st.floats(0.0, 1.5), st.floats(0.0, 1.5),
       st.floats(0.0, 2.0))
def test_more_lean_more_slide_away_from_the_low_skid_or_a_faster_descent_never_tips_less(lean, right, pitch, slide,
                                                                                          more, down):
    roll = lean if right else -lean  # leaning to a side: that skid meets the deck first
    base = tip_share(A, roll, pitch, 0.0, -math.copysign(slide, roll), down)
    assert base >= 0.0
    assert tip_share(A, roll, pitch, 0.0, -math.copysign(slide + more, roll), down) >= base - 1e-9
    assert tip_share(A, roll, pitch, 0.0, -math.copysign(slide, roll), down + more) >= base - 1e-9
    assert tip_share(A, math.copysign(abs(roll) + 0.1 * more, roll), pitch, 0.0, -math.copysign(slide, roll),
                     down) >= base - 1e-9
    assert tip_share(A, -roll, pitch, 0.0, math.copysign(slide, roll), down) == base  # mirrored across the skids


def _tipping(law, h):
    law._g = _moving_geometry(h, v_rel=(0.0, 0.3))  # the deck slides right under the vehicle: it moves left over it
    veh = SimpleNamespace(roll=R(22.0), pitch=0.0, yaw=0.0, vz=0.85)
    law._g["tip"] = contact_tip_share(law._g, veh, law.config.deck, law.config.airframe)
    return veh


def test_the_final_approach_balks_before_a_contact_that_tips_and_never_commits_to_one():
    law = DeckLaw(pilot_config("deck", None, None))
    d = law.config.deck
    veh = _tipping(law, 0.5 * (d.contact_check_min_m + d.go_around_final_min_m))
    assert law._g["tip"] > d.tip_share_max
    why = law.verdicts(1.0, State.FINAL, veh).go_around
    assert why is not None and "tips the vehicle" in why
    assert law.verdict.climb_to == d.balk_height_m
    veh = _tipping(law, d.contact_check_min_m - 0.05)  # below the floor: too late to stop, touch down
    assert law.verdicts(1.1, State.FINAL, veh).go_around is None
    # a commit that passes every other test waits while a contact would tip it
    law._g = _geometry(law.config.descent.final_height_m)
    calm = SimpleNamespace(roll=0.0, pitch=0.0, yaw=0.0, vz=0.0)
    law._g["tip"] = contact_tip_share(law._g, calm, law.config.deck, law.config.airframe)
    assert law.verdicts(2.0, State.TRACK, calm).final_trigger is not None
    law._g["tip"] = d.tip_share_max + 0.1
    assert law.verdicts(2.1, State.TRACK, calm).final_trigger is None
