"""fly's telemetry log: one CSV row per pilot step (10 Hz), flushed as it goes.

Columns follow the simulator's telemetry where the meaning is the same (time, attitude,
velocity, setpoint, pilot state, cell, Pw); position is the autopilot's local NED estimate.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from tagland.types import AttitudeSetpoint, Observation, PilotStatus, Setpoint, VehicleState

COLUMNS = [
    "t", "mode", "armed", "landed", "altitude_m", "north", "east", "down", "v_north", "v_east", "v_down",
    "roll_deg", "pitch_deg", "yaw_deg", "setpoint", "sp_roll_deg", "sp_pitch_deg", "sp_yaw_deg", "sp_thrust",
    "pilot_state", "cell_i", "cell_j", "pixel_width", "height_estimate_m", "detections", "frame_age_s",
]


def _r(x, n=4):
    return "" if x is None or (isinstance(x, float) and not math.isfinite(x)) else round(float(x), n)


class FlightLog:
    def __init__(self, path: Path) -> None:
        self._f = open(path, "w", newline="")
        self._w = csv.writer(self._f)
        self._w.writerow(COLUMNS)
        self.rows = 0

    def row(self, t: float, vs: VehicleState, ned, obs: Observation, sp: Setpoint, st: PilotStatus) -> None:
        deg = math.degrees
        att = isinstance(sp, AttitudeSetpoint)
        age = (t - obs.capture_time) if obs.capture_time is not None else None
        cell = st.cell or (None, None)
        self._w.writerow([
            _r(t, 3), vs.mode.value, int(vs.armed), int(vs.landed), _r(vs.altitude_m), *(_r(v) for v in ned),
            *(_r(v) for v in vs.velocity_ned), _r(deg(vs.roll), 3), _r(deg(vs.pitch), 3), _r(deg(vs.yaw), 3),
            type(sp).__name__.removesuffix("Setpoint").lower(),
            _r(deg(sp.roll), 3) if att else "", _r(deg(sp.pitch), 3) if att else "",
            _r(deg(sp.yaw), 3) if att else "", _r(sp.thrust) if att else "",
            st.state, "" if cell[0] is None else cell[0], "" if cell[1] is None else cell[1],
            _r(st.pixel_width, 2), _r(st.height_estimate_m, 3), len(obs.detections), _r(age, 3),
        ])
        self.rows += 1
        if self.rows % 10 == 0:
            self._f.flush()

    def close(self) -> None:
        self._f.close()
