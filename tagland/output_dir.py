"""Output directories that are never half-written: checked before a run, staged, then published.

A run's outputs are written into a hidden staging directory beside the requested one and moved
into place in one rename when the run ends, so a failed or interrupted run leaves nothing under
the requested name (unless the caller chooses to `publish` what it has, as `fly` does with the
log of a flight that stopped).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from tagland.errors import UserError


def check_out_dir(out_dir: str | Path) -> Path:
    """Fail before anything runs if `out_dir` cannot be created (UserError naming it).

    The directory must be new or empty. Probes the nearest existing ancestor by creating (and
    removing) a temporary directory in it, which also catches what permission bits do not show
    (root on a read-only or virtual file system).
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and (not out_dir.is_dir() or any(out_dir.iterdir())):
        raise UserError(f"--out {out_dir}: exists and is not an empty directory")
    probe = out_dir.parent
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise UserError(f"--out {out_dir}: {probe} is not a directory")
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".tagland-probe-", dir=probe))
    except OSError as exc:
        raise UserError(f"--out {out_dir}: cannot write in {probe} ({exc.strerror or exc.__class__.__name__})") from None
    return out_dir


def make_staging_dir(out_dir: Path) -> Path:
    """A new hidden directory beside `out_dir`, with the permissions of an ordinary directory."""
    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.partial-", dir=out_dir.parent))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)  # mkdtemp makes it 0700
    except OSError as exc:
        raise UserError(f"--out {out_dir}: cannot create it ({exc.strerror or exc.__class__.__name__})") from None
    return tmp


def publish(staging: Path, out_dir: Path) -> None:
    """Move the staged outputs into place under `out_dir` (checked new or empty before the run)."""
    if out_dir.exists():
        out_dir.rmdir()
    os.replace(staging, out_dir)


def discard(staging: Path | None) -> None:
    if staging is not None:
        shutil.rmtree(staging, ignore_errors=True)
