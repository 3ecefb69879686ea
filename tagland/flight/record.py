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


@dataclass(frozen=True)
class Column:
    name: str
    unit: str
    doc: str
    value: Callable[[StepRecord], Any]  # None: unknown on this path -> empty cell


def _r(x, nd: int = 4):
    if x is None:
        return None
    x = float(x)
    return round(x, nd) if math.isfinite(x) else None


def _deg(x, nd: int = 3):
    return None if x is None else _r(math.degrees(x), nd)


def _truth(f: Callable[[Any], Any]) -> Callable[[StepRecord], Any]:
    return lambda s: None if s.truth is None else f(s.truth)


def _vehicle(f: Callable[[VehicleState], Any]) -> Callable[[StepRecord], Any]:
    return lambda s: None if s.vehicle is None else f(s.vehicle)


def _status(f: Callable[[PilotStatus], Any]) -> Callable[[StepRecord], Any]:
    return lambda s: None if s.status is None else f(s.status)


def _attitude(f: Callable[[AttitudeSetpoint], Any]) -> Callable[[StepRecord], Any]:
    return lambda s: f(s.setpoint) if isinstance(s.setpoint, AttitudeSetpoint) else None


def _world(f: Callable[[Any], Any]) -> Callable[[StepRecord], Any]:
    return lambda s: None if s.world is None else f(s.world)


def _frame(f: Callable[[Any], Any]) -> Callable[[StepRecord], Any]:
    return _world(lambda w: None if w.frame is None else f(w.frame))


def _cell(i: int) -> Callable[[StepRecord], Any]:
    return _status(lambda st: None if st.cell is None else st.cell[i])


def _offset(i: int) -> Callable[[StepRecord], Any]:
    return _truth(lambda tr: _r(tr.offset_in_deck_frame()[i]))


SETPOINT_KINDS = {"AttitudeSetpoint": "attitude", "HoldSetpoint": "hold", "TakeoffSetpoint": "takeoff",
                  "LandSetpoint": "land", "IdleSetpoint": "idle"}


def setpoint_kind(sp: Setpoint | None) -> str:
    return SETPOINT_KINDS.get(type(sp).__name__, "none")


def _frame_age(s: StepRecord):
    obs = s.observation
    return None if obs is None or obs.capture_time is None else _r(s.t - obs.capture_time, 3)


COLUMNS: tuple[Column, ...] = (
    Column("t", "s", "time on the path's clock (simulated, or since the flight started)", lambda s: round(s.t, 4)),
    # ground truth of the vehicle (simulator only)
    Column("n", "m", "vehicle north, truth", _truth(lambda tr: _r(tr.pos_ned[0]))),
    Column("e", "m", "vehicle east, truth", _truth(lambda tr: _r(tr.pos_ned[1]))),
    Column("d", "m", "vehicle down, truth", _truth(lambda tr: _r(tr.pos_ned[2]))),
    Column("vn", "m/s", "vehicle velocity north, truth", _truth(lambda tr: _r(tr.vel_ned[0]))),
    Column("ve", "m/s", "vehicle velocity east, truth", _truth(lambda tr: _r(tr.vel_ned[1]))),
    Column("vd", "m/s", "vehicle velocity down, truth", _truth(lambda tr: _r(tr.vel_ned[2]))),
    Column("roll_deg", "deg", "roll, truth", _truth(lambda tr: _deg(tr.euler[0]))),
    Column("pitch_deg", "deg", "pitch, truth", _truth(lambda tr: _deg(tr.euler[1]))),
    Column("yaw_deg", "deg", "yaw, truth", _truth(lambda tr: _deg(tr.euler[2]))),
    # the rover's deck (simulator only)
    Column("rover_n", "m", "board centre north", _truth(lambda tr: _r(tr.rover.north))),
    Column("rover_e", "m", "board centre east", _truth(lambda tr: _r(tr.rover.east))),
    Column("rover_yaw_deg", "deg", "rover heading", _truth(lambda tr: _deg(tr.rover.yaw))),
    Column("deck_down", "m", "NED down of the board's top centre (heave included)", _truth(lambda tr: _r(tr.deck_down))),
    Column("height_above_deck", "m", "vehicle height above the deck top", _truth(lambda tr: _r(tr.height_above_deck))),
    Column("offset_x", "m", "vehicle from the board centre, deck frame forward", _offset(0)),
    Column("offset_y", "m", "vehicle from the board centre, deck frame right", _offset(1)),
    # the setpoint sent (or, in sim --mavlink, last received)
    Column("sp_kind", "", "attitude / hold / takeoff / land / idle / none", lambda s: setpoint_kind(s.setpoint)
           if s.setpoint is not None or s.status is not None else None),
    Column("sp_roll_deg", "deg", "attitude setpoint roll", _attitude(lambda a: _deg(a.roll))),
    Column("sp_pitch_deg", "deg", "attitude setpoint pitch", _attitude(lambda a: _deg(a.pitch))),
    Column("sp_yaw_deg", "deg", "attitude setpoint yaw", _attitude(lambda a: _deg(a.yaw))),
    Column("sp_thrust", "0..1", "attitude setpoint thrust", _attitude(lambda a: _r(a.thrust))),
    # the autopilot's own report (every path)
    Column("fc_mode", "", "autopilot mode (PX4 names)", _vehicle(lambda v: v.mode.value)),
    Column("armed", "0/1", "autopilot armed", _vehicle(lambda v: int(v.armed))),
    Column("landed", "0/1", "autopilot's land detector says landed", _vehicle(lambda v: int(v.landed))),
    # the pilot
    Column("pilot_state", "", "the pilot's state", _status(lambda st: st.state.value
                                                          if hasattr(st.state, "value") else st.state)),
    Column("cell_i", "", "11x11 matrix cell of the target, column", _cell(0)),
    Column("cell_j", "", "11x11 matrix cell of the target, row", _cell(1)),
    Column("pw_px", "px", "the tracked tag's pixel width (Pw)", _status(lambda st: _r(st.pixel_width, 2))),
    Column("height_est_m", "m", "the pilot's height estimate", _status(lambda st: _r(st.height_estimate_m, 3))),
    # gear contacts (simulator only)
    Column("gear_on_deck", "0/1", "a skid or strut touches the deck", _truth(lambda tr: int(tr.gear_on_deck))),
    Column("gear_on_ground", "0/1", "a skid or strut touches the ground", _truth(lambda tr: int(tr.gear_on_ground))),
    # the autopilot's estimate (every path; in the simulator it carries the simulated EKF error)
    Column("ap_n", "m", "autopilot local position north", _vehicle(lambda v: _r(v.position_ned[0]))),
    Column("ap_e", "m", "autopilot local position east", _vehicle(lambda v: _r(v.position_ned[1]))),
    Column("ap_d", "m", "autopilot local position down", _vehicle(lambda v: _r(v.position_ned[2]))),
    Column("ap_vn", "m/s", "autopilot velocity north", _vehicle(lambda v: _r(v.velocity_ned[0]))),
    Column("ap_ve", "m/s", "autopilot velocity east", _vehicle(lambda v: _r(v.velocity_ned[1]))),
    Column("ap_vd", "m/s", "autopilot velocity down", _vehicle(lambda v: _r(v.velocity_ned[2]))),
    Column("ap_roll_deg", "deg", "autopilot roll", _vehicle(lambda v: _deg(v.roll))),
    Column("ap_pitch_deg", "deg", "autopilot pitch", _vehicle(lambda v: _deg(v.pitch))),
    Column("ap_yaw_deg", "deg", "autopilot yaw", _vehicle(lambda v: _deg(v.yaw))),
    Column("ap_altitude_m", "m", "autopilot height above home", _vehicle(lambda v: _r(v.altitude_m))),
    # what the pilot saw
    Column("detections", "", "board tags in the pilot's frame",
           lambda s: None if s.observation is None else len(s.observation.detections)),
    Column("frame_age_s", "s", "age of the pilot's frame at the step", _frame_age),
    # the deck's motion (simulator only)
    Column("deck_heave_m", "m", "deck heave, up, truth", _truth(lambda tr: _r(tr.deck.heave))),
    Column("deck_roll_deg", "deg", "deck roll (right side down), truth", _truth(lambda tr: _deg(tr.deck.roll))),
    Column("deck_pitch_deg", "deg", "deck pitch (bow up), truth", _truth(lambda tr: _deg(tr.deck.pitch))),
    # the vision link and the faults (lockstep simulator only): the newest frame delivered to the pilot
    Column("frame_k", "", "its index (capture order)", _frame(lambda f: f.k)),
    Column("frame_capture_t", "s", "its content's true capture time", _frame(lambda f: _r(f.capture_t))),
    Column("frame_stamp", "s", "its stamp as delivered (the pilot's capture_time)", _frame(lambda f: _r(f.stamp))),
    Column("frame_latency_s", "s", "stamp - true capture time", _frame(lambda f: _r(f.latency))),
    Column("frame_lost", "0/1", "its detections were lost (dropout)", _frame(lambda f: int(f.lost))),
    Column("frames_lost", "", "frames whose detections were lost so far", _world(lambda w: w.frames_lost)),
    Column("faults", "", "faults active, joined by '+'", _world(lambda w: "+".join(w.faults))),
)
HEADER: tuple[str, ...] = tuple(c.name for c in COLUMNS)
INDEX: dict[str, int] = {name: i for i, name in enumerate(HEADER)}


def row_of(step: StepRecord) -> tuple:
    return tuple(c.value(step) for c in COLUMNS)


class Telemetry:
    """Rows of `COLUMNS`, kept in memory and, with `path`, streamed to a CSV as they come
    (flushed every `flush_every` rows, so a flight that stops keeps what it logged)."""

    def __init__(self, path: Path | None = None, flush_every: int = 10) -> None:
        self.rows: list[tuple] = []
        self._file = self._csv = None
        self._flush_every = flush_every
        if path is not None:
            self._file = open(path, "w", newline="")
            self._csv = csv.writer(self._file)
            self._csv.writerow(HEADER)

    def record(self, step: StepRecord) -> None:
        row = row_of(step)
        self.rows.append(row)
        if self._csv is not None:
            self._csv.writerow(_cells(row))
            if len(self.rows) % self._flush_every == 0:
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
            self._file.close()
            self._file = self._csv = None


def _cells(row: tuple) -> list:
    return ["" if v is None else v for v in row]
