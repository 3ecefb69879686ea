"""A stop signal becomes a KeyboardInterrupt at a known place: never inside an import (where a C
extension's init turns it into `ImportError: initialization failed`), never outside the command's try."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tagland import stop_signals
from tagland.stop_signals import Phase

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def taken_over():
    previous = stop_signals.install(Phase.BETWEEN)
    if signal.getsignal(signal.SIGINT) is not stop_signals.stop:
        stop_signals.restore(previous)
        pytest.skip("this test host keeps SIGINT for itself")
    yield
    stop_signals.restore(previous)


def _module_that_signals_itself(tmp_path: Path, name: str, sig: int) -> None:
    """The signal lands mid-import; the import then goes on for ~0.2 s and, as a pybind11 module's
    init does (MuJoCo's), turns an exception raised in it into an ImportError."""
    (tmp_path / f"{name}.py").write_text(
        f"import os, time\ntry:\n    os.kill(os.getpid(), {int(sig)})\n    for _ in range(200):\n        time.sleep(0.001)\n"
        "except BaseException as exc:\n    raise ImportError('initialization failed') from exc\nDONE = True\n")


def test_a_stop_during_an_import_waits_for_the_import(tmp_path, monkeypatch, taken_over):
    _module_that_signals_itself(tmp_path, "stopmod_a", signal.SIGINT)
    monkeypatch.syspath_prepend(str(tmp_path))
    reached = []
    with pytest.raises(KeyboardInterrupt):
        with stop_signals.armed():
            import stopmod_a  # noqa: F401
            reached.append("imported")
            time.sleep(5)  # the held stop is delivered again here
    assert reached == ["imported"] and sys.modules["stopmod_a"].DONE


def test_a_stop_outside_the_try_is_held_for_it(taken_over):
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.1)  # handled now (BETWEEN): nothing raised
    with pytest.raises(KeyboardInterrupt):
        with stop_signals.armed():
            pytest.fail("the held stop must be raised on entry")  # pragma: no cover


def test_restore_hands_back_a_stop_still_held():
    previous = stop_signals.install(Phase.BETWEEN)
    if signal.SIGINT not in previous:
        stop_signals.restore(previous)
        pytest.skip("this test host keeps SIGINT for itself")
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.1)
    assert stop_signals.restore(previous) == signal.SIGINT
    assert signal.getsignal(signal.SIGINT) is previous[signal.SIGINT]


def _sim_signalled_mid_import(tmp_path: Path, sig: int, disposition, *flags: str) -> subprocess.CompletedProcess:
    """`tagland sim --no-video FLAGS --out tmp_path/run` in a child process whose first step imports a module that
    signals the process with `sig`; the child starts with `sig` at `disposition`."""
    name = f"stopmod_cli_{int(sig)}"
    _module_that_signals_itself(tmp_path, name, sig)
    args = ["sim", "--no-video", *flags, "--out", str(tmp_path / "run")]
    code = (f"import sys; sys.path.insert(0, {str(tmp_path)!r}); from tagland.cli import main as m\n"
            f"import tagland.cli.sim as s\n"
            f"orig = s._run_with_progress\n"
            f"def run(*a, **k):\n    import {name}\n    return orig(*a, **k)\n"
            f"s._run_with_progress = run\n"
            f"sys.exit(m.main({args!r}))\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path,
                          env=env, preexec_fn=lambda: signal.signal(sig, disposition))


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_the_cli_stopped_mid_import_exits_quietly(tmp_path, sig):
    """The end-to-end case CI found: a stop while `tagland sim` imports MuJoCo. Here a module of the
    command's own imports signals the process mid-import; the command must end 130 (or 128 + n),
    one line at most, no traceback, nothing written."""
    # the child gets the signal's default disposition, as from a shell: a test run under `nohup` (this stop's CI
    # launches) passes SIGHUP on ignored, and then the command rightly runs on (the next test)
    r = _sim_signalled_mid_import(tmp_path, sig, signal.SIG_DFL)
    assert r.returncode in (130, 128 + sig), (r.returncode, r.stderr[-800:])
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) <= 1, r.stderr[-800:]
    assert not (tmp_path / "run").exists() and not [p for p in tmp_path.iterdir() if p.name.startswith(".run")]


def test_a_hangup_ignored_by_nohup_does_not_stop_the_cli(tmp_path):
    """`nohup tagland sim`: SIGHUP comes in ignored, and tagland leaves an ignored signal alone (it takes over only
    the stop signals still at their defaults), so a hangup mid-import does not stop the run."""
    r = _sim_signalled_mid_import(tmp_path, signal.SIGHUP, signal.SIG_IGN, "--max-duration", "3")
    assert r.returncode == 0, (r.returncode, r.stderr[-800:])
    assert (tmp_path / "run" / "summary.json").exists()


def test_a_stop_dropped_inside_a_ctypes_callback_is_raised_again_quietly(capsys):
    """numba's compiler calls llvmlite's object cache through a ctypes callback; a stop handled there raised a
    KeyboardInterrupt that ctypes printed as "Exception ignored" (a traceback) and dropped, and `tagland sim` ran on
    to exit 0 (the final CI of stop 25, a clean checkout compiling for seconds). check() raises it again."""
    import ctypes

    callback = ctypes.CFUNCTYPE(None)(lambda: stop_signals.stop(signal.SIGTERM, None))
    with pytest.raises(KeyboardInterrupt):
        with stop_signals.armed():
            callback()  # the KeyboardInterrupt inside is dropped by ctypes
            stop_signals.check()
    assert "Traceback" not in capsys.readouterr().err
    with stop_signals.armed():
        stop_signals.check()  # nothing pending: a new try starts clean


def test_a_stop_while_numba_compiles_waits_for_the_compiler(taken_over):
    """A stop inside numba's compiler (Python frames under numba/ or llvmlite/) is held like one inside an import:
    raised there, it was dropped by llvmlite's ctypes callbacks or printed by a half-built PassBuilder's __del__
    ('Exception ignored ... no attribute _as_parameter_'), and `tagland sim` ran on to exit 0 (two CI runs)."""
    scope = {}
    exec(compile("import os, signal, time\n"
                 "def compile_for_a_while(reached):\n"
                 "    os.kill(os.getpid(), signal.SIGTERM)\n"
                 "    for _ in range(100):\n"
                 "        time.sleep(0.001)\n"
                 "    reached.append('compiled')\n",
                 "/site-packages/numba/core/fake_compiler.py", "exec"), scope)
    reached = []
    with pytest.raises(KeyboardInterrupt):
        with stop_signals.armed():
            scope["compile_for_a_while"](reached)
            reached.append("returned")
            time.sleep(5)  # the held stop is delivered again here
    assert reached == ["compiled", "returned"]


def test_a_stop_dropped_after_the_flight_publishes_nothing(tmp_path, monkeypatch):
    """The last safe point before a run's outputs are renamed into place raises a dropped stop again."""
    import ctypes

    import tagland.flight.figures as figures
    from tagland.config.scenario import ScenarioConfig
    from tagland.sim.runner import simulate

    real = figures.write_figures

    def write_then_drop_a_stop(*a, **k):
        real(*a, **k)
        ctypes.CFUNCTYPE(None)(lambda: stop_signals.stop(signal.SIGTERM, None))()  # dropped by ctypes
    monkeypatch.setattr(figures, "write_figures", write_then_drop_a_stop)
    with pytest.raises(KeyboardInterrupt):
        with stop_signals.armed():
            simulate(ScenarioConfig(max_duration=1.0), tmp_path / "run", video=False)
    assert not (tmp_path / "run").exists() and not list(tmp_path.iterdir())
