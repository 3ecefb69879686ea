"""Closed loop on the real simulator: on a 2 m/s rover the pursuit preset lands where tagland does not.

The proportional matrix law ('tagland') needs a steady offset to hold the tilt that following the
deck asks for (drag at 2 m/s: ~15 deg, plus the circle's centripetal ~5 deg), and its gain grows as
it descends; the pursuit law feeds the deck's velocity and turn forward, and turns with the deck
once on it (docs/RESULTS.md "Pursuit against tagland": tagland 0/5, pursuit 5/5 at 2 m/s).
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
    assert t["landed_on_deck"] is False, t["outcome_reason"]
