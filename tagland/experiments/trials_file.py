"""Reading OUT/trials.csv back, whatever happened to it: a kill, a full disk, a hand edit.

Each trial is one physical line (the store writes no newline inside a cell), so a damaged line
damages one trial only: a line cut short, a stray quote, a missing or extra column, a summary cell
that is not a JSON object, a missing header. `scan` sorts the lines into the good rows and the
corrupt ones with a reason; the store then rewrites the file with the good rows (keeping the
corrupt lines in `trials.corrupt.txt`, so nothing a user had is lost) and runs those trials again.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

CORRUPT_TXT = "trials.corrupt.txt"
TEXT_COLUMNS = ("trial_id", "arm", "summary", "error")


@dataclass
class Scan:
    header_ok: bool = True
    rows: list[dict[str, Any]] = field(default_factory=list)  # typed, first occurrence of each id
    raw: list[list[str]] = field(default_factory=list)  # the same rows as written (cells as text)
    corrupt: list[tuple[int, str, str]] = field(default_factory=list)  # (line number, reason, the line)
    duplicates: int = 0

    @property
    def clean(self) -> bool:
        return self.header_ok and not self.corrupt and not self.duplicates


def parse_cell(text: str) -> Any:
    """CSV text back to a value: '' -> None, true/false -> bool, numbers -> int/float, else the text."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _typed(cells: list[str], columns: list[str], copies: tuple[str, ...]) -> dict[str, Any]:
    """The row of `cells`, or ValueError saying what is wrong with it. The `copies` columns repeat
    the summary's values: a row whose copy disagrees with its summary was damaged."""
    if len(cells) != len(columns):
        raise ValueError(f"{len(cells)} fields, expected {len(columns)}")
    row = {k: (v if k in TEXT_COLUMNS else parse_cell(v)) for k, v in zip(columns, cells)}
    if not row["trial_id"]:
        raise ValueError("no trial id")
    try:
        summary = json.loads(row["summary"]) if row["summary"] else {}
    except ValueError:
        raise ValueError("the summary cell is not JSON") from None
    if not isinstance(summary, dict):
        raise ValueError("the summary cell is not a JSON object")
    row["summary"] = summary
    row["error"] = row["error"] or None
    for key in copies:
        if key in row and not (row["error"] and key == "outcome") and row[key] != summary.get(key, row[key] if key == "seed" else None):
            raise ValueError(f"{key} {row[key]!r} disagrees with the summary cell")
    return row


def scan(path: Path, columns: list[str], copies: tuple[str, ...] = (),
         belongs: Callable[[dict[str, Any]], str | None] | None = None) -> Scan:
    """Sort the lines of `path`; `belongs(row)` may name what makes a row foreign to the batch."""
    out = Scan()
    if not path.exists():
        return out
    text = path.read_bytes().decode("utf-8", errors="replace")
    lines = text.split("\n")
    cut = lines.pop()  # after the last newline: '' unless a write was cut short
    seen: set[str] = set()
    first = True
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            cells = next(csv.reader([line], strict=True))
        except (csv.Error, StopIteration) as exc:
            out.corrupt.append((number, f"not CSV ({exc})", line))
            first = False
            continue
        if first and cells != columns:
            first = out.header_ok = False  # a header deleted or edited: the columns are known from batch.json
            if cells and cells[0] == "trial_id":
                continue
        elif cells == columns:
            first = False
            continue  # a second header (two files joined by hand)
        try:
            row = _typed(cells, columns, copies)
            why = belongs(row) if belongs else None
            if why:
                raise ValueError(why)
        except ValueError as exc:
            out.corrupt.append((number, str(exc), line))
            continue
        if row["trial_id"] in seen:
            out.duplicates += 1
            continue
        seen.add(row["trial_id"])
        out.rows.append(row)
        out.raw.append(cells)
    if cut.strip():
        out.corrupt.append((len(lines) + 1, "cut short (no newline: a write was interrupted)", cut))
    return out


def describe(s: Scan, path: Path) -> str:
    """One warning line for a repaired file."""
    parts = []
    if not s.header_ok:
        parts.append("its header was missing or wrong")
    if s.corrupt:
        shown = "; ".join(f"line {n}: {why}" for n, why, _ in s.corrupt[:3])
        parts.append(f"{len(s.corrupt)} corrupt rows ({shown}{'; ...' if len(s.corrupt) > 3 else ''}) "
                     f"moved to {CORRUPT_TXT}, their trials run again")
    if s.duplicates:
        parts.append(f"{s.duplicates} duplicate rows dropped (the first of each trial kept)")
    return f"{path}: repaired: " + ", ".join(parts)
