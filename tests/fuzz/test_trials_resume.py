"""trials.csv damaged in any way, then resumed: no trial lost, none duplicated, a corrupt row
reported, set aside and run again, and no damaged value accepted as a result."""

from __future__ import annotations

import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tagland.config.batch import BatchConfig
from tagland.experiments import store, trials_file
from tagland.experiments.plan import build_plan
from tests.experiments import batch_fakes
from tests.fuzz import tally

PLAN = build_plan(BatchConfig(trials=4), compare_flags=["profile=linear,table"], vary_flags=["rover_path=circle,line"])
TRIALS = PLAN.trials()
ORIGINAL = {t.trial_id: store.make_row(t, batch_fakes.raising(t.scenario) if t.index % 3 else batch_fakes.quick(t.scenario),
                                       None, PLAN) for t in TRIALS}


def _write_all(out: Path) -> None:
    with store.TrialStore(out, PLAN) as s:
        for t in TRIALS:
            s.append(ORIGINAL[t.trial_id])


def _cut(lines, r):
    i = r.randrange(len(lines))
    lines[i] = lines[i][: r.randrange(len(lines[i]) + 1)]


def _quote(lines, r):
    i = r.randrange(len(lines))
    j = r.randrange(len(lines[i]) + 1)
    lines[i] = lines[i][:j] + '"' + lines[i][j:]


def _extra(lines, r):
    lines[r.randrange(len(lines))] += ",extra"


def _summary(lines, r):
    i = r.randrange(1, len(lines))
    lines[i] = lines[i].rsplit(",", 1)[0] + ',"{not json"'


def _digit(lines, r):
    i = r.randrange(len(lines))
    digits = [k for k, c in enumerate(lines[i]) if c.isdigit()]
    if digits:
        k = r.choice(digits)
        lines[i] = lines[i][:k] + str((int(lines[i][k]) + 1) % 10) + lines[i][k + 1:]


EDITS = {
    "cut a line": _cut, "stray quote": _quote, "extra column": _extra, "summary not JSON": _summary,
    "a digit changed": _digit,
    "header deleted": lambda lines, r: lines.pop(0),
    "a line deleted": lambda lines, r: lines.pop(r.randrange(len(lines))),
    "a line doubled": lambda lines, r: lines.insert(r.randrange(len(lines)), r.choice(lines)),
    "lines swapped": lambda lines, r: r.shuffle(lines),
    "garbage line": lambda lines, r: lines.insert(r.randrange(len(lines) + 1), "\x00\xff,,\"'"),
    "blank line": lambda lines, r: lines.insert(r.randrange(len(lines) + 1), ""),
}


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(sorted(EDITS)), min_size=1, max_size=3), st.randoms(use_true_random=False),
       st.booleans(), st.integers(0, 2))
def test_any_damage_then_resume_loses_and_duplicates_nothing(edits, r, newline_at_end, cut_bytes):
    tally.tried("trials.csv resume")
    with tempfile.TemporaryDirectory() as d:
        out = Path(d)
        _write_all(out)
        path = out / store.TRIALS_CSV
        lines = path.read_text(encoding="utf-8").split("\n")[:-1]
        for name in edits:
            if lines:
                EDITS[name](lines, r)
        text = "\n".join(lines) + ("\n" if newline_at_end else "")
        data = text.encode("utf-8", "surrogateescape")
        path.write_bytes(data[: len(data) - cut_bytes] if cut_bytes and not newline_at_end else data)
        try:
            with store.TrialStore(out, PLAN) as s:  # the resume
                for row in store.read_rows(out):  # nothing damaged is taken for a result
                    if row["trial_id"] in ORIGINAL:
                        assert {k: row[k] for k in store.COPIES} == _typed_copy(ORIGINAL[row["trial_id"]]), row["trial_id"]
                for t in TRIALS:  # rerun what is missing
                    if t.trial_id not in s.done:
                        s.append(ORIGINAL[t.trial_id])
                repaired = s.repaired
            ids = [row["trial_id"] for row in store.read_rows(out) if row["trial_id"] in ORIGINAL]
            assert sorted(ids) == sorted(ORIGINAL), "a trial lost or duplicated"
            with store.TrialStore(out, PLAN) as s:  # and the file is clean now
                assert s.repaired is None and s.done >= set(ORIGINAL)
            if repaired and "corrupt" in repaired:
                assert (out / trials_file.CORRUPT_TXT).exists()  # the damaged lines are kept
        except Exception as exc:
            tally.broke("trials.csv resume", f"{edits}: {exc!r}")
            raise


def _typed_copy(row: dict) -> dict:
    """The COPIES cells of a row as they read back from the file."""
    return {k: trials_file.parse_cell(store._cell(row.get(k))) for k in store.COPIES}
