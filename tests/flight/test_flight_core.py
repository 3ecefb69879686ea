"""The flight core: one step (observe -> step -> apply -> record), the history, one record schema."""

from __future__ import annotations

import csv

from tagland.flight.core import FlightCore
from tagland.flight.record import HEADER, StepRecord, Telemetry, row_of
from tagland.flight.summary import KEYS, OMIT, FlightSummary, Outcome
from tagland.types import (
    AttitudeSetpoint,
    Detection,
    FlightMode,
    HoldSetpoint,
    Observation,
    PilotState,
    PilotStatus,
    Transition,
    VehicleState,
)


class _Pilot:
    """Goes INIT -> TAKEOFF -> SEARCH -> TRACK -> TOUCHDOWN -> LANDED, one state per step."""

    ORDER = [PilotState.TAKEOFF, PilotState.SEARCH, PilotState.TRACK, PilotState.TOUCHDOWN, PilotState.LANDED]

    def __init__(self):
        self.status = PilotStatus(state=PilotState.INIT)
        self.seen: list[Observation] = []

    def step(self, obs, t):
        self.seen.append(obs)
        i = len(self.seen) - 1
        state = self.ORDER[min(i, len(self.ORDER) - 1)]
        tr = self.status.transitions
        if state is not self.status.state:
            tr = (*tr, Transition(t, self.status.state, state, "next"))
        self.status = PilotStatus(state=state, cell=(5, 6), pixel_width=40.0, transitions=tr)
        return AttitudeSetpoint(0.1, -0.2, 0.3, 0.5)


def _det():
    import numpy as np

    return Detection(0, np.zeros((4, 2)), (320.0, 240.0), 30.0)


def test_history_is_the_last_0_6_s_oldest_first_on_the_path_clock():
    core = FlightCore(_Pilot())
    for k in range(200):  # 50 Hz for 4 s
        core.remember(VehicleState(time_s=k * 0.02))
    h = core.history
    assert len(h) == 31 and h[0].time_s == 169 * 0.02 and h[-1].time_s == 199 * 0.02
    assert all(a.time_s < b.time_s for a, b in zip(h, h[1:]))


def test_a_step_stamps_the_state_gives_the_history_and_returns_what_apply_returned():
    core = FlightCore(_Pilot())
    got = {}

    def observe(vehicle, history):
        got["vehicle"], got["history"] = vehicle, history
        return Observation(vehicle=vehicle)

    out = core.step(1.5, VehicleState(armed=True), observe, lambda sp: ("sent", sp))
    assert got["vehicle"].time_s == 1.5 and got["history"] == (got["vehicle"],)
    assert out == ("sent", AttitudeSetpoint(0.1, -0.2, 0.3, 0.5))
    assert core.setpoint == out[1] and core.steps == 1


def test_first_detection_counts_only_once_the_take_off_is_over_and_touchdown_from_the_pilot():
    pilot = _Pilot()
    core = FlightCore(pilot)
    for k in range(6):  # a tag in every frame, from the first step on
        t = float(k)
        core.step(t, VehicleState(armed=True, landed=False), lambda v, h, t=t: Observation(
            vehicle=v, detections=(_det(),), capture_time=t - 0.05), lambda sp: None)
    # steps 0 (init) and 1 (take-off) do not count; step 2 starts in SEARCH: its frame counts
    assert core.first_detection_s == 2.0 - 0.05
    assert core.touchdown_t == 3.0 and core.armed_t == 0.0


def test_each_step_writes_one_row_of_the_one_schema(tmp_path):
    telem = Telemetry(tmp_path / "telemetry.csv")
    core = FlightCore(_Pilot(), telem)
    vs = VehicleState(roll=0.1, mode=FlightMode.OFFBOARD, armed=True, landed=False, position_ned=(1.0, 2.0, -3.0))
    core.step(0.0, vs, lambda v, h: Observation(vehicle=v, capture_time=-0.1), lambda sp: None)
    core.step(0.1, vs, lambda v, h: Observation(vehicle=v), lambda sp: None)
    telem.close()
    rows = list(csv.DictReader(open(tmp_path / "telemetry.csv")))
    assert tuple(rows[0]) == HEADER and len(rows) == 2
    r = rows[0]
    assert (r["fc_mode"], r["armed"], r["ap_n"], r["ap_d"], r["sp_kind"]) == ("offboard", "1", "1.0", "-3.0", "attitude")
    assert float(r["sp_pitch_deg"]) < 0 and float(r["ap_roll_deg"]) > 5.7  # degrees, signs kept
    assert (r["pilot_state"], r["cell_i"], r["cell_j"], r["frame_age_s"]) == ("takeoff", "5", "6", "0.1")
    assert r["n"] == r["offset_x"] == r["gear_on_deck"] == ""  # no truth outside the simulator
    assert rows[1]["frame_age_s"] == ""


def test_a_record_without_pilot_leaves_the_pilot_columns_empty():
    row = dict(zip(HEADER, row_of(StepRecord(2.0, VehicleState(), HoldSetpoint()))))
    assert row["sp_kind"] == "hold" and row["pilot_state"] is None and row["detections"] is None
    assert len(HEADER) == len(set(HEADER))


def test_ending_from_the_vehicle_side():
    pilot = _Pilot()
    core = FlightCore(pilot)
    for k in range(5):
        core.step(float(k), VehicleState(armed=True, landed=False), lambda v, h: Observation(vehicle=v), lambda sp: None)
    assert pilot.status.state is PilotState.LANDED
    assert core.ending(VehicleState(armed=True)) is None  # still armed: not over
    assert core.ending(VehicleState(armed=False)) == (Outcome.LANDED, "pilot landed and the vehicle disarmed")


def test_summary_leaves_out_only_what_a_path_cannot_know():
    full = FlightSummary(Outcome.LANDED, "r", **{k: None for k in KEYS if k not in ("outcome", "outcome_reason")})
    assert tuple(full.to_dict()) == KEYS  # the simulator's summary: every key, in order
    fly = FlightSummary(Outcome.TIMEOUT, "r", pilot={}, realtime={}).to_dict()
    assert set(fly) < set(KEYS) and "landed_on_deck" not in fly and OMIT not in fly.values()
    assert fly["outcome"] == "timeout" and f"{fly['outcome']}" == "timeout"
