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

    return _g(h=h, **kw) | dict(r_ok=0.5, dist=0.0, pose=SimpleNamespace(yaw=0.0))


def test_a_calm_deck_is_committed_to_on_the_way_down_and_the_settle_crosses_the_final_height():
    law = DeckLaw(pilot_config("deck", None, None))
    d, final = law.config.deck, law.config.descent.final_height_m
    law._g = _geometry(final + d.commit_above_m - 0.05)
    assert law.verdicts(1.0, State.TRACK, SimpleNamespace(roll=0.0, pitch=0.0)).final_trigger is not None
    law._g = _geometry(final + d.commit_above_m + 0.05)
    assert law.verdicts(1.0, State.TRACK, SimpleNamespace(roll=0.0, pitch=0.0)).final_trigger is None
    # not committed (a gust), the descent slows into the final height yet still crosses it
    assert law._rate(_geometry(final)) == pytest.approx(d.settle_per_s * d.settle_below_m)
    assert law._rate(_geometry(final + 3.0)) == pytest.approx(d.fast_rate_m_s)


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
