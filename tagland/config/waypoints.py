"""A recorded rover track: `rover_waypoints = "FILE.csv"` with columns `t,north,east` (optionally `yaw_deg`).

t in seconds since the flight began, strictly increasing, at least two rows; north/east in metres
(world NED, from home); yaw_deg the deck's heading (degrees from north). A relative path is
relative to the working directory; the scenario stores it resolved (absolute), once, where it is
validated, so batch workers read the same file. The file is read through the one file boundary
(`tagland.config.files`: a regular file, at most 8 MiB and 200,000 rows). The track stays within
`AREA_M` of home and never moves faster than `MAX_ROVER_SPEED_M_S` between two rows, the bounds
every other rover path has (a row at 1e308 m was accepted once and left MuJoCo unstable, the run
recorded as a crash). Problems raise ValueError with one line naming the file.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

from tagland.config.files import read_user_text
from tagland.errors import UserError

MAX_ROWS = 200_000  # a 10 Hz track of 5.5 h
MAX_BYTES = 8 << 20  # 8 MiB: 200,000 rows of t,north,east,yaw_deg
# Positions stay within this of home (m): the physics integrates in float64 metres around the origin.
AREA_M = 1000.0
MAX_ROVER_SPEED_M_S = 30.0  # the fastest deck any scenario drives (rover_speed's bound)


@dataclass(frozen=True)
class Waypoints:
    t: tuple[float, ...]
    north: tuple[float, ...]
    east: tuple[float, ...]
    yaw_deg: tuple[float, ...] | None


def load_waypoints(path: str | Path) -> Waypoints:
    p = Path(path)
    try:  # the one file boundary: a regular file, bounded size, UTF-8, never blocking on a FIFO
        text = read_user_text(p, "CSV file", max_bytes=MAX_BYTES)
    except UserError as exc:
        raise ValueError(str(exc)) from None
    try:
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        raise ValueError(f"{p}: not a CSV file ({exc})") from None
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows:
        raise ValueError(f"{p}: empty (needs a header t,north,east and at least two rows)")
    head = [c.strip() for c in rows[0]]
    missing = [c for c in ("t", "north", "east") if c not in head]
    if missing:
        raise ValueError(f"{p}: the header needs columns t,north,east (optionally yaw_deg); missing {','.join(missing)}")
    body = rows[1:]
    if len(body) < 2:
        raise ValueError(f"{p}: {len(body)} row(s); a track needs at least two")
    if len(body) > MAX_ROWS:
        raise ValueError(f"{p}: more than {MAX_ROWS} rows")
    cols = {name: head.index(name) for name in ("t", "north", "east", "yaw_deg") if name in head}
    out: dict[str, list[float]] = {name: [] for name in cols}
    for line, r in enumerate(body, start=2):
        for name, i in cols.items():
            try:
                v = float(r[i])
            except (IndexError, ValueError):
                raise ValueError(f"{p}: line {line}: '{name}' is not a number") from None
            if not math.isfinite(v):
                raise ValueError(f"{p}: line {line}: '{name}' is not finite")
            out[name].append(v)
    t = out["t"]
    for line, (a, b) in enumerate(zip(t, t[1:]), start=3):
        if b <= a:
            raise ValueError(f"{p}: line {line}: t is not sorted (t must strictly increase: {a:g} then {b:g})")
    n, e = out["north"], out["east"]
    for line, (x, y) in enumerate(zip(n, e), start=2):
        if max(abs(x), abs(y)) > AREA_M:
            raise ValueError(f"{p}: line {line}: ({x:g}, {y:g}) m is beyond {AREA_M:g} m of home")
    for i in range(1, len(t)):  # row i is on line i + 2 (after the header)
        speed = math.hypot(n[i] - n[i - 1], e[i] - e[i - 1]) / (t[i] - t[i - 1])
        if speed > MAX_ROVER_SPEED_M_S:
            raise ValueError(f"{p}: line {i + 2}: the rover would move at {speed:.3g} m/s from the row before "
                             f"(at most {MAX_ROVER_SPEED_M_S:g})")
    return Waypoints(tuple(t), tuple(out["north"]), tuple(out["east"]),
                     tuple(out["yaw_deg"]) if "yaw_deg" in out else None)
