"""The fuzz suite's count: every input a fuzz test tries, and every one that broke the promise.

The promise (README): bad input gives one line `tagland: error: ...` and exit status 2, or is
refused or handled as documented; nothing half-written, nothing a user ran lost, no hang, and the
MAVLink server never dies of what a client sends. A test calls `tried(area)` once per input and
`broke(area, why)` when that input broke it (and then fails); the session prints the totals.
"""

from __future__ import annotations

import json
import os
from collections import Counter

TRIED: Counter[str] = Counter()
BROKEN: dict[str, list[str]] = {}


def tried(area: str, n: int = 1) -> None:
    TRIED[area] += n


def broke(area: str, why: str) -> None:
    BROKEN.setdefault(area, []).append(why[:300])


def lines() -> list[str]:
    total, bad = sum(TRIED.values()), sum(len(v) for v in BROKEN.values())
    out = [f"fuzz suite: {total} inputs tried, {bad} broke the promise"]
    for area in sorted(TRIED):
        out.append(f"  {area}: {TRIED[area]} tried, {len(BROKEN.get(area, []))} broke")
    return out


def dump() -> None:
    """With TAGLAND_FUZZ_TALLY=FILE set, the counts also go to FILE as JSON (for the report)."""
    path = os.environ.get("TAGLAND_FUZZ_TALLY")
    if path:
        with open(path, "w") as f:
            json.dump({"tried": dict(TRIED), "broken": BROKEN}, f, indent=2)
