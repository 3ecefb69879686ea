"""Scenario distributions: parsing, validation against ScenarioConfig, seeded sampling."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.config.batch import BatchConfig
from tagland.errors import UserError
from tagland.experiments import distributions as dist


def test_range_flag_is_uniform_within_bounds():
    d = dist.from_flag("rover_speed=0.5:5")
    assert isinstance(d, dist.Uniform) and (d.lo, d.hi) == (0.5, 5.0)
    xs = [d.sample(dist.stream(0, i, d.key)) for i in range(500)]
    assert all(0.5 <= x < 5.0 for x in xs)
    assert min(xs) < 1.0 and max(xs) > 4.5  # spread over the range, not stuck at one end


def test_choice_flag_is_typed_by_the_scenario():
    d = dist.from_flag("rover_speed=0.5,1,2")
    assert d.values == (0.5, 1.0, 2.0) and all(isinstance(v, float) for v in d.values)
    d = dist.from_flag("rover-path=circle,line")  # dashes as in the sim flags
    assert d.key == "rover_path" and d.values == ("circle", "line")


@pytest.mark.parametrize(
    "flag, message",
    [
        ("rover_speed=5:0.5", "empty range"),
        ("rover_speed=1:1", "empty range"),
        ("rover_speed=", "empty list of choices"),
        ("rover_speed=:3", "empty range"),
        ("rovr_speed=1:2", "unknown scenario key 'rovr_speed' (did you mean 'rover_speed'?)"),
        ("no_such_thing=1", "unknown scenario key 'no_such_thing'"),
        ("profile=0:1", "a range needs a numeric key"),
        ("profile=linear,fast", "profile"),
        ("rover_speed=0:99", "rover_speed"),  # above the scenario's limit
        ("rover_speed=a:b", "must be numbers"),
        ("seed=1:5", "set per trial by the batch"),
        ("controller=paper,nope", "unknown pilot preset 'nope'"),
        ("rover_speed", "expected KEY=VALUE"),
    ],
)
def test_bad_flags_are_one_line_user_errors(flag, message):
    with pytest.raises(UserError) as exc:
        dist.from_flag(flag)
    text = str(exc.value)
    assert message in text and "\n" not in text


def test_config_entries_range_choice_constant():
    cfg = BatchConfig.model_validate({"vary": {"wind": {"min": 0, "max": 3}, "rover_path": ["circle", "line"], "gust": 1.0}})
    ds = {k: dist.from_config(k, v, "b.toml") for k, v in cfg.vary.items()}
    assert isinstance(ds["wind"], dist.Uniform) and (ds["wind"].lo, ds["wind"].hi) == (0.0, 3.0)
    assert ds["rover_path"].values == ("circle", "line")
    assert ds["gust"].values == (1.0,)
    with pytest.raises(UserError, match="b.toml: vary: wind: empty range"):
        dist.from_config("wind", cfg.vary["wind"].model_copy(update={"min": 3.0}), "b.toml")
    with pytest.raises(UserError, match="b.toml: vary: rover_path: empty list"):
        dist.from_config("rover_path", [], "b.toml")


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), index=st.integers(0, 10**6))
def test_sampling_is_reproducible_and_per_key_independent(seed, index):
    speed = dist.from_flag("rover_speed=0.5:5")
    wind = dist.from_flag("wind=0:5")
    path = dist.from_flag("rover_path=circle,line,figure8")
    alone = dist.sample([speed], seed, index)
    both = dist.sample([path, wind, speed], seed, index)
    assert both["rover_speed"] == alone["rover_speed"]  # adding keys never changes another key's draw
    assert both == dist.sample([path, wind, speed], seed, index)
    assert 0.5 <= both["rover_speed"] < 5.0 and 0.0 <= both["wind"] < 5.0
    assert both["rover_path"] in ("circle", "line", "figure8")
    assert dist.trial_seed(seed, index) == dist.trial_seed(seed, index)


def test_seeds_differ_between_trials_and_base_seeds():
    seeds = {dist.trial_seed(0, i) for i in range(1000)}
    assert len(seeds) == 1000
    assert dist.trial_seed(0, 5) != dist.trial_seed(1, 5)
