"""Closed loop on the real simulator: on a 2 m/s rover the pursuit preset lands within the paper's
0.5 m, where tagland does not.

The proportional matrix law ('tagland') needs a steady offset to hold the tilt that following the
deck asks for (drag at 2 m/s: ~15 deg, plus the circle's centripetal ~5 deg), and its gain grows as
it descends; the pursuit law feeds the deck's velocity and turn forward, and turns with the deck
once on it (docs/RESULTS.md "Pursuit against tagland": tagland 0/5, pursuit 5/5 at 2 m/s).
Since the touchdown guard runs in the lockstep simulator too (flight/core.py), a tagland touchdown
far off centre is force-disarmed and stays on the 3 m board (seed 1: 1.03 m off), so the
comparison is on the paper's criterion, not on staying aboard.
"""

import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.sim.runner import simulate

pytestmark = pytest.mark.slow

FAST = dict(rover_speed=2.0, seed=1, max_duration=60.0)


def test_pursuit_lands_on_a_rover_too_fast_for_the_tagland_preset():
    p = simulate(ScenarioConfig(controller="pursuit", **FAST), None, video=False)
    assert p["outcome"] == "landed", p["outcome_reason"]
    assert p["landed_on_deck"] is True and p["touchdown_offset_m"] < 0.5
    assert p["pilot"]["name"] == "pursuit" and p["pilot"]["pursuit"]["enabled"] is True
    t = simulate(ScenarioConfig(controller="tagland", **FAST), None, video=False)
    within_paper = t["landed_on_deck"] and t["touchdown_offset_m"] < 0.5
    assert not within_paper, (t["outcome_reason"], t["touchdown_offset_m"])
