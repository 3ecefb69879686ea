"""The deck law's yaw: a turn towards the deck's heading in bounded steps, the tilt in the setpoint's frame,
and a touchdown yaw that turns with the deck's estimated rate instead of chasing the vehicle's own."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tagland.config.pilot import pilot_config
from tagland.control.deck_law import DeckLaw, _tilt
from tagland.control.planar import G
from tagland.control.touchdown import YawFollower
from tagland.frames import heading_to_ned


def _g(vehicle_yaw: float, deck_heading: float, heading_var: float = 0.01):
    cov = np.zeros((8, 8))
    cov[4, 4] = heading_var
    return dict(pose=SimpleNamespace(yaw=vehicle_yaw), est=SimpleNamespace(heading_rad=deck_heading, covariance=cov))


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


@given(st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi))
def test_yaw_setpoint_turns_towards_the_deck_by_at_most_the_step(vehicle_yaw, heading):
    law = DeckLaw(pilot_config("deck", None, None))
    step = math.radians(law.config.deck.yaw_step_max_deg)
    sp = law._yaw(_g(vehicle_yaw, heading))
    lead = _wrap(sp - vehicle_yaw)
    assert abs(lead) <= step + 1e-9
    want = _wrap(heading - vehicle_yaw)
    assert lead == pytest.approx(want if abs(want) <= step else math.copysign(step, want), abs=1e-9)


def test_uncertain_heading_holds_the_vehicles_yaw():
    law = DeckLaw(pilot_config("deck", None, None))
    assert law._yaw(_g(0.7, -2.0, heading_var=0.5)) == 0.7


@pytest.mark.parametrize("yaw", [0.0, 1.0, 2.6, -2.0])
def test_tilt_points_the_thrust_the_same_way_in_the_world_whatever_the_yaw_frame(yaw):
    a_n, a_e = 1.5, -2.0  # m/s^2, world NED
    pitch, roll = _tilt(a_n, a_e, yaw, 40.0)
    af, ar = -G * math.tan(math.radians(pitch)), G * math.tan(math.radians(roll))  # nose down = forward
    assert heading_to_ned(af, ar, yaw) == pytest.approx((a_n, a_e), abs=1e-9)


def test_touchdown_yaw_turns_with_the_deck_not_with_the_vehicle():
    f = YawFollower(0.4)
    first = f.setpoint(10.0, 1.0, deck_rate=0.2)
    assert first == pytest.approx(1.0 + 0.2 * 0.4)
    # the vehicle spins (a bounce): the setpoint does not chase it
    assert f.setpoint(10.1, 1.5, deck_rate=0.2) == pytest.approx(1.0 + 0.2 * 0.5)
    assert f.setpoint(10.2, 2.5, deck_rate=0.2) == pytest.approx(1.0 + 0.2 * 0.6)
    # the deck leaves the view (landed, the camera 0.2 m above the board): keep turning at its last rate
    assert f.setpoint(10.3, 2.5, deck_rate=None) == pytest.approx(1.0 + 0.2 * 0.7)
    f.reset()
    assert f.setpoint(0.0, -0.3, deck_rate=None) == pytest.approx(-0.3)  # no deck rate: the old rule


def _steep(vehicle_yaw: float, deck_heading: float, lean: float, need: float = 30.0):
    g = _g(vehicle_yaw, deck_heading)
    g.update(need=need, need_ne=(math.cos(lean), math.sin(lean)))
    return g


def test_a_steep_lean_is_put_on_a_body_axis_near_the_decks_heading_if_configured():
    from tagland.control.deck_yaw import DeckYaw

    cfg = pilot_config("deck", None, {"deck": {"yaw_lean_axis_deg": 20.0, "yaw_step_max_deg": 180.0}}).deck
    y = DeckYaw(cfg)
    heading = 0.5
    # the wind asks for a lean 30 deg right of the deck's heading: the yaw turns 30 deg right, the lean is ahead
    assert y.setpoint(_steep(heading, heading, heading + math.radians(30.0))) == pytest.approx(
        heading + math.radians(30.0))
    # 70 deg right: the lean goes on the right side, the yaw 20 deg left of the heading
    y.reset()
    sp = y.setpoint(_steep(heading, heading, heading + math.radians(70.0)))
    assert sp == pytest.approx(heading - math.radians(20.0))
    # kept on that side until the lean is 15 deg past halfway (the yaw 60 deg off at most): at 40 deg right it stays
    # aside, at 25 ahead
    assert y.setpoint(_steep(sp, heading, heading + math.radians(40.0))) == pytest.approx(heading - math.radians(50.0))
    assert y.setpoint(_steep(sp, heading, heading + math.radians(25.0))) == pytest.approx(heading + math.radians(25.0))
    # a gentle lean: the deck's heading
    assert y.setpoint(_steep(heading, heading, heading + 1.0, need=10.0)) == pytest.approx(heading)
    off = pilot_config("deck", None, {"deck": {"yaw_lean_axis_deg": None}}).deck
    assert DeckYaw(off).setpoint(_steep(heading, heading, heading + 0.5)) == pytest.approx(heading)
