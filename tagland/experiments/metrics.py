"""Figures of a batch: success rate with its 95 % Wilson interval, touchdown offset, time to land.

Success = outcome `landed` (on the deck). The touchdown offset (horizontal distance from the
board centre at touchdown) is summarised over every trial that touched down, on the deck or
not, so a miss next to the deck counts against the offset too; time to land is over successes.
Rows are the typed rows of `store.read_rows`.
"""

from __future__ import annotations

import math
from collections import Counter
from typing import Any, Iterable

import numpy as np

SUCCESS = "landed"
Z95 = 1.959963984540054
MAX_SPEED_GROUPS = 12  # more distinct rover speeds than this (a sampled range) are binned


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion; (0, 1) when n == 0."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    lo = 0.0 if successes == 0 else max(0.0, centre - half)  # exact ends: no 1e-17 rounding above 0/n
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return (lo, hi)


def _finite(values: Iterable[Any]) -> np.ndarray:
    xs = [float(v) for v in values if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)]
    return np.asarray(xs, dtype=float)


def _stats(xs: np.ndarray, which: tuple[str, ...]) -> dict[str, Any]:
    out: dict[str, Any] = {"n": int(xs.size)}
    for name in which:
        if xs.size == 0:
            out[name] = None
        elif name == "median":
            out[name] = float(np.median(xs))
        elif name == "p95":
            out[name] = float(np.percentile(xs, 95))
        elif name == "max":
            out[name] = float(np.max(xs))
        elif name == "mean":
            out[name] = float(np.mean(xs))
    return out


def summarize(rows: list[dict[str, Any]]) -> dict[str, Any]:
    n = len(rows)
    wins = sum(1 for r in rows if r.get("outcome") == SUCCESS)
    lo, hi = wilson(wins, n)
    landed = [r for r in rows if r.get("outcome") == SUCCESS]
    return {
        "trials": n,
        "successes": wins,
        "success_rate": wins / n if n else None,
        "success_rate_ci95": [lo, hi],
        "touchdown_offset_m": _stats(_finite(r.get("touchdown_offset_m") for r in rows), ("median", "p95", "max")),
        "time_to_land_s": _stats(_finite(r.get("time_to_land_s") for r in landed), ("median", "p95")),
        "outcomes": dict(sorted(Counter(str(r.get("outcome")) for r in rows).items())),
        "wall_time_s": _stats(_finite(r.get("wall_time_s") for r in rows), ("median", "mean")),
    }


def speed_groups(speeds: list[float]) -> list[tuple[float, float, float]]:
    """(label, lo, hi) groups of rover speed: each distinct value, or ~10 equal bins for a sampled range."""
    distinct = sorted(set(round(s, 6) for s in speeds))
    if len(distinct) <= MAX_SPEED_GROUPS:
        return [(s, s, s) for s in distinct]
    lo, hi = distinct[0], distinct[-1]
    edges = np.linspace(lo, hi, 11)
    return [(float((a + b) / 2), float(a), float(b)) for a, b in zip(edges[:-1], edges[1:])]


def _in_group(speed: float, lo: float, hi: float, last: bool) -> bool:
    s = round(speed, 6)
    return lo <= s <= hi if (lo == hi or last) else lo <= s < hi


def by_speed(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    speeds = [float(r["rover_speed"]) for r in rows if r.get("rover_speed") is not None]
    groups = speed_groups(speeds)
    out = []
    for k, (label, lo, hi) in enumerate(groups):
        members = [r for r in rows if r.get("rover_speed") is not None and _in_group(float(r["rover_speed"]), lo, hi, k == len(groups) - 1)]
        if members:
            entry = {"rover_speed": label, **summarize(members)}
            if lo != hi:
                entry["rover_speed_range"] = [lo, hi]
            out.append(entry)
    return out


def batch_summary(rows: list[dict[str, Any]], arms: list[str], series: dict[str, str] | None = None) -> dict[str, Any]:
    """Overall figures, then per compare arm (in plan order) and per rover speed within each series.

    `series` maps an arm to its curve (the arm without rover_speed when rover speed is a compare
    key, so `--compare profile=linear,table --compare rover_speed=1,2` gives two curves of two
    speeds each); by default every arm is its own series.
    """
    series = series or {a: a for a in arms}
    per_arm = {a: [r for r in rows if r.get("arm") == a] for a in arms}
    curves = list(dict.fromkeys(series[a] for a in arms))
    per_series = {c: [r for a in arms if series[a] == c for r in per_arm[a]] for c in curves}
    return {
        **summarize(rows),
        "arms": {a: summarize(rs) for a, rs in per_arm.items()},
        "by_speed": {c: by_speed(rs) for c, rs in per_series.items()},
    }
