"""Telemetry of one simulated flight: rows at a fixed rate, written as `telemetry.csv`.

Columns (world NED, metres, m/s, degrees; body FRD attitude):
t, vehicle n/e/d, vn/ve/vd, roll/pitch/yaw, rover n/e/yaw, deck_down, height_above_deck,
offset_x/offset_y (vehicle in the deck frame), setpoint kind/roll/pitch/yaw/thrust,
fc_mode, armed, landed, pilot_state, cell_i, cell_j, pw_px, height_est_m, gear_on_deck,
gear_on_ground.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from tagland.types import AttitudeSetpoint, PilotStatus, Setpoint

COLUMNS = (
    "t", "n", "e", "d", "vn", "ve", "vd", "roll_deg", "pitch_deg", "yaw_deg",
    "rover_n", "rover_e", "rover_yaw_deg", "deck_down", "height_above_deck", "offset_x", "offset_y",
    "sp_kind", "sp_roll_deg", "sp_pitch_deg", "sp_yaw_deg", "sp_thrust",
    "fc_mode", "armed", "landed", "pilot_state", "cell_i", "cell_j", "pw_px", "height_est_m",
    "gear_on_deck", "gear_on_ground",
)
IDX = {c: i for i, c in enumerate(COLUMNS)}

_SP_KIND = {"AttitudeSetpoint": "attitude", "HoldSetpoint": "hold", "TakeoffSetpoint": "takeoff",
            "LandSetpoint": "land", "IdleSetpoint": "idle"}


def _r(x, nd=4):
    return None if x is None else round(float(x), nd)


class Telemetry:
    def __init__(self) -> None:
        self.rows: list[tuple] = []

    def record(self, tr, fc, sp: Setpoint | None, status: PilotStatus | None) -> None:
        deg = math.degrees
        ox, oy = tr.offset_in_deck_frame()
        att = sp if isinstance(sp, AttitudeSetpoint) else None
        cell = status.cell if status is not None else None
        self.rows.append((
            round(tr.t, 4), *(_r(v) for v in tr.pos_ned), *(_r(v) for v in tr.vel_ned),
            *(_r(deg(a), 3) for a in tr.euler),
            _r(tr.rover.north), _r(tr.rover.east), _r(deg(tr.rover.yaw), 3), _r(tr.deck_down), _r(tr.height_above_deck),
            _r(ox), _r(oy),
            _SP_KIND.get(type(sp).__name__, "none"),
            _r(deg(att.roll), 3) if att else None, _r(deg(att.pitch), 3) if att else None,
            _r(deg(att.yaw), 3) if att else None, _r(att.thrust) if att else None,
            fc.mode.value, int(fc.armed), int(fc.landed), status.state if status else "",
            cell[0] if cell else None, cell[1] if cell else None,
            _r(status.pixel_width, 2) if status else None, _r(status.height_estimate_m, 3) if status else None,
            int(tr.gear_on_deck), int(tr.gear_on_ground),
        ))

    def column(self, name: str) -> list:
        i = IDX[name]
        return [r[i] for r in self.rows]

    def write_csv(self, path: Path) -> None:
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(COLUMNS)
            for r in self.rows:
                w.writerow("" if v is None else v for v in r)
