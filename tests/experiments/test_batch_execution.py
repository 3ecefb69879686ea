"""Running trials: every trial exactly once, errors recorded, dead workers survived, chunks adapt."""

import batch_fakes
import pytest

from tagland.config.batch import BatchConfig
from tagland.experiments import execution
from tagland.experiments.plan import build_plan


def _run(trials, fn, workers=2, sizer=None):
    got = []
    with execution.open_pool(workers, None, 5.0) as pool:
        stats = execution.run_trials(trials, fn, pool, lambda t, s, e, w, worker: got.append((t.trial_id, s, e)), sizer)
    return got, stats


def test_every_trial_runs_once_on_local_processes():
    trials = build_plan(BatchConfig(trials=30), compare_flags=["profile=linear,table"]).trials()
    got, stats = _run(trials, batch_fakes.quick)
    assert sorted(i for i, _, _ in got) == sorted(t.trial_id for t in trials)
    assert stats.finished == 60 and not stats.lost
    want = {t.trial_id: batch_fakes.quick(t.scenario) for t in trials}
    assert all(s == want[i] for i, s, _ in got)


def test_a_raising_trial_is_an_error_result_not_a_failed_batch():
    trials = build_plan(BatchConfig(trials=12)).trials()
    got, stats = _run(trials, batch_fakes.raising, workers=1)
    errors = {i: e for i, s, e in got if e is not None}
    assert errors and len(got) == 12
    assert all(e == "RuntimeError: simulated bug second line" for e in errors.values())  # one line
    assert set(errors) == {t.trial_id for t in trials if t.scenario["seed"] % 3 == 0}


def test_a_worker_that_dies_once_loses_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("BATCH_FAKES_MARKER", str(tmp_path / "died"))
    trials = build_plan(BatchConfig(trials=8), compare_flags=["start_east=0,7"]).trials()
    got, stats = _run(trials, batch_fakes.dies_once)
    assert (tmp_path / "died").exists() and stats.worker_deaths >= 1
    assert sorted(i for i, _, _ in got) == sorted(t.trial_id for t in trials) and not stats.lost


def test_a_trial_that_always_kills_its_worker_is_reported_lost_and_the_rest_finish():
    trials = build_plan(BatchConfig(trials=3), compare_flags=["start_east=0,7"]).trials()
    got, stats = _run(trials, batch_fakes.dies_always)
    assert sorted(stats.lost) == sorted(t.trial_id for t in trials if t.scenario["start_east"] == 7.0)
    assert sorted(i for i, _, _ in got) == sorted(t.trial_id for t in trials if t.scenario["start_east"] == 0.0)


def test_chunk_size_targets_task_seconds_but_keeps_slots_busy():
    sizer = execution.ChunkSizer(task_seconds=2.0)
    assert sizer.next(1000, 2) == 1  # nothing measured yet
    for _ in range(10):
        sizer.observe(0.01)
    assert sizer.next(10_000, 2) == 200  # 2 s / 10 ms
    assert sizer.next(100, 2) == 25  # no more than a fair share of what is left
    slow = execution.ChunkSizer(task_seconds=2.0)
    slow.observe(30.0)
    assert slow.next(1000, 2) == 1  # long trials go one per task
    assert execution.ChunkSizer(fixed=7).next(3, 2) == 7


@pytest.mark.parametrize("address", ["localhost:8786", "http://127.0.0.1:8786", "tcp://"])
def test_scheduler_address_must_be_tcp_host_port(address):
    from tagland.errors import UserError

    with pytest.raises(UserError, match="expected tcp://HOST:PORT"):
        execution.check_scheduler(address)
