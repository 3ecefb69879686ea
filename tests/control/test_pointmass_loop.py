"""Closed-loop sign check on a toy point mass (not the simulator): the pilot's loops close.

A wrong sign in the matrix law, the damping or the thrust loop makes these fly away or crash.
The toy's drag, lag and hover thrust are assumptions, not the vehicle's; the real closed-loop
proof is the simulator's.
"""

import pytest

from tagland.config.pilot import pilot_config
from tagland.control.pilot import Pilot
from tagland.types import PilotState

from ._pointmass import World, fly


@pytest.mark.parametrize("profile", ["linear", "table"])
@pytest.mark.parametrize("drag", [0.3, 0.5])
def test_tagland_lands_on_the_moving_deck(profile, drag):
    p = Pilot(pilot_config("tagland", profile))
    on_deck, offset, t = fly(p, World(speed=1.0, drag=drag))
    assert on_deck and offset < 0.5 and t < 40
    # the toy stops at the geometric touchdown: the pilot must be in its final approach, entered from track
    assert p.status.state is PilotState.FINAL
    assert [(tr.source, tr.target) for tr in p.status.transitions][-1] == (PilotState.TRACK, PilotState.FINAL)


def test_paper_lands_on_a_still_deck_5_m_away():
    p = Pilot(pilot_config("paper", "linear"))
    on_deck, offset, _ = fly(p, World(speed=0.0, drag=0.5))
    assert on_deck and offset < 0.5
    assert "land" in [tr.target for tr in p.status.transitions]


def test_vertical_loop_tracks_the_commanded_rate_with_a_wrong_hover_guess():
    w = World(speed=0.0, hover_true=0.6)  # the pilot starts from 0.5
    p = Pilot(pilot_config("tagland", "linear"))
    samples = []
    orig = w.step

    def step(sp, t, dt):
        orig(sp, t, dt)
        if 8.0 <= t <= 12.0:
            samples.append(w.v[2])

    w.step = step
    fly(p, w)
    assert sum(samples) / len(samples) == pytest.approx(0.4, abs=0.05)
    assert p.vertical.hover == pytest.approx(0.6, abs=0.05)
