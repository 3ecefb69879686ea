"""The deck law's commit rule: only near the deck centre, on a fresh estimate, and not while a gust leans the vehicle;
committed, a touchdown that drifts off goes around, and the tilt stays near what keeping pace needs."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from tagland.config.pilot import pilot_config
from tagland.control.deck_law import DeckLaw


LIMIT = 30.0  # the touchdown tilt in the lean's direction (tagland.control.airframe), deg


def _g(e=(0.0, 0.0), v_rel=(0.0, 0.0), h=0.9, sigma=0.03, need=5.0, age=0.1, vz=0.5):
    est = SimpleNamespace(heading_rad=0.3, covariance=np.zeros((8, 8)))
    pose = SimpleNamespace(yaw=0.0, velocity_ned=(0.0, 0.0, vz))
    return dict(est=est, pose=pose, e=e, v_rel=v_rel, h=h, sigma=sigma, need=need, limit=LIMIT, age=age)


def _veh(roll_deg=0.0, pitch_deg=0.0):
    return SimpleNamespace(roll=math.radians(roll_deg), pitch=math.radians(pitch_deg))


def _law():
    return DeckLaw(pilot_config("deck", None, None))


def test_commits_over_the_centre_level_and_fresh():
    assert _law()._commit_reason(_g(), _veh()) is not None


def test_no_commit_while_a_gust_leans_the_vehicle():
    law = _law()
    lim = law.config.deck.commit_max_tilt_deg
    need = 5.0
    assert law._commit_reason(_g(need=need), _veh(roll_deg=need + lim - 2)) is not None
    assert law._commit_reason(_g(need=need), _veh(roll_deg=need + lim + 2)) is None
    both = 0.8 * (need + lim)
    assert law._commit_reason(_g(need=need), _veh(roll_deg=both, pitch_deg=both)) is None  # the tilt, not each axis


def test_a_fast_deck_that_needs_a_lean_can_still_be_committed_to():
    law = _law()
    assert law._commit_reason(_g(need=22.0), _veh(pitch_deg=-24.0)) is not None  # a 3 m/s circle: 22 deg to keep pace


def test_no_commit_far_along_the_deck_nor_on_a_stale_or_steep_deck():
    law = _law()
    heading = 0.3
    along = 0.8  # inside the deck's length, outside the commit radius
    assert law._commit_reason(_g(e=(along * math.cos(heading), along * math.sin(heading))), _veh()) is None
    assert law._commit_reason(_g(age=5.0), _veh()) is None
    assert law._commit_reason(_g(need=LIMIT + 1), _veh()) is None
    lim = LIMIT - law.config.deck.commit_tilt_margin_deg  # in wind: room left to correct with
    law.drag.b = (law.config.deck.commit_margin_wind_m_s2 + 1.0, 0.0)
    assert law._commit_reason(_g(need=lim + 1), _veh(pitch_deg=-lim - 1)) is None
    assert law._commit_reason(_g(need=lim - 1), _veh(pitch_deg=-lim + 1)) is not None
    law.drag.b = (0.0, 0.0)  # in still air the lean is steady: up to the limit
    assert law._commit_reason(_g(need=lim + 1), _veh(pitch_deg=-lim - 1)) is not None
    # closing slowly on a point 0.2 m ahead, the touchdown (the descent still to go, 0.9 s on) is predicted near the
    # centre; drifting away from it, off the commit radius; closing fast, the skids would meet a deck sliding under
    # them; and a point outside the radius now is not committed to, however fast it is closed on
    ahead = (0.2 * math.cos(heading), 0.2 * math.sin(heading))
    towards = lambda s: (-s * math.cos(heading), -s * math.sin(heading))  # noqa: E731
    assert law._commit_reason(_g(e=ahead, v_rel=towards(0.2)), _veh()) is not None
    assert law._commit_reason(_g(e=ahead, v_rel=towards(-0.2)), _veh()) is None
    assert law._commit_reason(_g(e=ahead, v_rel=towards(law.config.deck.commit_max_rel_speed_m_s + 0.1)), _veh()) is None
    further = (0.4 * math.cos(heading), 0.4 * math.sin(heading))
    assert law._commit_reason(_g(e=further, v_rel=towards(0.45)), _veh()) is None


def test_final_goes_around_when_the_touchdown_drifts_off():
    law = _law()
    assert law.verdict.final_off_reason(_g()) is None
    assert law.verdict.final_off_reason(_g(e=(0.0, law.config.deck.final_abort_offset_m + 0.1))) is not None


def test_a_hint_alone_starts_the_track_where_the_rover_says_and_searching_flies_there():
    from tagland.control.deck_tracker import DeckTracker
    from tagland.config.deck import EstimatorConfig

    tr = DeckTracker(EstimatorConfig())
    assert tr.observe_hint(1.0, (30.0, -12.0), (2.0, 0.0), 3.0, 0.5)
    est = tr.estimate(2.0)
    assert est.position_ned[0] == pytest.approx(32.0, abs=0.1) and est.position_ned[1] == pytest.approx(-12.0, abs=0.1)
    assert est.position_sigma_m > 2.0  # as uncertain as the hint, not the 1 m prior
    assert tr.hint_age(2.0) == pytest.approx(1.0)


def test_searching_with_a_fresh_hint_flies_towards_it():
    from tagland.types import FlightMode, Observation, TargetHint, VehicleState

    law = _law()
    for n in range(5):
        t = 0.1 * n
        veh = VehicleState(roll=0.0, pitch=0.0, yaw=0.0, velocity_ned=(0.0, 0.0, 0.0), altitude_m=8.0, armed=True,
                           landed=False, mode=FlightMode.OFFBOARD, position_ned=(0.0, 0.0, -8.0), time_s=t)
        hint = TargetHint(time_s=t, position_ne=(0.0, 20.0), velocity_ne=(0.0, 0.0))
        o = Observation(vehicle=veh, capture_time=t, target_hint=hint)
        law.observe(o, t, SimpleNamespace(vn=0.0, ve=0.0, roll=0.0, pitch=0.0, yaw=0.0), None, None)
    steer = law.search(0.4, SimpleNamespace(altitude_m=8.0, vn=0.0, ve=0.0))
    assert steer is not None and steer.roll_deg > 5.0  # yaw 0: east is to the right, roll right
    assert abs(steer.pitch_deg) < 1.0


def test_no_commit_while_a_gust_blows_beyond_the_steady_wind():
    law = _law()
    law.drag.b = [1.0, 0.0]  # the steady wind's push
    law.gust.value = (1.0, 0.5)
    assert law._commit_reason(_g(), _veh()) is not None
    law.gust.value = (1.0 + law.config.deck.commit_max_gust_m_s2 + 0.2, 0.0)
    assert law._commit_reason(_g(), _veh()) is None


def test_final_goes_around_when_the_deck_slides_under_the_vehicle():
    law = _law()
    fast = law.config.deck.final_abort_rel_speed_m_s + 0.1
    assert law.verdict.final_off_reason(_g(v_rel=(0.0, fast))) is not None
    assert law.verdict.final_off_reason(_g(v_rel=(0.0, fast - 0.2))) is None


def test_no_commit_while_leaning_past_the_touchdown_tilt_in_the_leans_direction():
    # wind tuning seed 3, trial 23: committed at 26 deg leaning forward-left (a body corner, 24 deg of touchdown tilt),
    # 18 deg to keep pace; a gust at the contact tipped it over. Straight forward (33 deg) the same lean is fine.
    law = _law()
    need = 18.0
    assert law._commit_reason(_g(need=need), _veh(roll_deg=-21.0, pitch_deg=-15.5)) is None
    assert law._commit_reason(_g(need=need), _veh(pitch_deg=-26.0)) is not None
    assert law._commit_reason(_g(need=need), _veh(roll_deg=-15.0, pitch_deg=-11.0)) is not None  # 18.5 deg: within


def test_no_commit_in_a_lull_when_keeping_pace_at_the_steady_wind_needs_more_than_the_touchdown_tilt():
    # wind 9100, trial 11: committed while the push now left 12 deg below the touchdown tilt and the steady wind's
    # push -0.2 deg; the push came back in the final approach and the body hit the deck
    law = _law()
    law.drag.b = (4.3, 0.0)
    lull = _g(need=16.0)
    assert law._commit_reason(lull, _veh(pitch_deg=-16.0)) is not None  # the push now alone allows it
    lull["steady"] = (27.5, 27.0)
    assert law._commit_reason(lull, _veh(pitch_deg=-16.0)) is None
    lull["steady"] = (26.5, 27.0)  # within the touchdown tilt: committed, the in-wind margin is the push now's only
    assert law._commit_reason(lull, _veh(pitch_deg=-16.0)) is not None


def test_the_geometry_judges_keeping_pace_at_the_steady_wind_too():
    law = _law()
    law.drag.b = (3.0, 0.0)
    t = 0.0
    est = SimpleNamespace(position_ned=np.array([0.0, 0.0, 0.0]), velocity_ne=(0.0, 0.0), accel_ne=(0.0, 0.0),
                          position_sigma_m=0.05, heading_rad=0.0, turn_rate_rad_s=0.0)
    pose = SimpleNamespace(position_ned=np.array([0.0, 0.0, -5.0]), velocity_ned=np.zeros(3), yaw=0.0)
    law.tracker.estimate = lambda t: est
    law.tracker.vehicle_now = lambda t: pose
    need, limit = law._geometry(t)["steady"]
    assert need == pytest.approx(math.degrees(math.atan(3.0 / 9.81)), abs=0.2)
    assert limit == pytest.approx(law.touchdown_tilt.limit_deg(3.0, 0.0))
