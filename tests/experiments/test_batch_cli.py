"""`tagland batch` end to end with a stand-in trial function: Dask, kill and resume, report, bad input."""

import base64
import csv
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import batch_fakes
import pytest

from tagland.cli import batch as batch_cli
from tagland.cli.main import main
from tagland.config.batch import BatchConfig
from tagland.experiments.plan import build_plan

HERE = Path(__file__).resolve().parent
FAKE_CLI = HERE / "batch_fake_cli.py"


@pytest.fixture
def fake(monkeypatch):
    monkeypatch.setattr(batch_cli, "TRIAL_FN", batch_fakes.quick)


def _ids(out):
    with open(out / "trials.csv", newline="") as f:
        return [r["trial_id"] for r in csv.DictReader(f)]


def _one_error_line(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("tagland: error: "), err
    return err[0]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--vary", "rover_speed=3:1"], "empty range"),
        (["--vary", "rover_speed="], "empty list of choices"),
        (["--vary", "rovr_speed=1:2"], "unknown scenario key 'rovr_speed'"),
        (["--compare", "profile=linear,curvy"], "profile"),
        (["--set", "flux=3"], "unknown scenario key 'flux'"),
        (["--trials", "0"], "trials"),
        (["--scheduler", "127.0.0.1:1"], "expected tcp://HOST:PORT"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, fake, args, message):
    out = tmp_path / "out"
    assert main(["batch", "--out", str(out), "--no-progress", *args]) == 2
    assert message in _one_error_line(capsys)
    assert not out.exists()


def test_unreachable_scheduler_exits_2_within_the_timeout(tmp_path, capsys, fake):
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    t0 = time.monotonic()
    rc = main(["batch", "--out", str(tmp_path / "o"), "--scheduler", f"tcp://127.0.0.1:{port}", "--connect-timeout", "1"])
    assert rc == 2 and time.monotonic() - t0 < 60  # a hang guard only: 14 s at load 12 (imports), not a timing
    line = _one_error_line(capsys)
    assert f"tcp://127.0.0.1:{port}: cannot connect within 1 s" in line
    assert "after 1 s" in line  # dask's own word that it gave up after the 1 s asked for (its default is 30 s)
    assert not (tmp_path / "o").exists()


def test_bad_batch_file_names_the_file(tmp_path, capsys, fake):
    cfg = tmp_path / "b.toml"
    cfg.write_text("[vary]\nwind = {min = 3, max = 1}\n")
    assert main(["batch", "--out", str(tmp_path / "o"), "--config", str(cfg)]) == 2
    assert "b.toml: vary: wind: empty range" in _one_error_line(capsys)
    cfg.write_text("trails = 3\n")
    assert main(["batch", "--out", str(tmp_path / "o"), "--config", str(cfg)]) == 2
    assert "unknown key 'trails'" in _one_error_line(capsys)


def test_small_batch_on_a_local_dask_cluster(tmp_path, fake, capsys):
    from distributed import LocalCluster

    out = tmp_path / "dask"
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, host="127.0.0.1", protocol="tcp",
                      dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        rc = main(["batch", "--out", str(out), "--trials", "15", "--compare", "controller=paper,tagland",
                   "--scheduler", cluster.scheduler_address, "--no-progress"])
    assert rc == 0
    assert sorted(_ids(out)) == sorted(t.trial_id for t in build_plan(BatchConfig(trials=15), compare_flags=["controller=paper,tagland"]).trials())
    doc = json.loads((out / "summary.json").read_text())
    assert doc["trials"] == 30 and doc["run"]["executor"] == cluster.scheduler_address
    assert list(doc["arms"]) == ["controller=paper", "controller=tagland"]
    assert "30 trials" in capsys.readouterr().out


def test_report_renders_with_embedded_plots_and_summary_fields(tmp_path, fake):
    out = tmp_path / "r"
    assert main(["batch", "--out", str(out), "--trials", "40", "--compare", "profile=linear,table",
                 "--vary", "rover_speed=0.5,1,2,3", "-j", "2", "--no-progress"]) == 0
    doc = json.loads((out / "summary.json").read_text())
    for key in ("trials", "success_rate", "success_rate_ci95", "touchdown_offset_m", "time_to_land_s", "outcomes"):
        assert key in doc
    assert set(doc["touchdown_offset_m"]) >= {"median", "p95", "max"} and set(doc["time_to_land_s"]) >= {"median", "p95"}
    assert doc["trials"] == 80 and sum(doc["outcomes"].values()) == 80
    assert [g["rover_speed"] for g in doc["by_speed"]["profile=table"]] == [0.5, 1.0, 2.0, 3.0]
    html = (out / "report.html").read_text()
    images = re.findall(r'<img alt="([^"]+)" src="data:image/png;base64,([A-Za-z0-9+/=]+)"', html)
    assert [alt for alt, _ in images] == ["Touchdown offset CDF", "Success rate vs rover speed",
                                          "Touchdown offset vs rover speed", "Touchdown points on the board",
                                          "Time to land"]
    assert all(base64.b64decode(b).startswith(b"\x89PNG\r\n\x1a\n") for _, b in images)
    assert "profile=linear" in html and "profile=table" in html and "no deck-frame touchdown point" not in html


def test_rerun_resumes_and_more_trials_extend(tmp_path, fake, capsys):
    out = tmp_path / "x"
    args = ["batch", "--out", str(out), "--compare", "profile=linear,table", "--no-progress"]
    assert main([*args, "--trials", "5"]) == 0
    first = (out / "trials.csv").read_text()
    assert main([*args, "--trials", "5"]) == 0
    assert (out / "trials.csv").read_text() == first  # nothing re-run, nothing appended
    assert main([*args, "--trials", "8"]) == 0
    assert (out / "trials.csv").read_text().startswith(first) and len(_ids(out)) == 16
    capsys.readouterr()
    assert main([*args, "--trials", "8", "--vary", "wind=0:1"]) == 2
    assert "holds a different batch" in _one_error_line(capsys)


def test_a_batch_stopped_before_its_batch_json_does_not_block_its_rerun(tmp_path, fake, capsys):
    """The batch takes its flock (OUT/.lock) before it writes batch.json: a signal between the two
    (0.6 s in, on a busy machine) left only the lock, and the rerun was refused."""
    out = tmp_path / "x"
    out.mkdir()
    (out / ".lock").write_text("")
    assert main(["batch", "--out", str(out), "--trials", "3", "--no-progress"]) == 0
    assert len(_ids(out)) == 3
    stray = tmp_path / "y"
    stray.mkdir()
    (stray / ".lock").write_text("")
    (stray / "notes.txt").write_text("mine")
    capsys.readouterr()
    assert main(["batch", "--out", str(stray), "--trials", "3", "--no-progress"]) == 2
    assert "exists and is not an empty directory" in _one_error_line(capsys)


def _wait_group_gone(pgid, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    raise AssertionError("worker processes outlived the killed batch")


def _run_and_kill(out, trials, sig, wait_rows):
    cmd = [sys.executable, str(FAKE_CLI), "slow", "batch", "--out", str(out), "--trials", str(trials),
           "--compare", "profile=linear,table", "--set", "max_duration=100", "-j", "2", "--chunk-size", "2", "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline:
            if (out / "trials.csv").exists() and len(_ids(out)) >= wait_rows:
                break
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        os.kill(proc.pid, sig)  # kill -9 or Ctrl-C, to the batch process only
        _, err = proc.communicate(timeout=30)
        if sig == signal.SIGKILL:  # its orphaned workers must not linger
            _wait_group_gone(proc.pid, timeout=10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return proc.returncode, err, cmd


@pytest.mark.slow  # real processes killed mid-batch: 14-18 s each
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT, signal.SIGTERM])
def test_kill_and_resume_loses_nothing_and_duplicates_nothing(tmp_path, sig):
    out = tmp_path / "k"
    trials = 24  # 48 trials of 100 ms on 2 workers, 2 per task: ~2.5 s in all, rows arriving steadily
    rc, err, cmd = _run_and_kill(out, trials, sig, wait_rows=8)
    before = (out / "trials.csv").read_text()
    n_before = len(_ids(out))
    assert 8 <= n_before < 2 * trials, "the kill came too late to test anything"
    if sig != signal.SIGKILL:  # Ctrl-C or kill: one line, the count on disk, how to resume
        assert rc == 130 and err.strip().count("\n") == 0 and "rerun the same command to resume" in err, err
        assert f"holds {n_before}/{2 * trials} trials" in err
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    after = (out / "trials.csv").read_text()
    assert after.startswith(before.rsplit("\n", 1)[0])  # finished rows untouched (a cut last line aside)
    ids = _ids(out)
    plan = build_plan(BatchConfig(trials=trials), compare_flags=["profile=linear,table"], set_flags=["max_duration=100"])
    assert len(ids) == len(set(ids)) == 2 * trials
    assert set(ids) == {t.trial_id for t in plan.trials()}
    rows = {r["trial_id"]: r for r in csv.DictReader(open(out / "trials.csv", newline=""))}
    for t in plan.trials():  # every row is the result of its own trial, however the run was cut
        assert json.loads(rows[t.trial_id]["summary"]) == batch_fakes.quick(t.scenario)
    assert json.loads((out / "summary.json").read_text())["trials"] == 2 * trials


def test_config_file_and_scenario_file_define_the_batch_and_flags_override(tmp_path, fake):
    sc = tmp_path / "scenario.toml"
    sc.write_text("rover_radius = 7.0\nwind = 1.0\n")
    cfg = tmp_path / "batch.toml"
    cfg.write_text('trials = 3\nseed = 4\n[scenario]\nwind = 2.0\n[vary]\nrover_speed = {min = 0.5, max = 5}\n'
                   'rover_path = ["circle", "line"]\n[compare]\nprofile = ["linear", "table"]\n')
    out = tmp_path / "o"
    assert main(["batch", "--out", str(out), "--config", str(cfg), "--scenario", str(sc), "--trials", "4",
                 "--no-progress"]) == 0
    rows = list(csv.DictReader(open(out / "trials.csv", newline="")))
    assert len(rows) == 8 and {r["arm"] for r in rows} == {"profile=linear", "profile=table"}
    assert {r["rover_path"] for r in rows} <= {"circle", "line"}
    assert all(0.5 <= float(r["rover_speed"]) < 5 for r in rows)
    definition = json.loads((out / "batch.json").read_text())["definition"]
    assert definition["fixed"] == {"rover_radius": 7.0, "wind": 2.0} and definition["seed"] == 4


def test_a_speed_grid_as_compare_gives_one_curve_per_profile(tmp_path, fake):
    out = tmp_path / "grid"
    assert main(["batch", "--out", str(out), "--trials", "4", "--compare", "profile=linear,table",
                 "--compare", "rover_speed=0.5,1,3", "--no-progress"]) == 0
    doc = json.loads((out / "summary.json").read_text())
    assert len(doc["arms"]) == 6 and list(doc["by_speed"]) == ["profile=linear", "profile=table"]
    for curve in doc["by_speed"].values():
        assert [g["rover_speed"] for g in curve] == [0.5, 1.0, 3.0] and all(g["trials"] == 4 for g in curve)
    assert doc["arms"]["profile=table rover_speed=3.0"]["trials"] == 4


def test_progress_bar_shows_success_so_far_and_eta(tmp_path, fake, capsys):
    assert main(["batch", "--out", str(tmp_path / "p"), "--trials", "6", "-j", "1"]) == 0
    err = capsys.readouterr().err
    assert "6/6" in err and "ETA" in err
    ok = sum(1 for r in csv.DictReader(open(tmp_path / "p" / "trials.csv")) if r["outcome"] == "landed")
    assert f"success {100 * ok / 6:.1f}% ({ok}/6)" in err


def test_resuming_after_the_code_changed_warns(tmp_path, fake, capsys):
    out = tmp_path / "c"
    assert main(["batch", "--out", str(out), "--trials", "2", "--no-progress"]) == 0
    assert "warning" not in capsys.readouterr().err
    assert main(["batch", "--out", str(out), "--trials", "3", "--no-progress"]) == 0
    assert "warning" not in capsys.readouterr().err
    doc = json.loads((out / "batch.json").read_text())
    (out / "batch.json").write_text(json.dumps({**doc, "code": "0000"}))
    assert main(["batch", "--out", str(out), "--trials", "4", "--no-progress"]) == 0
    assert "the tagland source changed since this batch began" in capsys.readouterr().err
    assert len(_ids(out)) == 4
