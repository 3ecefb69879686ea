"""The one flight record: what a path knows at one instant, and the ONE telemetry schema.

Every `telemetry.csv` (`tagland sim`, `tagland sim --mavlink`, `tagland fly`) has the columns of
`COLUMNS`, in that order; a value a path cannot know is an empty cell. To add a column, add one
`Column` here (name, unit, what it is, how it is read from a `StepRecord`): every path writes it.

Which path knows what:
- `vehicle`: the autopilot's own report (every path; `ap_*`, `fc_mode`, `armed`, `landed`);
- `truth`: the simulator's ground truth (`tagland sim` and `sim --mavlink`; empty in `fly`):
  the vehicle, the rover's deck, the offset in the deck frame, the gear contacts;
- `setpoint`: what the pilot sent (`sim`, `fly`) or what the vehicle last received over MAVLink
  (`sim --mavlink`);
- `status`, `observation`: the pilot's decision and what it saw (`sim`, `fly`; empty in
  `sim --mavlink`, where the pilot runs in the companion);
- `world`: what the simulated world did (`tagland sim`; `tagland.sim.world_effects.WorldRow`): the
  newest frame the vision link delivered (its true capture time and latency, known only here) and
  the faults active.

Units: metres, m/s, degrees; positions and velocities world NED, attitude body FRD in world NED.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tagland.types import AttitudeSetpoint, Observation, PilotStatus, Setpoint, VehicleState


@dataclass(frozen=True)
class StepRecord:
    """One instant of a flight, on the path's clock (`t`, seconds).

    `truth` is the simulator's ground truth (`tagland.sim.world.Truth`): a different concept from
    `vehicle` (what the autopilot believes), and known only to the simulator's paths.
    """

    t: float
    vehicle: VehicleState | None = None
    setpoint: Setpoint | None = None
    status: PilotStatus | None = None
    observation: Observation | None = None
    truth: Any = None
    world: Any = None  # tagland.sim.world_effects.WorldRow (lockstep simulator only)


def _attitude_setpoint(s: StepRecord) -> AttitudeSetpoint | None:
    return s.setpoint if isinstance(s.setpoint, AttitudeSetpoint) else None


# Where a column reads from: each a part of the StepRecord, None when this path does not know it
# (then the column is an empty cell). A row fetches each source once.
SOURCES: dict[str, Callable[[StepRecord], Any]] = {
    "step": lambda s: s,
    "truth": lambda s: s.truth,
    "vehicle": lambda s: s.vehicle,
    "status": lambda s: s.status,
    "attitude_setpoint": _attitude_setpoint,
    "world": lambda s: s.world,
    "frame": lambda s: None if s.world is None else s.world.frame,
}
_SOURCE_NAMES = tuple(SOURCES)


@dataclass(frozen=True)
class Column:
    name: str
    unit: str
    doc: str
    source: str  # a key of SOURCES
    read: Callable[[Any], Any]  # the value from that source (never None); None: unknown -> empty cell
    digits: int | None = None  # a number, rounded to this many decimals (as round() does; not finite: empty)

    def value(self, step: StepRecord) -> Any:
        src = SOURCES[self.source](step)
        return None if src is None else _r(self.read(src), self.digits)


def _r(x, nd: int | None):
    """One cell as written: a number rounded to `nd` decimals (None if not finite), or as read (`nd` None)."""
    if x is None or nd is None:
        return x
    x = float(x)
    return round(x, nd) if x - x == 0.0 else None  # finite (inf - inf and nan - nan are nan)


def _degrees(x):
    return None if x is None else math.degrees(x)


def _ned(names: tuple[str, str, str], unit: str, doc: str, source: str, vector: Callable[[Any], Any]) -> tuple[Column, ...]:
    """The north, east and down columns of one NED vector: `doc` has a {} for the axis."""
    return tuple(Column(n, unit, doc.format(axis), source, lambda x, i=i: vector(x)[i], 4)
                 for i, (n, axis) in enumerate(zip(names, ("north", "east", "down"))))


def _euler(names: tuple[str, str, str], doc: str, source: str, angles: Callable[[Any], tuple]) -> tuple[Column, ...]:
    """Roll, pitch and yaw columns in degrees: `doc` has a {} for the angle's name."""
    return tuple(Column(n, "deg", doc.format(axis), source, lambda x, i=i: _degrees(angles(x)[i]), 3)
                 for i, (n, axis) in enumerate(zip(names, ("roll", "pitch", "yaw"))))


SETPOINT_KINDS = {"AttitudeSetpoint": "attitude", "HoldSetpoint": "hold", "TakeoffSetpoint": "takeoff",
                  "LandSetpoint": "land", "IdleSetpoint": "idle"}


def setpoint_kind(sp: Setpoint | None) -> str:
    return SETPOINT_KINDS.get(type(sp).__name__, "none")


def _frame_age(s: StepRecord):
    obs = s.observation
    return None if obs is None or obs.capture_time is None else s.t - obs.capture_time


def _cell(i: int) -> Callable[[PilotStatus], Any]:
    return lambda st: None if st.cell is None else st.cell[i]


COLUMNS: tuple[Column, ...] = (
    Column("t", "s", "time on the path's clock (simulated, or since the flight started)", "step", lambda s: s.t, 4),
    # ground truth of the vehicle (simulator only)
    *_ned(("n", "e", "d"), "m", "vehicle {}, truth", "truth", lambda tr: tr.pos_ned),
    *_ned(("vn", "ve", "vd"), "m/s", "vehicle velocity {}, truth", "truth", lambda tr: tr.vel_ned),
    *_euler(("roll_deg", "pitch_deg", "yaw_deg"), "{}, truth", "truth", lambda tr: tr.euler),
    # the rover's deck (simulator only)
    Column("rover_n", "m", "board centre north", "truth", lambda tr: tr.rover.north, 4),
    Column("rover_e", "m", "board centre east", "truth", lambda tr: tr.rover.east, 4),
    Column("rover_yaw_deg", "deg", "rover heading", "truth", lambda tr: _degrees(tr.rover.yaw), 3),
    Column("deck_down", "m", "NED down of the board's top centre (heave included)", "truth", lambda tr: tr.deck_down, 4),
    Column("height_above_deck", "m", "vehicle height above the deck top", "truth", lambda tr: tr.height_above_deck, 4),
    Column("offset_x", "m", "vehicle from the board centre, deck frame forward", "truth",
           lambda tr: tr.offset_in_deck_frame()[0], 4),
    Column("offset_y", "m", "vehicle from the board centre, deck frame right", "truth",
           lambda tr: tr.offset_in_deck_frame()[1], 4),
    # the setpoint sent (or, in sim --mavlink, last received)
    Column("sp_kind", "", "attitude / hold / takeoff / land / idle / none", "step", lambda s: setpoint_kind(s.setpoint)
           if s.setpoint is not None or s.status is not None else None),
    *_euler(("sp_roll_deg", "sp_pitch_deg", "sp_yaw_deg"), "attitude setpoint {}", "attitude_setpoint",
            lambda a: (a.roll, a.pitch, a.yaw)),
    Column("sp_thrust", "0..1", "attitude setpoint thrust", "attitude_setpoint", lambda a: a.thrust, 4),
    # the autopilot's own report (every path)
    Column("fc_mode", "", "autopilot mode (PX4 names)", "vehicle", lambda v: v.mode.value),
    Column("armed", "0/1", "autopilot armed", "vehicle", lambda v: int(v.armed)),
    Column("landed", "0/1", "autopilot's land detector says landed", "vehicle", lambda v: int(v.landed)),
    # the pilot
    Column("pilot_state", "", "the pilot's state", "status", lambda st: st.state.value
           if hasattr(st.state, "value") else st.state),
    Column("cell_i", "", "11x11 matrix cell of the target, column", "status", _cell(0)),
    Column("cell_j", "", "11x11 matrix cell of the target, row", "status", _cell(1)),
    Column("pw_px", "px", "the tracked tag's pixel width (Pw)", "status", lambda st: st.pixel_width, 2),
    Column("height_est_m", "m", "the pilot's height estimate", "status", lambda st: st.height_estimate_m, 3),
    # gear contacts (simulator only)
    Column("gear_on_deck", "0/1", "a skid or strut touches the deck", "truth", lambda tr: int(tr.gear_on_deck)),
    Column("gear_on_ground", "0/1", "a skid or strut touches the ground", "truth", lambda tr: int(tr.gear_on_ground)),
    # the autopilot's estimate (every path; in the simulator it carries the simulated EKF error)
    *_ned(("ap_n", "ap_e", "ap_d"), "m", "autopilot local position {}", "vehicle", lambda v: v.position_ned),
    *_ned(("ap_vn", "ap_ve", "ap_vd"), "m/s", "autopilot velocity {}", "vehicle", lambda v: v.velocity_ned),
    *_euler(("ap_roll_deg", "ap_pitch_deg", "ap_yaw_deg"), "autopilot {}", "vehicle", lambda v: (v.roll, v.pitch, v.yaw)),
    Column("ap_altitude_m", "m", "autopilot height above home", "vehicle", lambda v: v.altitude_m, 4),
    # what the pilot saw
    Column("detections", "", "board tags in the pilot's frame", "step",
           lambda s: None if s.observation is None else len(s.observation.detections)),
    Column("frame_age_s", "s", "age of the pilot's frame at the step", "step", _frame_age, 3),
    # the deck's motion (simulator only)
    Column("deck_heave_m", "m", "deck heave, up, truth", "truth", lambda tr: tr.deck.heave, 4),
    Column("deck_roll_deg", "deg", "deck roll (right side down), truth", "truth", lambda tr: _degrees(tr.deck.roll), 3),
    Column("deck_pitch_deg", "deg", "deck pitch (bow up), truth", "truth", lambda tr: _degrees(tr.deck.pitch), 3),
    # the vision link and the faults (lockstep simulator only): the newest frame delivered to the pilot
    Column("frame_k", "", "its index (capture order)", "frame", lambda f: f.k),
    Column("frame_capture_t", "s", "its content's true capture time", "frame", lambda f: f.capture_t, 4),
    Column("frame_stamp", "s", "its stamp as delivered (the pilot's capture_time)", "frame", lambda f: f.stamp, 4),
    Column("frame_latency_s", "s", "stamp - true capture time", "frame", lambda f: f.latency, 4),
    Column("frame_lost", "0/1", "its detections were lost (dropout)", "frame", lambda f: int(f.lost)),
    Column("frames_lost", "", "frames whose detections were lost so far", "world", lambda w: w.frames_lost),
    Column("faults", "", "faults active, joined by '+'", "world", lambda w: "+".join(w.faults)),
)
HEADER: tuple[str, ...] = tuple(c.name for c in COLUMNS)
INDEX: dict[str, int] = {name: i for i, name in enumerate(HEADER)}
_PLAN = tuple((_SOURCE_NAMES.index(c.source), c.read) for c in COLUMNS)
_SOURCE_FNS = tuple(SOURCES[k] for k in _SOURCE_NAMES)
_ROUNDED = tuple((j, c.digits) for j, c in enumerate(COLUMNS) if c.digits is not None)


def _raw_row(step: StepRecord) -> list:
    """The cells as read, before rounding (`_rounded_rows`)."""
    srcs = [source(step) for source in _SOURCE_FNS]
    return [None if (x := srcs[i]) is None else read(x) for i, read in _PLAN]  # a list is built faster than a generator


def row_of(step: StepRecord) -> tuple:
    return _rounded_rows([_raw_row(step)])[0]


def _rounded_rows(raw: list) -> list[tuple]:
    """Rows as written: each number column rounded, a column at a time (`_rounded_column`), where round() on
    each cell cost ~12 us of a 50 Hz row's ~30."""
    if not raw:
        return []
    cols = list(zip(*raw))
    for j, nd in _ROUNDED:
        cols[j] = _rounded_column(cols[j], nd)
    return list(zip(*cols))


_TIE_BAND = 1e-6  # |x * 10**nd - (a half)| below this, or |x * 10**nd| >= 2**30: round() itself
_EXACT_BELOW = float(2**30)


def _rounded_column(values: tuple, nd: int) -> list:
    """[_r(x, nd) for x in values], to the bit, in a few numpy calls. round() rounds the exact binary value of
    x * 10**nd half to even; numpy rounds y = fl(x * 10**nd), which is within 2**-23 of it while
    |y| < 2**30, so the two pick the same integer k unless y is within _TIE_BAND of a half. k / 10**nd is
    then the double nearest k * 10**-nd, as round()'s decimal is. None (read as nan) and nan are empty;
    those near a half, larger values and the infinite go to _r one by one."""
    scale = 10.0 ** nd
    y = np.array(values, dtype=np.float64) * scale
    k = np.rint(y)
    out = (k / scale).astype(object)  # Python floats
    empty = np.isnan(y)
    out[empty] = None  # None (read as nan) and nan: an empty cell either way
    clear = (np.abs(np.abs(y - k) - 0.5) >= _TIE_BAND) & (np.abs(y) < _EXACT_BELOW)  # False for nan and inf
    for i in np.flatnonzero(~(clear | empty)).tolist():
        out[i] = _r(values[i], nd)
    return out.tolist()


class Telemetry:
    """Rows of `COLUMNS`, kept in memory and, with `path`, streamed to a CSV as they come
    (flushed every `flush_every` rows, so a flight that stops keeps what it logged). Every record
    also goes to the sinks in `also` (each has `record(StepRecord)`: the MCAP flight log).

    A record keeps its cells as read; they are rounded in bulk when the rows are read (`rows`,
    `column`, `write_csv`) or written to the stream, to the same values as row_of's."""

    def __init__(self, path: Path | None = None, flush_every: int = 10, also=()) -> None:
        self.also = tuple(also)
        self._rows: list[tuple] = []  # rounded
        self._raw: list[list] = []  # recorded since, as read
        self._written = 0  # rows streamed to the CSV
        self._file = self._csv = None
        self._flush_every = flush_every
        if path is not None:
            self._file = open(path, "w", newline="")
            self._csv = csv.writer(self._file)
            self._csv.writerow(HEADER)

    @property
    def rows(self) -> list[tuple]:
        if self._raw:
            self._rows += _rounded_rows(self._raw)
            self._raw = []
        return self._rows

    def record(self, step: StepRecord) -> None:
        self._raw.append(_raw_row(step))
        for sink in self.also:
            sink.record(step)
        if self._csv is not None and len(self._rows) + len(self._raw) - self._written >= self._flush_every:
            self._stream()

    def _stream(self) -> None:
        rows = self.rows
        self._csv.writerows(_cells(r) for r in rows[self._written:])
        self._written = len(rows)
        self._file.flush()

    def column(self, name: str) -> list:
        i = INDEX[name]
        return [r[i] for r in self.rows]

    def write_csv(self, path: Path) -> None:
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(HEADER)
            w.writerows(_cells(r) for r in self.rows)

    def close(self) -> None:
        if self._file is not None:
            self._stream()
            self._file.close()
            self._file = self._csv = None


def _cells(row: tuple) -> list:
    return ["" if v is None else v for v in row]
