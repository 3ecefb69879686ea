"""trials.csv's worker column: which process (HOST:PID) flew each trial; an older directory without it resumes."""

import csv
import json
import os
import re
import socket

from tagland.config.batch import BatchConfig
from tagland.experiments import execution, store
from tagland.experiments.plan import build_plan

import batch_fakes


def _plan():
    return build_plan(BatchConfig(trials=6), compare_flags=["profile=linear,table"])


def test_each_trial_names_the_worker_process_that_flew_it(tmp_path):
    plan = _plan()
    with execution.open_pool(2, None, 5.0) as pool, store.TrialStore(tmp_path, plan) as st:
        execution.run_trials(plan.trials(), batch_fakes.quick, pool,
                             lambda t, s, e, w, worker: st.append(store.make_row(t, s, e, plan, worker)))
    rows = store.read_rows(tmp_path)
    assert len(rows) == 12
    host = socket.gethostname()
    for r in rows:
        name, pid = re.fullmatch(r"(.+):(\d+)", r[store.WORKER]).groups()
        assert name == host and int(pid) != os.getpid()  # a pool process, not the batch's own
        assert store.WORKER not in r["summary"]  # the simulator's summary is left as it was
    with open(tmp_path / store.TRIALS_CSV, newline="") as f:
        assert next(csv.reader(f)).count(store.WORKER) == 1


def test_a_trial_that_raises_still_names_its_worker():
    plan = build_plan(BatchConfig(trials=3))
    results = execution.run_chunk(batch_fakes.raising, plan.trials())
    assert any(error for _, _, error, _, _ in results)
    assert {worker for *_, worker in results} == {execution.worker_name()}


def test_a_directory_begun_without_the_column_resumes_in_its_own_columns(tmp_path):
    plan = _plan()
    trials = plan.trials()
    old = store.legacy_columns(plan)
    with store.TrialStore(tmp_path, plan) as st:  # then made into what an older tagland wrote
        pass
    doc = json.loads((tmp_path / store.BATCH_JSON).read_text())
    (tmp_path / store.BATCH_JSON).write_text(json.dumps({**doc, "columns": old}))
    with open(tmp_path / store.TRIALS_CSV, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=old, extrasaction="ignore")
        w.writeheader()
        for t in trials[:4]:
            w.writerow({k: store._cell(v) for k, v in store.make_row(t, batch_fakes.quick(t.scenario), None, plan).items()})
    with store.TrialStore(tmp_path, plan) as st:
        assert st.repaired is None and st.done == {t.trial_id for t in trials[:4]}
        for t in trials:
            st.append(store.make_row(t, batch_fakes.quick(t.scenario), None, plan, "host:1"))
    rows = store.read_rows(tmp_path)
    assert [r["trial_id"] for r in rows] == [t.trial_id for t in trials]
    assert all(store.WORKER not in r for r in rows)
    lines = (tmp_path / store.TRIALS_CSV).read_text().splitlines()
    assert lines[0].split(",") == old and len(lines) == 1 + len(trials)


def test_tagland_batch_writes_the_worker_of_every_trial(tmp_path, monkeypatch):
    from tagland.cli import batch as batch_cli
    from tagland.cli.main import main

    monkeypatch.setattr(batch_cli, "TRIAL_FN", batch_fakes.quick)
    out = tmp_path / "o"
    assert main(["batch", "--out", str(out), "--trials", "4", "-j", "1", "--no-progress"]) == 0
    with open(out / store.TRIALS_CSV, newline="") as f:
        workers = [r[store.WORKER] for r in csv.DictReader(f)]
    assert len(workers) == 4 and len(set(workers)) == 1 and re.fullmatch(r".+:\d+", workers[0])
