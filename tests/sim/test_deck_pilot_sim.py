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


@pytest.mark.slow
def test_deck_preset_does_not_land_on_a_decoy_with_the_boards_id():
    """The harsh unnamed sweep's trial 13 (seed 777001): the first tag seen is a copy of the board's large one on the
    ground (`decoy_tags` >= 2); main descended on it and touched down 21 m from the deck."""
    sc = ScenarioConfig(controller="deck", seed=1920109124, max_duration=25.0, rover_path="circle", rover_speed=2.186,
                        rover_radius=14.01, start_altitude=7.44, decoy_tags=4, image_blur=1.07, latency=0.18,
                        latency_jitter=0.03, dropout=0.024, deck_heave_m=0.137, deck_roll_deg=3.0, gust=1.0, wind=0.37,
                        wind_direction_deg=233.0)
    s = simulate(sc, None, video=False)
    decoy = next(d for d in s["decoys"] if d["id"] == 0)
    assert s["touchdown_time_s"] is None, (s["outcome_reason"], s["pilot_transitions"])
    assert "final" not in [tr["to"] for tr in s["pilot_transitions"]]
    assert [tr["to"] for tr in s["pilot_transitions"]][-2:] == ["lost", "search"], decoy
