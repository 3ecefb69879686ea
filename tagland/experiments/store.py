"""OUT/trials.csv: one row per finished trial, appended and flushed as each one completes.

The file is the batch's only state. On open the store reads the trial ids already present (a
rerun skips them), repairs what a kill or an edit damaged (a line cut short, a corrupt row, a lost
header: see `trials_file`; those trials run again), and refuses an OUT that holds a
different batch (OUT/batch.json keeps the plan's fingerprint) or that another batch is writing
(an flock on OUT/.lock). A trial id is never written twice.

Its columns (`columns_for`): trial_id, arm, index, seed, the plan's varied keys as each trial flew them,
RESULT_COLUMNS (copies of the summary's fields), worker (WORKER), error, and summary (the whole summary as JSON).
A directory begun before the worker column keeps its own columns when resumed (`legacy_columns`).
"""

from __future__ import annotations

import csv
import fcntl
import hashlib
import io
import json
import math
import os
from pathlib import Path
from typing import Any

from tagland import __version__
from tagland.errors import UserError
from tagland.experiments import trials_file
from tagland.experiments.plan import Plan, Trial
from tagland.output_dir import check_out_dir, write_file_atomic, write_text_atomic

TRIALS_CSV = "trials.csv"
BATCH_JSON = "batch.json"

# Summary fields of `tagland.sim.runner.simulate` that get their own column (the whole summary is
# kept as JSON in the `summary` column too, so nothing the simulator reports is lost).
RESULT_COLUMNS = [
    "outcome",
    "landed_on_deck",
    "touchdown_offset_m",
    "time_to_land_s",
    "flight_time_s",
    "max_tilt_deg",
    "sim_time_s",
    "wall_time_s",
    "real_time_factor",
]
# HOST:PID of the process that flew the trial (execution.worker_name): on a cluster, the machine to look at when one
# worker's trials fail or run slow. Not part of the simulator's summary.
WORKER = "worker"
COPIES = ("seed", *RESULT_COLUMNS)  # columns that repeat the summary's values (checked when read back)
ERROR_OUTCOME = "error"  # the trial function raised: a bug, recorded (and counted a failure), not retried


def code_digest() -> str:
    """Digest of tagland's own source: a resumed batch warns when the code changed under it."""
    import tagland

    root = Path(tagland.__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def columns_for(plan: Plan) -> list[str]:
    return ["trial_id", "arm", "index", "seed", *plan.varied_keys, *RESULT_COLUMNS, WORKER, "error", "summary"]


def legacy_columns(plan: Plan) -> list[str]:
    """The columns of a batch directory begun before the worker column was added (its batch.json lists them)."""
    return [c for c in columns_for(plan) if c != WORKER]


def _jsonable(value: Any) -> Any:
    """numpy scalars/arrays and tuples -> plain JSON values; NaN/inf -> None."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    return str(value)


def make_row(trial: Trial, summary: dict[str, Any] | None, error: str | None, plan: Plan,
             worker: str | None = None) -> dict[str, Any]:
    summary = _jsonable(summary or {})
    row: dict[str, Any] = {"trial_id": trial.trial_id, "arm": trial.arm, "index": trial.index, "seed": trial.scenario["seed"]}
    for key in plan.varied_keys:
        row[key] = _value(trial.scenario, key)
    for key in RESULT_COLUMNS:
        row[key] = summary.get(key)
    if error is not None:
        row["outcome"] = ERROR_OUTCOME
    row[WORKER] = worker
    row["error"] = error
    row["summary"] = json.dumps(summary, sort_keys=True)
    return row


def _value(scenario: dict[str, Any], key: str) -> Any:
    """The trial's `key` as it flew: its own, else its preset's, else the default (a highway batch's rover
    speed is the preset's 8 m/s, not the paper's 1 m/s: the by-speed groups read this column)."""
    from tagland.config.scenario import ScenarioConfig
    from tagland.config.scenario_presets import preset_keys

    if key in scenario:
        return scenario[key]
    try:
        preset = preset_keys(scenario["preset"]) if scenario.get("preset") else {}
    except ValueError:  # an unknown preset: the trial's own validation names it (its error column)
        preset = {}
    return preset.get(key, ScenarioConfig.model_fields[key].default)


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    # one trial, one line: a newline inside a cell (a traceback) would let one damaged line
    # take the next trial with it when the file is read back
    return str(value).replace("\r\n", " | ").replace("\n", " | ").replace("\r", " | ")


class TrialStore:
    """Append-only trial log of one batch directory. Use as a context manager (holds the lock)."""

    def __init__(self, out_dir: str | Path, plan: Plan):
        self.out = Path(out_dir)
        self.plan = plan
        self.columns = columns_for(plan)
        self.done: set[str] = set()
        self.code_changed = False  # resumed with a different tagland source than the batch began with
        self.repaired: str | None = None  # what was wrong with trials.csv when it was opened, if anything
        self._arms = {a.label for a in plan.arms}
        self._file: io.TextIOWrapper | None = None
        self._lock: io.TextIOWrapper | None = None

    # --- lifecycle ---
    def __enter__(self) -> "TrialStore":
        check_out_dir(self.out, resume=BATCH_JSON)  # new, empty, or this batch's own directory
        try:
            self.out.mkdir(parents=True, exist_ok=True)
        except (FileExistsError, NotADirectoryError):
            raise UserError(f"{self.out}: exists and is not a directory") from None
        except OSError as exc:
            raise UserError(f"{self.out}: cannot create ({exc.strerror})") from None
        self._lock = open(self.out / ".lock", "w")
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._lock.close()
            raise UserError(f"{self.out}: another tagland batch is writing to this directory") from None
        self._check_batch_json()
        path = self.out / TRIALS_CSV
        found = trials_file.scan(path, self.columns, COPIES, self._foreign)
        if not found.clean:  # keep the good rows, set the corrupt lines aside; their trials run again
            self.repaired = trials_file.describe(found, path)
            self._set_aside(found)
        self.done = {r["trial_id"] for r in found.rows}
        new = not path.exists() or path.stat().st_size == 0
        self._file = open(path, "a", newline="", encoding="utf-8")
        self._writer = csv.DictWriter(self._file, fieldnames=self.columns)
        if new:
            self._writer.writeheader()
            self._flush()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._file is not None:
            self._file.close()
        if self._lock is not None:
            self._lock.close()  # releases the flock

    # --- writing ---
    def append(self, row: dict[str, Any]) -> bool:
        """Write one finished trial now (flushed to the OS and fsynced); False if its id is already there."""
        if row["trial_id"] in self.done:
            return False
        self._writer.writerow({c: _cell(row.get(c)) for c in self.columns})
        self._flush()
        self.done.add(row["trial_id"])
        return True

    def _flush(self) -> None:
        self._file.flush()
        os.fsync(self._file.fileno())

    # --- the batch's identity ---
    def _check_batch_json(self) -> None:
        path = self.out / BATCH_JSON
        mine = {"fingerprint": self.plan.fingerprint(), "columns": self.columns}
        if path.exists():
            try:
                theirs = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                raise UserError(f"{path}: unreadable; not a tagland batch directory?") from None
            if theirs.get("columns") == legacy_columns(self.plan):
                self.columns = theirs["columns"]  # begun before the worker column: its rows go on without one
            if theirs.get("fingerprint") != mine["fingerprint"] or theirs.get("columns") != self.columns:
                raise UserError(
                    f"{self.out}: holds a different batch (scenario, --vary, --compare or --seed differ); "
                    "use a new --out, or the same flags to resume"
                )
            self.code_changed = theirs.get("code") != code_digest()
            return
        if (self.out / TRIALS_CSV).exists():
            raise UserError(f"{self.out}: has {TRIALS_CSV} but no {BATCH_JSON}; not a tagland batch directory")
        doc = {**mine, "definition": self.plan.definition(), "tagland_version": __version__, "code": code_digest()}
        write_text_atomic(path, json.dumps(_jsonable(doc), indent=2, sort_keys=True) + "\n")

    def _foreign(self, row: dict[str, Any]) -> str | None:
        """Why a row read back cannot be a trial of this plan (its id, arm, index and seed agree)."""
        from tagland.experiments.distributions import trial_seed

        index, arm = row.get("index"), row.get("arm")
        if arm not in self._arms or not isinstance(index, int) or isinstance(index, bool) or index < 0:
            return "not a trial of this batch (arm or index)"
        if row["trial_id"] != f"{arm}/{index}" or row.get("seed") != trial_seed(self.plan.base_seed, index):
            return "trial id, arm, index and seed disagree"
        return None

    def _set_aside(self, found: trials_file.Scan) -> None:
        if found.corrupt:
            with open(self.out / trials_file.CORRUPT_TXT, "a", encoding="utf-8") as f:
                for number, why, line in found.corrupt:
                    f.write(f"# line {number}: {why}\n{line}\n")
                f.flush()
                os.fsync(f.fileno())

        def write(tmp: Path) -> None:
            with open(tmp, "w", newline="", encoding="utf-8") as f:
                w = csv.writer(f)
                w.writerow(self.columns)
                w.writerows(found.raw)
                f.flush()
                os.fsync(f.fileno())

        write_file_atomic(self.out / TRIALS_CSV, write)


def read_rows(out_dir: str | Path) -> list[dict[str, Any]]:
    """The finished trials of a batch directory, typed, first occurrence of each id only (corrupt
    lines are skipped: the store sets them aside and re-runs them when it opens the directory)."""
    out = Path(out_dir)
    try:
        columns = json.loads((out / BATCH_JSON).read_text(encoding="utf-8"))["columns"]
    except (OSError, ValueError, KeyError, TypeError):
        return []
    return trials_file.scan(out / TRIALS_CSV, columns, COPIES).rows
