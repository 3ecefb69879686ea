"""OUT/trials.csv: flushed per trial, resumable, never a duplicate, refuses a different batch."""

import json

import pytest

from tagland.config.batch import BatchConfig
from tagland.errors import UserError
from tagland.experiments import store
from tagland.experiments.plan import build_plan

import batch_fakes


def _plan(**kw):
    return build_plan(BatchConfig(trials=6), compare_flags=["profile=linear,table"], **kw)


def _row(plan, trial):
    return store.make_row(trial, batch_fakes.quick(trial.scenario), None, plan)


def test_rows_are_on_disk_as_soon_as_appended_and_read_back_typed(tmp_path):
    plan = _plan()
    trials = plan.trials()
    with store.TrialStore(tmp_path, plan) as st:
        assert st.append(_row(plan, trials[0]))
        rows = store.read_rows(tmp_path)  # while the store is still open
        assert [r["trial_id"] for r in rows] == [trials[0].trial_id]
        assert not st.append(_row(plan, trials[0]))  # same id: not written again
    row = store.read_rows(tmp_path)[0]
    want = batch_fakes.quick(trials[0].scenario)
    assert row["outcome"] == want["outcome"] and row["landed_on_deck"] is want["landed_on_deck"]
    assert row["touchdown_offset_m"] == want["touchdown_offset_m"]  # repr round trip: exact
    assert row["summary"] == json.loads(json.dumps(want))
    assert row["profile"] == "linear" and row["rover_speed"] == 1.0 and row["seed"] == trials[0].scenario["seed"]


def test_resume_skips_done_ids_and_cuts_a_half_written_line(tmp_path):
    plan = _plan()
    trials = plan.trials()
    with store.TrialStore(tmp_path, plan) as st:
        for t in trials[:3]:
            st.append(_row(plan, t))
    path = tmp_path / store.TRIALS_CSV
    with open(path, "a") as f:
        f.write("profile=table/1,profile=table,1,123,1.0,ta")  # a kill in the middle of a write
    with store.TrialStore(tmp_path, plan) as st:
        assert st.done == {t.trial_id for t in trials[:3]}
        for t in trials:
            st.append(_row(plan, t))
    ids = [r["trial_id"] for r in store.read_rows(tmp_path)]
    assert ids == [t.trial_id for t in trials]
    assert len(path.read_text().splitlines()) == 1 + len(trials)


def test_a_different_batch_in_the_same_directory_is_refused(tmp_path):
    with store.TrialStore(tmp_path, _plan()):
        pass
    with pytest.raises(UserError, match="holds a different batch"):
        with store.TrialStore(tmp_path, _plan(vary_flags=["wind=0:2"])):
            pass
    with store.TrialStore(tmp_path, build_plan(BatchConfig(trials=60), compare_flags=["profile=linear,table"])):
        pass  # more trials of the same batch: fine


def test_two_writers_are_refused_and_a_file_is_not_a_directory(tmp_path):
    plan = _plan()
    with store.TrialStore(tmp_path, plan):
        with pytest.raises(UserError, match="another tagland batch is writing"):
            with store.TrialStore(tmp_path, plan):
                pass
    (tmp_path / "f").write_text("x")
    with pytest.raises(UserError, match="not a directory"):
        with store.TrialStore(tmp_path / "f", plan):
            pass


def test_errors_and_odd_values_are_recorded(tmp_path):
    plan = _plan()
    t = plan.trials()[0]
    import numpy as np

    row = store.make_row(t, {"outcome": "landed", "touchdown_offset_m": np.float64(0.25), "time_to_land_s": float("nan"),
                             "path": np.zeros(2)}, None, plan)
    err = store.make_row(plan.trials()[1], None, "RuntimeError: boom", plan)
    with store.TrialStore(tmp_path, plan) as st:
        st.append(row)
        st.append(err)
    a, b = store.read_rows(tmp_path)
    assert a["touchdown_offset_m"] == 0.25 and a["time_to_land_s"] is None and a["summary"]["path"] == [0.0, 0.0]
    assert b["outcome"] == store.ERROR_OUTCOME and b["error"] == "RuntimeError: boom"


@pytest.mark.parametrize("flags, speed", [([], 8.0), (["rover_speed=3"], 3.0)])
def test_a_presets_keys_are_recorded_as_its_trials_flew(flags, speed):
    """The highway preset drives at 8 m/s: its rows (and the report's by-speed groups) say 8, or what --set says."""
    plan = build_plan(BatchConfig(trials=2, scenario={"preset": "highway"}), set_flags=flags,
                      compare_flags=["controller=tagland,deck"])
    rows = [_row(plan, t) for t in plan.trials()]
    assert [r["rover_speed"] for r in rows] == [speed] * 4
