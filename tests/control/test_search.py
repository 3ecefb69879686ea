"""The expanding square: it is laid out in finite time for any centre and altitude (the pilot is a pure core
that must answer every step; a non-finite centre, or one so far out that a leg rounds to nothing, looped forever);
its altitude steps down while it finds nothing, to its floor and never below where it began."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.config.pilot import pilot_config
from tagland.control.search import SearchPattern

ANY = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=60, deadline=None)
@given(st.tuples(ANY, ANY), st.one_of(ANY, st.floats(0.5, 50.0)))
def test_the_square_is_laid_out_for_any_centre_and_altitude(centre, altitude):
    pattern = SearchPattern(pilot_config("deck", None, None))
    pattern.restart(centre)
    pose = SimpleNamespace(position_ned=np.array([0.0, 0.0, -8.0]))
    p = pattern.waypoint(pose, altitude, None, (640, 480), 0.0)
    assert p.shape == (2,)
    if all(math.isfinite(c) and abs(c) < 1e6 for c in centre) and 0.5 <= altitude <= 10.0:  # footprint < radius
        assert np.all(np.isfinite(p)) and np.linalg.norm(p - np.array(centre)) > 0.0  # a real first leg


def test_a_finite_square_starts_north_of_its_centre():
    pattern = SearchPattern(pilot_config("deck", None, None))
    pattern.restart((10.0, -5.0))
    p = pattern.waypoint(SimpleNamespace(position_ned=np.array([0.0, 0.0, -8.0])), 8.0, None, (640, 480), 0.0)
    assert p[0] > 10.0 and p[1] == -5.0


CAM = (205.46, (640, 480))
STILL = SimpleNamespace(position_ned=np.array([0.0, 0.0, -9.0]))


def _fly(pattern, base, t0, t1, dt=0.1):
    for t in np.arange(t0, t1, dt):
        pattern.waypoint(STILL, base, *CAM, float(t))


def test_the_search_steps_down_by_its_ratio_each_interval_of_pattern_flight_to_its_floor():
    cfg = pilot_config("deck", None, None)
    d = cfg.deck
    pattern = SearchPattern(cfg)
    _fly(pattern, 9.3, 0.0, d.search_descend_after_s - 0.5)
    assert pattern.altitude_m(9.3) == 9.3  # not yet
    _fly(pattern, 9.3, d.search_descend_after_s - 0.5, d.search_descend_after_s + 0.5)
    assert math.isclose(pattern.altitude_m(9.3), 9.3 * d.search_descend_ratio)
    _fly(pattern, 9.3, d.search_descend_after_s + 0.5, 20 * d.search_descend_after_s)
    assert pattern.altitude_m(9.3) == d.search_floor_m
    assert pattern.altitude_m(d.search_floor_m - 1.0) == d.search_floor_m - 1.0  # never below where it began
    pattern.reset()
    assert pattern.altitude_m(9.3) == 9.3  # a new flight


def test_time_spent_off_the_pattern_does_not_count_towards_a_step():
    cfg = pilot_config("deck", None, None)
    pattern = SearchPattern(cfg)
    after = cfg.deck.search_descend_after_s
    _fly(pattern, 9.3, 0.0, 0.6 * after)
    _fly(pattern, 9.3, 10 * after, 10 * after + 0.3 * after)  # tracking in between: a gap, not pattern flight
    assert pattern.altitude_m(9.3) == 9.3


def test_after_a_step_the_legs_are_spaced_at_the_lower_altitudes_footprint():
    cfg = pilot_config("deck", None, None)
    pattern = SearchPattern(cfg)
    pattern.restart((0.0, 0.0))
    _fly(pattern, 9.3, 0.0, cfg.deck.search_descend_after_s + 0.5)
    low = pattern.altitude_m(9.3)
    assert low < 9.3
    legs = np.array(pattern._points)
    assert math.isclose(float(np.linalg.norm(legs[0])), pattern.spacing_m(low, *CAM))  # the first leg, north


@settings(max_examples=60, deadline=None)
@given(st.floats(0.6, 100.0), st.lists(st.one_of(ANY, st.floats(0.0, 1000.0)), max_size=80))
def test_the_search_altitude_stays_between_its_floor_and_where_it_began_for_any_times(base, times):
    cfg = pilot_config("deck", None, None)
    pattern = SearchPattern(cfg)
    for t in sorted(x for x in times if math.isfinite(x)) + [x for x in times if not math.isfinite(x)]:
        p = pattern.waypoint(STILL, base, *CAM, t)
        assert p.shape == (2,) and np.all(np.isfinite(p))
        alt = pattern.altitude_m(base)
        assert min(cfg.deck.search_floor_m, base) - 1e-9 <= alt <= base


def test_the_search_starts_no_higher_than_where_the_largest_tag_is_its_minimum_width():
    cfg = pilot_config("deck", None, None)
    pattern = SearchPattern(cfg)
    big = max(t.size_m for t in cfg.deck.board.tags)
    top = 205.46 * big / cfg.deck.search_min_tag_px  # 8.56 m for the 0.5 m tag at 12 px
    assert math.isclose(pattern.ceiling_m(12.0, 205.46), top)
    assert pattern.ceiling_m(8.0, 205.46) == 8.0  # the paper's 8 m take-off is below it: unchanged
    assert math.isclose(pattern.ceiling_m(12.0, 2 * 205.46), min(12.0, 2 * top))  # a longer lens sees from higher
    assert math.isclose(pattern.ceiling_m(12.0, None), 205.4696 * big / cfg.deck.search_min_tag_px, rel_tol=1e-4)
    bigger = pilot_config("deck", None, {"deck": {"board": {"width_m": 2.0, "tags": [{"id": 0, "size_m": 1.0, "center": [0, 0]}]}}})
    assert math.isclose(SearchPattern(bigger).ceiling_m(30.0, 205.46), 205.46 / cfg.deck.search_min_tag_px)


def test_the_deck_law_searches_from_a_high_takeoff_at_the_ceiling_not_the_takeoff_altitude():
    from tagland.control.deck_law import DeckLaw
    from tagland.types import FlightMode, Observation, VehicleState

    cfg = pilot_config("deck", None, {"mission": {"takeoff_altitude_m": 12.0}})
    law = DeckLaw(cfg)
    veh = VehicleState(roll=0.0, pitch=0.0, yaw=0.0, velocity_ned=(0.0, 0.0, 0.0), altitude_m=12.0, armed=True,
                       landed=False, mode=FlightMode.OFFBOARD, position_ned=(0.0, 0.0, -12.0), time_s=50.0)
    law.observe(Observation(vehicle=veh, capture_time=50.0), 50.0, SimpleNamespace(vn=0.0, ve=0.0, roll=0.0,
                pitch=0.0, yaw=0.0), None, None)
    steer = law.search(50.0, SimpleNamespace(altitude_m=12.0, vn=0.0, ve=0.0))
    assert steer is not None and steer.rate_m_s > 0.5  # down, towards the ceiling (positive: descending)
    ceiling = law.search_pattern.ceiling_m(12.0, None)
    at = law.search(50.1, SimpleNamespace(altitude_m=ceiling, vn=0.0, ve=0.0))
    assert abs(at.rate_m_s) < 1e-9  # at the ceiling: held there
