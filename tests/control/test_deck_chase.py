"""The chase of a lost deck: led from the last fix at most as fast as the estimate was last sure of, ended
once the prediction is too unsure to put the deck in view, and the search square starts where it ended."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from tagland.config.pilot import pilot_config
from tagland.control.deck_chase import DeckChase
from tagland.control.deck_estimator import DeckEstimate
from tagland.control.search import SearchPattern


def _est(t, n, e, speed, heading=0.0, speed_sigma=0.1, pos_sigma=0.1):
    P = np.diag([pos_sigma ** 2, pos_sigma ** 2, 0.01, speed_sigma ** 2, 0.01, 0.01, 0.01, 0.01])
    return DeckEstimate(t=t, position_ned=(n, e, -1.0), speed_m_s=speed, heading_rad=heading, turn_rate_rad_s=0.0,
                        accel_m_s2=0.0, vertical_speed_m_s=0.0, covariance=P, age_s=0.0)


def test_a_speed_the_fault_corrupted_is_bounded_by_the_speed_seen_before_it():
    chase = DeckChase(0.3)
    chase.note(_est(10.0, 0.0, 0.0, 1.0), fresh=True, t=10.0)  # sure: 1 m/s north
    chase.note(_est(11.0, 1.0, 0.0, 3.0, speed_sigma=1.5), fresh=True, t=11.0)  # a restarted track: unsure 3 m/s
    assert chase.sure_speed_m_s == 1.0
    # lost 4 s later: the prediction ran on at 3 m/s (13 m ahead), the target leads the fix by at most 1 m/s x 4 s
    target, vel = chase.target(_est(15.0, 13.0, 0.0, 3.0, speed_sigma=1.5, pos_sigma=1.0), 15.0, reach_m=9.0)
    assert np.allclose(target, (5.0, 0.0))
    assert math.hypot(*vel) == 1.0 and vel[0] > 0.0
    assert np.allclose(chase.last_target, target)


def test_a_prediction_within_the_sure_speed_is_followed_as_it_is():
    chase = DeckChase(0.3)
    chase.note(_est(10.0, 0.0, 0.0, 2.0, heading=math.pi / 2), fresh=True, t=10.0)
    target, vel = chase.target(_est(12.0, 0.5, 3.9, 2.0, heading=math.pi / 2, pos_sigma=0.5), 12.0, reach_m=9.0)
    assert np.allclose(target, (0.5, 3.9))
    assert np.allclose(vel, (2.0 * math.cos(math.pi / 2), 2.0))


def test_never_sure_the_chase_waits_over_the_last_fix():
    chase = DeckChase(0.3)
    chase.note(_est(10.0, 2.0, 1.0, 2.5, speed_sigma=2.0), fresh=True, t=10.0)
    chase.note(_est(12.0, 9.0, 1.0, 2.5, speed_sigma=2.0), fresh=False, t=12.0)  # predicted, not seen: no fix
    target, vel = chase.target(_est(12.0, 9.0, 1.0, 2.5, speed_sigma=2.0, pos_sigma=1.0), 12.0, reach_m=9.0)
    assert np.allclose(target, (2.0, 1.0)) and vel == (0.0, 0.0)


def test_the_chase_ends_once_two_sigma_pass_the_footprint_and_before_any_fix():
    chase = DeckChase(0.3)
    assert chase.target(_est(1.0, 0.0, 0.0, 1.0), 1.0, reach_m=9.0) is None  # nothing seen yet
    chase.note(_est(10.0, 0.0, 0.0, 1.0), fresh=True, t=10.0)
    assert chase.target(_est(14.0, 4.0, 0.0, 1.0, pos_sigma=4.4), 14.0, reach_m=9.0) is not None
    assert chase.target(_est(15.0, 5.0, 0.0, 1.0, pos_sigma=4.6), 15.0, reach_m=9.0) is None


@given(st.floats(-50, 50), st.floats(-50, 50), st.floats(-10, 10), st.floats(0, 2 * math.pi), st.floats(0, 30),
       st.floats(0.01, 5))
def test_the_target_never_leads_the_fix_by_more_than_the_sure_speed_allows(n, e, speed, heading, dt, sigma):
    chase = DeckChase(0.3)
    chase.note(_est(0.0, 0.0, 0.0, 1.5), fresh=True, t=0.0)
    out = chase.target(_est(dt, n, e, speed, heading=heading, speed_sigma=sigma, pos_sigma=1.0), dt, reach_m=9.0)
    target, vel = out
    assert np.linalg.norm(target) <= 1.5 * dt + 1e-9
    assert math.hypot(*vel) <= 1.5 + 1e-9


def test_the_square_starts_where_it_is_told_and_its_spacing_is_the_footprints():
    cfg = pilot_config("deck", None, None)
    sq = SearchPattern(cfg)
    half = sq.footprint_half_m(8.0, 205.46, (640, 480))
    assert math.isclose(half, 8.0 * 240 / 205.46)
    assert math.isclose(sq.spacing_m(8.0, 205.46, (640, 480)), cfg.deck.search_overlap * 2 * half)
    sq.restart((30.0, -4.0))

    class _Pose:
        position_ned = np.array([0.0, 0.0, -8.0])

    first = sq.waypoint(_Pose(), 8.0, 205.46, (640, 480), 0.0)
    assert np.allclose(first, (30.0 + sq.spacing_m(8.0, 205.46, (640, 480)), -4.0))  # the first leg, north


def test_the_deck_law_starts_the_square_where_the_chase_ended_not_where_the_vehicle_is():
    from types import SimpleNamespace

    from tagland.control.deck_law import DeckLaw
    from tagland.types import FlightMode, Observation, VehicleState

    law = DeckLaw(pilot_config("deck", None, None))
    veh = VehicleState(roll=0.0, pitch=0.0, yaw=0.0, velocity_ned=(0.0, 0.0, 0.0), altitude_m=8.0, armed=True,
                       landed=False, mode=FlightMode.OFFBOARD, position_ned=(-40.0, 0.0, -8.0), time_s=50.0)
    law.observe(Observation(vehicle=veh, capture_time=50.0), 50.0, SimpleNamespace(vn=0.0, ve=0.0, roll=0.0,
                pitch=0.0, yaw=0.0), None, None)
    law._chasing, law.chase.last_target = True, np.array([6.0, -3.0])  # a chase that found nothing, 46 m away
    law._g = None  # nothing left to chase
    steer = law.search(50.0, SimpleNamespace(altitude_m=8.0, vn=0.0, ve=0.0))
    assert steer is not None and steer.pitch_deg < -5.0  # nose down: flying north, back towards (6, -3)
    assert np.allclose(law.search_pattern._centre, (6.0, -3.0))


def test_a_fresh_rover_hint_wins_and_leaves_the_chase_where_it_was():
    """Flying to a hinted deck is not a chase: the chase's last target (where a square would start) must not move."""
    from types import SimpleNamespace

    from tagland.control.deck_law import DeckLaw
    from tagland.types import FlightMode, Observation, TargetHint, VehicleState

    law = DeckLaw(pilot_config("deck", None, None))
    t = 50.0
    veh = VehicleState(roll=0.0, pitch=0.0, yaw=0.0, velocity_ned=(0.0, 0.0, 0.0), altitude_m=8.0, armed=True,
                       landed=False, mode=FlightMode.OFFBOARD, position_ned=(-40.0, 0.0, -8.0), time_s=t)
    hint = TargetHint(time_s=t, position_ne=(10.0, 5.0), velocity_ne=(1.0, 0.0), sigma_m=1.0, sigma_m_s=0.2)
    clean = SimpleNamespace(vn=0.0, ve=0.0, roll=0.0, pitch=0.0, yaw=0.0)
    law.observe(Observation(vehicle=veh, capture_time=t, target_hint=hint), t, clean, None, None)
    assert law._g is not None and law.tracker.hint_age(t) == 0.0
    law.chase.note(law._g["est"], fresh=True, t=t - 1.0)  # a fix a second ago: a chase would have a target
    assert law.chase.target(law._g["est"], t, 9.0) is not None
    law.chase.last_target = None
    law._g["age"] = 3.0  # the last frame 3 s ago: within the chase's time
    steer = law.search(t, SimpleNamespace(altitude_m=8.0, vn=0.0, ve=0.0))
    assert steer is not None and steer.pitch_deg < -5.0  # nose down: north, towards the hinted deck 50 m ahead
    assert law.chase.last_target is None and not law._chasing
