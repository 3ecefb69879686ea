"""The deck preset in the simulator (slow): it lands the paper scenario, and a faster deck seen 0.2 s late."""

import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.sim.runner import simulate


@pytest.mark.slow
@pytest.mark.parametrize("kw", [dict(seed=1), dict(seed=2, rover_speed=2.0, latency=0.2)])
def test_deck_preset_lands(kw):
    s = simulate(ScenarioConfig(controller="deck", max_duration=60.0, **kw), None, video=False)
    assert s["outcome"] == "landed", (s["outcome_reason"], s["pilot_transitions"])
    assert s["touchdown_offset_m"] < 0.3
    assert s["latency_estimate_s"] is not None
