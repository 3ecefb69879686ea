"""The trial plan: ids, --compare arms, common random numbers, fingerprint, flag precedence."""

import pytest

from tagland.config.batch import BatchConfig
from tagland.errors import UserError
from tagland.experiments.plan import build_plan, expand_compare


def test_compare_is_a_cartesian_product_in_the_given_order():
    arms = expand_compare({"profile": ["linear", "table"], "rover_speed": ["1", "2"]})
    assert [a.label for a in arms] == [
        "profile=linear rover_speed=1.0",
        "profile=linear rover_speed=2.0",
        "profile=table rover_speed=1.0",
        "profile=table rover_speed=2.0",
    ]
    assert arms[3].overrides == {"profile": "table", "rover_speed": 2.0}


def test_trials_are_deterministic_and_share_samples_across_arms():
    cfg = BatchConfig(trials=4, seed=7)
    plan = build_plan(cfg, vary_flags=["wind=0:3"], compare_flags=["controller=paper,tagland"])
    trials = plan.trials()
    assert [t.trial_id for t in trials] == [f"controller={c}/{i}" for i in range(4) for c in ("paper", "tagland")]
    assert [t.scenario for t in trials] == [t.scenario for t in build_plan(cfg, ["wind=0:3"], ["controller=paper,tagland"]).trials()]
    for paper, mine in zip(trials[::2], trials[1::2]):
        assert paper.scenario["wind"] == mine.scenario["wind"] and paper.scenario["seed"] == mine.scenario["seed"]
        assert (paper.scenario["controller"], mine.scenario["controller"]) == ("paper", "tagland")
    assert len({t.scenario["seed"] for t in trials}) == 4


def test_fingerprint_ignores_the_trial_count_only():
    base = build_plan(BatchConfig(trials=10), vary_flags=["wind=0:3"])
    assert base.fingerprint() == build_plan(BatchConfig(trials=50), vary_flags=["wind=0:3"]).fingerprint()
    assert base.fingerprint() != build_plan(BatchConfig(trials=10), vary_flags=["wind=0:4"]).fingerprint()
    assert base.fingerprint() != build_plan(BatchConfig(trials=10, seed=1), vary_flags=["wind=0:3"]).fingerprint()
    # the first trials of a longer batch are the trials of the shorter one (so --trials extends)
    assert build_plan(BatchConfig(trials=50), vary_flags=["wind=0:3"]).trials()[:10] == base.trials()


def test_flags_override_the_config_file_wherever_it_put_the_key():
    cfg = BatchConfig(scenario={"rover_speed": 2.0, "max_duration": 30}, vary={"wind": {"min": 0, "max": 1}})
    plan = build_plan(cfg, vary_flags=["rover_speed=1:3"], set_flags=["wind=2"])
    assert plan.fixed == {"max_duration": 30.0, "wind": 2.0}
    assert [d.key for d in plan.dists] == ["rover_speed"]
    assert plan.varied_keys == ["rover_speed"]


def test_a_key_in_two_tables_of_one_file_is_refused():
    with pytest.raises(UserError, match="b.toml: 'wind' is in more than one"):
        build_plan(BatchConfig(scenario={"wind": 1.0}, vary={"wind": [1, 2]}), source="b.toml")


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"compare_flags": ["profile="]}, "empty list of values"),
        ({"compare_flags": ["profile=linear,linear"]}, "listed twice"),
        ({"compare_flags": ["profil=linear"]}, "unknown scenario key 'profil'"),
        ({"set_flags": ["rover_speed=fast"]}, "rover_speed"),
        ({"set_flags": ["nope=1"]}, "unknown scenario key"),
    ],
)
def test_bad_plan_input_is_a_user_error(kwargs, message):
    with pytest.raises(UserError, match=message):
        build_plan(BatchConfig(), **kwargs)
