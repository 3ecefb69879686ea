"""Outputs under hostile conditions: one `--out` rule, a full disk, signals at random times.

A full disk is simulated with RLIMIT_FSIZE (every write past the limit fails with EFBIG, as a
full disk fails with ENOSPC); the commands run as subprocesses so that signals and limits hit
the real process.
"""

from __future__ import annotations

import random
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.fuzz import tally

TAGLAND = [sys.executable, "-m", "tagland.cli.main"]
FAKE_BATCH = [sys.executable, str(Path(__file__).resolve().parents[1] / "experiments" / "batch_fake_cli.py")]


def _leftovers(parent: Path) -> list[str]:
    return [p.name for p in parent.iterdir() if ".partial" in p.name or p.name.startswith(".tagland-probe")]


def _one_error_line(stderr: str) -> bool:
    lines = [x for x in stderr.strip().splitlines() if x.strip()]
    return len(lines) == 1 and lines[0].startswith("tagland: error:") and len(lines[0]) <= 320


def _someone_elses(tmp_path: Path, kind: str) -> Path:
    d = tmp_path / kind
    d.mkdir()
    if kind == "sim run":
        (d / "summary.json").write_text('{"outcome": "landed"}\n')
    else:
        (d / "batch.json").write_text('{"fingerprint": "x", "columns": []}\n')
        (d / "trials.csv").write_text("trial_id\n")
    return d


@pytest.mark.parametrize("holder", ["sim run", "batch"])
@pytest.mark.parametrize("command", ["sim", "batch", "fly"])
def test_no_command_writes_into_another_commands_run(tmp_path, capsys, video, holder, command):
    from tagland.cli.main import main
    from tests.companion.fake_vehicle import free_udp_port

    out = _someone_elses(tmp_path, holder)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    argv = {"sim": ["sim", "--no-video", "--max-duration", "1"],
            "batch": ["batch", "--trials", "1", "--no-progress"],
            "fly": ["fly", "--connect", f"udpin://127.0.0.1:{free_udp_port()}", "--camera", video]}[command]
    tally.tried("--out rule")
    rc = main([*argv, "--out", str(out)])
    err = capsys.readouterr().err
    after = {p.name: p.read_bytes() for p in out.iterdir() if p.name != ".lock"}  # (a batch locks before it reads)
    ok = rc == 2 and _one_error_line(err) and after == before
    if not ok:
        tally.broke("--out rule", f"{command} into a {holder}: rc {rc} {err[-200:]}")
    assert ok, err


@pytest.mark.parametrize("argv", [["sim", "--no-video", "--out", "/proc/tagland-run"],
                                  ["batch", "--trials", "1", "--out", "/proc/tagland-batch"],
                                  ["grid", "--png", "/proc/tagland-grid.png"],
                                  ["board", "--out", "/proc/tagland-board.pdf"],
                                  ["detect", "--annotate", "/proc/tagland-annotate", "/dev/null"]])
def test_unwritable_places_are_one_line(capsys, argv):
    from tagland.cli.main import main

    tally.tried("--out rule")
    rc = main(argv)
    err = capsys.readouterr().err
    if not (rc == 2 and _one_error_line(err)):
        tally.broke("--out rule", f"{argv}: rc {rc} {err[-200:]}")
    assert rc == 2 and _one_error_line(err), err


def _limited(limit: int):
    def pre():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return pre


@pytest.mark.parametrize("command, limit", [
    ("sim", 4000), ("sim", 60000), ("board png", 3000), ("board pdf", 2000), ("grid", 5000), ("batch", 3000)])
def test_full_disk(tmp_path, command, limit):
    out = tmp_path / "out"
    argv = {"sim": [*TAGLAND, "sim", "--no-video", "--max-duration", "3", "--out", str(out)],
            "board png": [*TAGLAND, "board", "--out", str(out) + ".png", "--dpi", "200"],
            "board pdf": [*TAGLAND, "board", "--out", str(out) + ".pdf"],
            "grid": [*TAGLAND, "grid", "--png", str(out) + ".png"],
            "batch": [*FAKE_BATCH, "quick", "batch", "--trials", "40", "-j", "1", "--no-progress", "--out", str(out)]}[command]
    tally.tried("full disk")
    r = subprocess.run(argv, preexec_fn=_limited(limit), capture_output=True, text=True, timeout=120, cwd=tmp_path)
    ok = r.returncode == 2 and _one_error_line(r.stderr) and not _leftovers(tmp_path)
    if command != "batch":
        ok = ok and not [p for p in tmp_path.iterdir() if p.name.startswith("out")]  # nothing half-written
    else:  # the trials written stay; the same command with room again completes the batch, once each
        r2 = subprocess.run(argv, capture_output=True, text=True, timeout=120, cwd=tmp_path)
        from tagland.experiments import store

        ids = [row["trial_id"] for row in store.read_rows(out)]
        ok = ok and r2.returncode == 0 and len(ids) == 40 == len(set(ids))
    if not ok:
        tally.broke("full disk", f"{command} at {limit} B: rc {r.returncode} {r.stderr[-300:]}")
    assert ok, r.stderr[-1000:]


def _signal_at_random(argv, delay: float, sig: int, cwd: Path) -> subprocess.CompletedProcess:
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd)
    time.sleep(delay)
    p.send_signal(sig)
    out, err = p.communicate(timeout=60)
    return subprocess.CompletedProcess(argv, p.returncode, out, err)


SIGNALS = [signal.SIGTERM, signal.SIGHUP, signal.SIGINT]


@pytest.mark.slow
@pytest.mark.parametrize("case", range(6))
def test_signals_during_sim(tmp_path, case):
    rng = random.Random(case)
    sig, delay = SIGNALS[case % 3], rng.uniform(0.5, 6.0)
    out = tmp_path / "run"
    r = _signal_at_random([*TAGLAND, "sim", "--no-video", "--max-duration", "25", "--out", str(out)], delay, sig, tmp_path)
    tally.tried("signals")
    complete = out.is_dir() and {"summary.json", "telemetry.csv"} <= {p.name for p in out.iterdir()}
    ok = not _leftovers(tmp_path) and (complete or not out.exists()) and "Traceback" not in r.stderr
    # 130: stopped like Ctrl-C; 128+n: still loading; -n: killed before Python reached tagland
    ok = ok and (r.returncode in (130, 128 + sig, -sig) or (r.returncode == 0 and complete))
    if not ok:
        tally.broke("signals", f"sim {signal.Signals(sig).name} at {delay:.1f} s: rc {r.returncode} {r.stderr[-300:]}")
    assert ok, (r.returncode, r.stderr[-1000:], _leftovers(tmp_path))


@pytest.mark.parametrize("case", range(4))
def test_signals_during_batch_lose_nothing(tmp_path, case):
    rng = random.Random(case)
    sig, delay = SIGNALS[case % 3], rng.uniform(1.0, 4.0)
    out = tmp_path / "b"
    argv = [*FAKE_BATCH, "slow", "batch", "--trials", "30", "-j", "1", "--no-progress", "--set", "max_duration=100",
            "--out", str(out)]
    r = _signal_at_random(argv, delay, sig, tmp_path)
    r2 = subprocess.run(argv, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    from tagland.experiments import store

    ids = [row["trial_id"] for row in store.read_rows(out)]
    tally.tried("signals")
    ok = r.returncode in (0, 130, 128 + sig, -sig) and "Traceback" not in r.stderr
    ok = ok and r2.returncode == 0 and len(ids) == 30 == len(set(ids))
    if not ok:
        tally.broke("signals", f"batch {signal.Signals(sig).name} at {delay:.1f} s: rc {r.returncode} {r.stderr[-300:]}")
    assert ok, (r.returncode, r.stderr[-600:], r2.stderr[-600:])


@pytest.mark.parametrize("sig", SIGNALS)
def test_signals_during_fly_before_a_vehicle_answers(tmp_path, video, sig):
    from tests.companion.fake_vehicle import free_udp_port

    out = tmp_path / "fly"
    argv = [*TAGLAND, "fly", "--connect", f"udpin://127.0.0.1:{free_udp_port()}", "--camera", video,
            "--connect-timeout", "30", "--out", str(out)]
    r = _signal_at_random(argv, 3.0, sig, tmp_path)
    tally.tried("signals")
    ok = r.returncode in (2, 130, 128 + sig, -sig) and "Traceback" not in r.stderr and not _leftovers(tmp_path)
    ok = ok and not out.exists()
    if not ok:
        tally.broke("signals", f"fly {signal.Signals(sig).name}: rc {r.returncode} {r.stderr[-300:]}")
    assert ok, (r.returncode, r.stderr[-600:])


def test_detect_annotate_leaves_nothing_when_every_input_is_bad(tmp_path, capsys):
    from tagland.cli.main import main

    bad = tmp_path / "x.png"
    bad.write_bytes(b"not a png")
    tally.tried("--out rule")
    rc = main(["detect", "--annotate", str(tmp_path / "annotated"), str(bad)])
    ok = rc == 2 and _one_error_line(capsys.readouterr().err) and not (tmp_path / "annotated").exists()
    if not ok:
        tally.broke("--out rule", f"detect --annotate with only bad inputs: rc {rc}")
    assert ok


def test_fly_unknown_controller_is_one_line_before_connecting(tmp_path, capsys, video):
    from tagland.cli.main import main

    tally.tried("--out rule")
    rc = main(["fly", "--connect", "udpin://127.0.0.1:9", "--camera", video, "--controller", "nope",
               "--out", str(tmp_path / "fly")])
    err = capsys.readouterr().err
    ok = rc == 2 and _one_error_line(err) and "nope" in err and not (tmp_path / "fly").exists()
    if not ok:
        tally.broke("--out rule", f"fly --controller nope: rc {rc} {err[-200:]}")
    assert ok, err
