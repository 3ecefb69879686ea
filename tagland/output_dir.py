"""Output directories that are never half-written: checked before a run, staged, then published.

A run's outputs are written into a hidden staging directory beside the requested one and moved
into place in one rename when the run ends, so a failed or interrupted run leaves nothing under
the requested name (unless the caller chooses to `publish` what it has, as `fly` does with the
log of a flight that stopped).
"""

from __future__ import annotations

import contextlib
import glob
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path

from tagland.errors import UserError


# What a run leaves in its directory -> whose run it is (for the refusal message).
RUN_FILES = {"batch.json": "a tagland batch", "trials.csv": "a tagland batch", "summary.json": "a tagland sim or fly run"}
# A batch's flock file, created before its batch.json: a batch stopped between the two (a signal
# 0.6 s in, found by the fuzz suite) left only this, and its rerun was refused. A resuming command
# (the batch) ignores it; another batch still holding it is caught by the flock itself
# (experiments/store.py). Other commands still see it: their outputs are renamed into place,
# which needs an empty directory.
BOOKKEEPING = frozenset({".lock"})


def check_out_dir(out_dir: str | Path, resume: str | None = None) -> Path:
    """Fail before anything runs if `out_dir` cannot be created (UserError naming it).

    The one `--out` rule of every command: the directory must be new or empty, so a command never
    writes into a directory that holds another command's run (or anything else). The only
    exception is a command's own run to resume: with `resume="batch.json"` a directory holding
    that file is accepted (the batch then checks it is the same batch). Probes the nearest
    existing ancestor by creating (and removing) a temporary directory in it, which also catches
    what permission bits do not show (root on a read-only or virtual file system).
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise UserError(f"--out {out_dir}: exists and is not a directory")
    if out_dir.is_dir():
        try:
            names = {p.name for p in out_dir.iterdir()} - (BOOKKEEPING if resume else frozenset())
        except OSError as exc:
            raise UserError(f"--out {out_dir}: cannot read it ({_why(exc)})") from None
        if names and not (resume and resume in names):
            holds = next((who for name, who in RUN_FILES.items() if name in names), None)
            raise UserError(f"--out {out_dir}: " + (f"holds {holds}; use a new directory" if holds
                                                    else "exists and is not an empty directory"))
    probe = out_dir
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise UserError(f"--out {out_dir}: {probe} is not a directory")
    try:
        with _signals_held():  # a stop between the two calls would leave the probe behind
            os.rmdir(tempfile.mkdtemp(prefix=".tagland-probe-", dir=probe))
    except OSError as exc:
        raise UserError(f"--out {out_dir}: cannot write in {probe} ({_why(exc)})") from None
    return out_dir


def _why(exc: OSError) -> str:
    return exc.strerror or exc.__class__.__name__


def write_file_atomic(path: str | Path, write: Callable[[Path], None]) -> Path:
    """`write(tmp)` into a hidden file beside `path`, then rename it into place: a reader never
    sees half a file, and a failure (a full disk, a signal) leaves neither the file nor the
    temporary one. OSError becomes one UserError line naming `path`."""
    path = Path(path)
    parent = path.parent
    if path.is_dir():
        raise UserError(f"{path}: is a directory")
    if not parent.is_dir():
        raise UserError(f"{path}: directory {parent} does not exist")
    try:
        fd, name = tempfile.mkstemp(prefix=f".{path.stem}.partial-", suffix=path.suffix, dir=parent)
        os.close(fd)
    except OSError as exc:
        raise UserError(f"{path}: cannot write in {parent} ({_why(exc)})") from None
    tmp = Path(name)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600
        os.replace(tmp, path)
    except Exception as exc:  # noqa: BLE001 -- a library may fail again while handling a write error
        cause = _os_error_in(exc)
        if cause is None:
            raise
        raise UserError(f"{path}: cannot write ({_why(cause)})") from None
    finally:
        with _signals_held():
            tmp.unlink(missing_ok=True)
    return path


def _os_error_in(exc: BaseException | None) -> OSError | None:
    """The OSError `exc` is, or was raised while handling (matplotlib's PDF writer on a full disk)."""
    for _ in range(10):
        if exc is None or isinstance(exc, OSError):
            return exc
        exc = exc.__context__
    return None


def write_text_atomic(path: str | Path, text: str) -> Path:
    return write_file_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


@contextlib.contextmanager
def _signals_held():
    """Hold SIGINT/SIGTERM/SIGHUP while cleaning up, so a second signal cannot leave half of it; a stop that
    came meanwhile is raised again on the way out.

    Not by the thread's signal mask: a signal sent to the process reaches any thread that does not block
    it (a served vehicle's link threads, MAVSDK's), and CPython then runs the handler in the main thread
    all the same. So the handlers themselves are swapped for one that only records. Only the main thread
    runs handlers: elsewhere nothing can interrupt the clean-up."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    came: list[int] = []
    previous = {}
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(sig) is not None:  # (None: a handler not set from Python, left alone)
            previous[sig] = signal.signal(sig, lambda signum, frame: came.append(signum))
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        for signum in dict.fromkeys(came):
            signal.raise_signal(signum)


def _staging_prefix(out_dir: Path) -> str:
    # The process id in the name: `discard_staged` finds this process's staging directory even when a
    # stop landed between mkdtemp and the caller holding its name (seen under load: a SIGTERM just
    # after an import left `.run.partial-*` behind).
    return f".{out_dir.name}.partial-{os.getpid()}-"


def make_staging_dir(out_dir: Path) -> Path:
    """A new hidden directory beside `out_dir`, with the permissions of an ordinary directory."""
    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=_staging_prefix(out_dir), dir=out_dir.parent))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)  # mkdtemp makes it 0700
    except OSError as exc:
        raise UserError(f"--out {out_dir}: cannot create it ({_why(exc)})") from None
    return tmp


def publish(staging: Path, out_dir: Path) -> None:
    """Move the staged outputs into place under `out_dir` (checked new or empty before the run)."""
    if out_dir.exists():
        out_dir.rmdir()
    os.replace(staging, out_dir)


def discard_staged(out_dir: Path) -> None:
    """Remove what this process staged for `out_dir` and did not publish (nothing, once published)."""
    with _signals_held():
        for staging in out_dir.parent.glob(glob.escape(_staging_prefix(out_dir)) + "*"):
            shutil.rmtree(staging, ignore_errors=True)
