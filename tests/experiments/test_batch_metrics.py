"""Batch figures: Wilson interval, offset/time statistics, grouping per arm and rover speed."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tagland.experiments import metrics


@pytest.mark.parametrize(
    "k, n, lo, hi",
    [(0, 10, 0.0, 0.27753), (10, 10, 0.72247, 1.0), (50, 100, 0.40383, 0.59617), (199, 200, 0.97219, 0.99912)],
)
def test_wilson_matches_the_closed_form(k, n, lo, hi):
    got = metrics.wilson(k, n)
    assert got == pytest.approx((lo, hi), abs=1e-4)


@given(n=st.integers(1, 5000), data=st.data())
def test_wilson_contains_the_estimate_and_narrows_with_n(n, data):
    k = data.draw(st.integers(0, n))
    lo, hi = metrics.wilson(k, n)
    assert 0.0 <= lo <= k / n <= hi <= 1.0
    lo4, hi4 = metrics.wilson(4 * k, 4 * n)
    assert hi4 - lo4 < hi - lo + 1e-12


def _rows():
    rows = []
    for i in range(20):
        landed = i % 5 != 0
        rows.append({"arm": "a" if i < 10 else "b", "rover_speed": float(1 + i % 2), "outcome": "landed" if landed else "missed",
                     "touchdown_offset_m": i / 10, "time_to_land_s": 10.0 + i if landed else None, "wall_time_s": 1.0})
    rows.append({"arm": "b", "rover_speed": 1.0, "outcome": "error", "touchdown_offset_m": None, "time_to_land_s": None,
                 "wall_time_s": 0.1})
    return rows


def test_summary_counts_offsets_and_times():
    rows = _rows()
    s = metrics.summarize(rows)
    assert s["trials"] == 21 and s["successes"] == 16
    assert s["success_rate"] == pytest.approx(16 / 21)
    assert s["outcomes"] == {"error": 1, "landed": 16, "missed": 4}
    offsets = np.arange(20) / 10
    assert s["touchdown_offset_m"]["median"] == pytest.approx(np.median(offsets))
    assert s["touchdown_offset_m"]["p95"] == pytest.approx(np.percentile(offsets, 95))
    assert s["touchdown_offset_m"]["max"] == pytest.approx(1.9) and s["touchdown_offset_m"]["n"] == 20
    times = [10.0 + i for i in range(20) if i % 5]
    assert s["time_to_land_s"]["median"] == pytest.approx(np.median(times)) and s["time_to_land_s"]["n"] == 16


def test_groups_per_arm_and_speed():
    doc = metrics.batch_summary(_rows(), ["a", "b"])
    assert doc["arms"]["a"]["trials"] == 10 and doc["arms"]["b"]["trials"] == 11
    speeds = doc["by_speed"]["b"]
    assert [g["rover_speed"] for g in speeds] == [1.0, 2.0]
    assert sum(g["trials"] for g in speeds) == 11
    assert sum(g["successes"] for g in doc["by_speed"]["a"]) == doc["arms"]["a"]["successes"]


def test_a_sampled_speed_range_is_binned_and_every_trial_counted():
    rng = np.random.default_rng(1)
    rows = [{"arm": "all", "rover_speed": float(v), "outcome": "landed"} for v in rng.uniform(0.5, 5, 300)]
    groups = metrics.by_speed(rows)
    assert len(groups) == 10 and sum(g["trials"] for g in groups) == 300
    assert all(g["rover_speed_range"][0] <= g["rover_speed"] <= g["rover_speed_range"][1] for g in groups)


def test_empty_input_has_no_figures_but_does_not_fail():
    s = metrics.summarize([])
    assert s["trials"] == 0 and s["success_rate"] is None and s["touchdown_offset_m"]["median"] is None
    assert math.isclose(s["success_rate_ci95"][1], 1.0)
