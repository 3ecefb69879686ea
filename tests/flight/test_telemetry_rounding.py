"""Telemetry rows rounded a column at a time (flight/record.py `_rounded_column`) are the cells round() gives one by
one, to the bit; and a stream that is read mid-flight still writes every row once, in order."""

from __future__ import annotations

import csv
import math
import struct

from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.flight.record import HEADER, StepRecord, Telemetry, _r, _rounded_column, row_of
from tagland.types import VehicleState


def _bits(cells):
    return [("f", struct.pack("<d", v)) if isinstance(v, float) else (type(v).__name__, v) for v in cells]


@st.composite
def _near_half(draw, nd):
    """x with x * 10**nd a half-integer, or a few ulps either side of one (round()'s hard cases)."""
    k = draw(st.integers(-10**7, 10**7))
    x = (k + 0.5) / 10.0 ** nd
    for _ in range(draw(st.integers(-3, 3)) % 4):
        x = math.nextafter(x, math.inf if draw(st.booleans()) else -math.inf)
    return x


def _cells(nd):
    return st.one_of(st.none(), st.floats(allow_nan=True, allow_infinity=True), st.floats(-1e4, 1e4),
                     st.floats(-1e-3, 1e-3), _near_half(nd), st.integers(-100, 100).map(lambda k: k / 32.0),
                     st.floats(1e5, 1e300), st.floats(-1e300, -1e5))


@settings(max_examples=300, deadline=None)
@given(st.data(), st.sampled_from([2, 3, 4]))
def test_a_column_rounds_as_round_does_cell_by_cell(data, nd):
    values = tuple(data.draw(st.lists(_cells(nd), max_size=40)))
    assert _bits(_rounded_column(values, nd)) == _bits([_r(x, nd) for x in values])


def test_a_stream_read_mid_flight_writes_every_row_once(tmp_path):
    telem = Telemetry(tmp_path / "telemetry.csv", flush_every=3)
    steps = [StepRecord(0.02 * k + 1e-9 * k, VehicleState(position_ned=(0.123456 * k, -0.00004, 1 / 32.0)))
             for k in range(8)]
    for step in steps[:4]:
        telem.record(step)
    assert len(list(csv.reader(open(tmp_path / "telemetry.csv")))) == 1 + 3  # the first three, flushed
    assert telem.rows == [row_of(s) for s in steps[:4]]
    for step in steps[4:]:
        telem.record(step)
    telem.close()
    rows = list(csv.reader(open(tmp_path / "telemetry.csv")))
    assert tuple(rows[0]) == HEADER and len(rows) == 1 + 8
    assert [r[HEADER.index("ap_e")] for r in rows[1:]] == ["-0.0"] * 8  # -0.00004 to 4 decimals, its sign kept
    assert [r[HEADER.index("ap_d")] for r in rows[1:]] == ["0.0312"] * 8  # 0.03125, a tie: half to even
