"""The deck pilot's final approach: the descent ramps up from the commit, a calm deck is committed to on the way
down, the settle reaches the final height; and a moving rover is met, not trailed."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from tagland.config.pilot import pilot_config
from tagland.control.deck_law import DeckLaw
from tagland.control.laws import Steer
from tagland.control.mission import State
from tagland.control.search import steer_to


def _veh(vz=0.0, vn=0.0, ve=0.0):
    return SimpleNamespace(vz=vz, vn=vn, ve=ve, roll=0.0, pitch=0.0, yaw=0.0, altitude_m=8.0)


def test_the_final_descent_ramps_up_from_the_commits_speed():
    law = DeckLaw(pilot_config("deck", None, None))
    d = law.config.deck
    law.entered(State.FINAL, State.TRACK, _veh(vz=0.1), 10.0)
    assert law._final_rate(10.0) == pytest.approx(0.1)
    assert law._final_rate(10.2) == pytest.approx(0.1 + 0.2 * d.final_accel_m_s2)
    assert law._final_rate(20.0) == pytest.approx(d.fast_rate_m_s)
    law.entered(State.FINAL, State.TRACK, _veh(vz=-0.5), 30.0)  # climbing at the commit: from 0, not below
    assert law._final_rate(30.0) == pytest.approx(0.0)


def _geometry(h, **kw):
    from tests.control.test_deck_commit import _g

    return _g(h=h, **kw) | dict(r_ok=0.5, dist=0.0)


def test_a_calm_deck_is_committed_to_on_the_way_down_and_the_settle_crosses_the_final_height():
    law = DeckLaw(pilot_config("deck", None, None))
    d, final = law.config.deck, law.config.descent.final_height_m
    law._g = _geometry(final + d.commit_above_m - 0.05)
    assert law.verdicts(1.0, State.TRACK, SimpleNamespace(roll=0.0, pitch=0.0)).final_trigger is not None
    law._g = _geometry(final + d.commit_above_m + 0.05)
    assert law.verdicts(1.0, State.TRACK, SimpleNamespace(roll=0.0, pitch=0.0)).final_trigger is None
    # not committed (a gust), the descent slows into the final height yet still crosses it
    assert law.rate.track(_geometry(final)) == pytest.approx(d.settle_per_s * d.settle_below_m)
    assert law.rate.track(_geometry(final + 3.0)) == pytest.approx(d.fast_rate_m_s)


def test_meeting_a_moving_rover_matches_its_velocity():
    cfg = pilot_config("deck", None, None)
    drag = SimpleNamespace(k=1.0, b=(0.0, 0.0))
    pose = SimpleNamespace(position_ned=__import__("numpy").array([0.0, 0.0, -8.0]), velocity_ned=(3.0, 0.0, 0.0),
                           yaw=0.0)
    veh = SimpleNamespace(altitude_m=8.0)
    # on the rover and moving with it: only the drag at its speed is asked for, nothing more
    with_it = steer_to((0.0, 0.0), pose, veh, drag, cfg, 8.0, (3.0, 0.0))
    assert isinstance(with_it, Steer)
    assert with_it.pitch_deg == pytest.approx(-math.degrees(math.atan(3.0 / 9.81)), abs=0.1)
    # a still point under the vehicle: brake
    assert steer_to((0.0, 0.0), pose, veh, drag, cfg, 8.0).pitch_deg > 0.0


def _moving_geometry(h, e=(0.0, 0.0), v_rel=(0.0, 0.0), need=5.0):
    g = _geometry(h, e=e, v_rel=v_rel, need=need)
    g["est"] = SimpleNamespace(heading_rad=0.0, covariance=__import__("numpy").zeros((8, 8)), turn_rate_rad_s=0.0,
                               velocity_ne=(0.0, 0.0), accel_ne=(0.0, 0.0))
    g["dist"] = math.hypot(*e)
    return g


def test_a_final_approach_that_slides_balks_low_and_an_outrun_deck_goes_around_high():
    law = DeckLaw(pilot_config("deck", None, None))
    d, veh = law.config.deck, SimpleNamespace(roll=0.0, pitch=0.0)
    assert d.balk_height_m < d.reapproach_height_m
    law._g = _moving_geometry(0.55, v_rel=(0.0, d.final_abort_rel_speed_m_s + 0.1))  # a gust slides it over the deck
    assert law.verdicts(1.0, State.FINAL, veh).go_around is not None
    law._g = _moving_geometry(d.balk_height_m + 0.05)
    assert law.verdicts(1.1, State.GO_AROUND, veh).resume is not None  # the deck is right there: approach again
    assert law.go_around(1.1, veh).rate_m_s == 0.0
    law._g = _moving_geometry(1.0, e=(2.0, 0.0))  # the deck ran away: climb to see it
    assert law.verdicts(2.0, State.TRACK, veh).go_around is not None
    law._g = _moving_geometry(d.balk_height_m, e=(0.1, 0.0))
    assert law.verdicts(2.1, State.GO_AROUND, veh).resume is None
    assert law.go_around(2.1, veh).rate_m_s < 0.0  # climbing (NED: up is negative)


def test_a_go_around_leans_little_beyond_what_keeping_pace_needs():
    law = DeckLaw(pilot_config("deck", None, None))
    d = law.config.deck
    law.drag = SimpleNamespace(k=1.0, b=(0.0, 0.0))
    law._g = _moving_geometry(1.0, e=(5.0, 0.0), need=5.0)  # far off: the law alone would ask for the tilt limit
    s = law.go_around(1.0, SimpleNamespace(roll=0.0, pitch=0.0))
    assert math.hypot(s.pitch_deg, s.roll_deg) == pytest.approx(5.0 + d.go_around_extra_tilt_deg, abs=0.01)
    tracking = law.track(1.0, SimpleNamespace(roll=0.0, pitch=0.0))
    assert math.hypot(tracking.pitch_deg, tracking.roll_deg) > 5.0 + d.go_around_extra_tilt_deg


def test_the_offset_is_integrated_only_close_to_the_deck_centre():
    law = DeckLaw(pilot_config("deck", None, None))
    d = law.config.deck
    far = _moving_geometry(5.0, e=(d.integral_radius_m + 0.4, 0.0))
    far["r_ok"] = 2.0  # inside the descent gate at 5 m, yet overshooting: no wind-up
    for k in range(20):
        law._integrate(far, 0.1 * k)
    assert law._integral == (0.0, 0.0)
    near = _moving_geometry(2.0, e=(d.integral_radius_m - 0.1, 0.0))
    for k in range(20, 40):
        law._integrate(near, 0.1 * k)
    assert law._integral[0] > 0.0 and law._integral[1] == 0.0


def test_the_final_approachs_closing_fades_out_over_the_last_decimetres_and_its_damping_stays():
    # ship 9200, trial 38: closing a 0.18 m offset at 29 deg where keeping pace needed 20, the body met a deck the sea
    # had rolled and pitched. Low, the offset is no longer closed; a slide over the deck is still braked
    law = DeckLaw(pilot_config("deck", None, None))
    d, contact = law.config.deck, law.verdict.contact_h
    veh = SimpleNamespace(roll=0.0, pitch=0.0, yaw=0.0, vz=0.5)
    law.entered(State.FINAL, State.TRACK, veh, 0.0)

    def tilt_at(h, e=(0.3, 0.0), v_rel=(0.0, 0.0)):
        law._g = _moving_geometry(h, e=e, v_rel=v_rel) | dict(need_ne=(0.0, 0.0))  # nothing to keep pace with
        s = law.final(0.1, veh, 0.0, h)
        return math.hypot(s.pitch_deg, s.roll_deg)

    high, mid = tilt_at(contact + d.final_correction_fade_m + 0.1), tilt_at(contact + 0.5 * d.final_correction_fade_m)
    assert high > 3.0 and mid == pytest.approx(0.5 * high, rel=0.15)
    assert tilt_at(contact) == pytest.approx(0.0, abs=0.1)
    braked = math.degrees(math.atan(d.kd_per_s * 0.3 / 9.81))
    assert tilt_at(contact, e=(0.0, 0.0), v_rel=(0.3, 0.0)) == pytest.approx(braked, abs=0.3)
