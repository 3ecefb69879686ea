"""`tagland batch` with the real simulator (short flights: this checks the wiring, not the landing)."""

import json

import pytest

from tagland.cli.main import main
from tagland.experiments import store

pytest.importorskip("tagland.sim.runner")


@pytest.mark.slow
def test_batch_runs_the_real_simulator(tmp_path, capsys):
    out = tmp_path / "sim"
    rc = main(["batch", "--out", str(out), "--trials", "2", "--compare", "profile=linear,table",
               "--set", "max_duration=3", "-j", "2", "--no-progress"])
    assert rc == 0, capsys.readouterr().err
    rows = store.read_rows(out)
    assert len(rows) == 4
    for r in rows:
        assert r["error"] is None and r["outcome"] in {"landed", "missed", "aborted", "crashed", "timeout"}
        assert r["summary"]["seed"] == r["seed"] and r["summary"]["scenario"]["profile"] == r["profile"]
        assert r["sim_time_s"] <= 3.0 + 1e-6 and r["wall_time_s"] > 0
    doc = json.loads((out / "summary.json").read_text())
    assert doc["trials"] == 4 and sum(doc["outcomes"].values()) == 4
    assert (out / "report.html").stat().st_size > 10_000
