"""Properties: whatever the observations, setpoints are finite and bounded, transitions legal."""

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tagland.config.pilot import PRESETS, pilot_config
from tagland.control.mission import LEGAL, State
from tagland.control.pilot import Pilot
from tagland.types import (AttitudeSetpoint, Detection, FlightMode, HoldSetpoint, IdleSetpoint, LandSetpoint,
                           Observation, TagPose, TakeoffSetpoint, VehicleState)

any_float = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from([0.0, -0.0, 1e308, -1e308, 5e-324])
pixel = st.floats(-100, 800, allow_nan=False) | any_float
small = st.floats(-50, 50, allow_nan=False) | any_float

weird_vehicles = st.builds(
    VehicleState,
    roll=small, pitch=small, yaw=small,
    velocity_ned=st.tuples(small, small, small),
    altitude_m=st.floats(-5, 20) | any_float,
    armed=st.booleans(), landed=st.booleans(), mode=st.sampled_from(list(FlightMode)),
)
flying = st.builds(
    VehicleState,
    roll=st.floats(-0.5, 0.5), pitch=st.floats(-0.5, 0.5), yaw=st.floats(-4, 4),
    velocity_ned=st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-2, 2)),
    altitude_m=st.floats(0.3, 8.5) | st.just(8.0),
    armed=st.just(True), landed=st.just(False), mode=st.sampled_from([FlightMode.HOLD, FlightMode.OFFBOARD]),
)
weird_flying = st.builds(
    VehicleState, roll=small, pitch=small, yaw=small, velocity_ned=st.tuples(small, small, small),
    altitude_m=any_float, armed=st.just(True), landed=st.just(False), mode=st.sampled_from(list(FlightMode)),
)
# mostly flying (a landed or disarmed report ends the flight), so the mission gets somewhere
vehicles = st.one_of(*([flying] * 20 + [weird_flying] * 5 + [weird_vehicles]))
poses = st.none() | st.builds(lambda z, x: TagPose(np.eye(3), np.array([x, 0.0, z])), small, small)
plausible_dets = st.builds(
    lambda tid, x, y, h, pose: Detection(tid, np.zeros((4, 2)), (x, y), 205.46 * (0.5, 0.15)[tid] / h,
                                         tag_size_m=(0.5, 0.15)[tid], pose=pose),
    st.integers(0, 1), st.floats(-0.5, 639.5), st.floats(-0.5, 479.5), st.floats(0.2, 9.0), st.none(),
)
weird_dets = st.builds(
    lambda tid, x, y, pw, size, pose: Detection(tid, np.zeros((4, 2)), (x, y), pw, tag_size_m=size, pose=pose),
    st.integers(-2, 3), pixel, pixel, st.floats(-5, 400) | any_float, st.none() | st.sampled_from([0.5, 0.15]) | any_float,
    poses,
)
detections = st.one_of(*([plausible_dets] * 3 + [weird_dets]))
steps = st.tuples(
    st.floats(0.0, 0.4) | st.floats(-0.2, 3.0) | any_float,  # dt to the next step (may be negative or not finite)
    vehicles,
    st.lists(detections, max_size=3),
    st.just(0.0) | st.none() | st.floats(-1.0, 0.2) | any_float,  # capture time relative to t
    st.sampled_from([(640, 480)] * 4 + [(1, 1), (0, 480), (-5, 3), (4000, 3000)]),
    st.just(205.46) | st.none() | st.floats(1, 2000) | any_float,
    st.none() | st.tuples(pixel, pixel),
    st.none() | poses,
)
configs = st.sampled_from([
    PRESETS["paper"], PRESETS["tagland"], pilot_config("paper", "table"), PRESETS["pursuit"], PRESETS["deck"],
    pilot_config("pursuit", None, {"pursuit": {"ki_per_s3": 5.0, "drag_memory_s": 1.0, "lead_s": 2.0,
                                               "deck_filter_s": 0.0, "deck_accel_filter_s": 0.0},
                                   "descent": {"range_source": "auto"}, "mission": {"final_max_tilt_deg": None}}),
    pilot_config("tagland", "table", {"grid": {"size": 6, "center_rule": "between", "max_tilt_deg": 12.0},
                                      "descent": {"range_source": "auto"},
                                      "mission": {"lost_brake_deg_per_m_s": 5.0, "lost_grace_s": 0.0,
                                                  "abort_action": "land", "search_timeout_s": 1.0}}),
])


def _check(sp, cfg, state=None):
    assert isinstance(sp, (AttitudeSetpoint, HoldSetpoint, TakeoffSetpoint, LandSetpoint, IdleSetpoint))
    if isinstance(sp, AttitudeSetpoint):
        lim = math.radians(cfg.grid.max_tilt_deg) + 1e-12
        assert all(math.isfinite(v) for v in (sp.roll, sp.pitch, sp.yaw, sp.thrust))
        assert abs(sp.roll) <= lim and abs(sp.pitch) <= lim and abs(sp.yaw) <= math.pi
        assert cfg.thrust.min_thrust <= sp.thrust <= cfg.thrust.max_thrust
        if state is not None and State(state) not in (State.TOUCHDOWN, State.LANDED):
            assert sp.thrust >= cfg.thrust.flight_floor  # airborne: PX4's MPC_THR_MIN, torque to steer with
    if isinstance(sp, TakeoffSetpoint):
        assert math.isfinite(sp.altitude_m) and sp.altitude_m > 0


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(configs, st.floats(-10, 1000), st.lists(steps, min_size=1, max_size=80))
def test_any_observation_sequence_gives_bounded_setpoints_and_legal_transitions(cfg, t0, seq):
    p = Pilot(cfg)
    t = t0
    for dt, veh, dets, cap, size, focal, board, bpose in seq:
        t = t + dt if math.isfinite(dt) else dt
        capture = None if cap is None else (t + cap if math.isfinite(t) else cap)
        o = Observation(vehicle=veh, detections=tuple(dets), capture_time=capture, image_size=size,
                        focal_px=focal, board_center_px=board, board_pose=bpose)
        sp = p.step(o, t)
        st_ = p.status
        _check(sp, cfg, st_.state)
        assert State(st_.state)
        for v in (st_.pixel_width, st_.height_estimate_m, st_.command_pitch_deg, st_.command_roll_deg,
                  st_.descent_rate_m_s):
            assert v is None or math.isfinite(v)
        if st_.cell is not None:
            assert all(0 <= k < cfg.grid.size for k in st_.cell)
    trs = p.status.transitions
    assert trs and trs[0].source == "init"
    for a, b in zip(trs, trs[1:]):
        assert a.target == b.source and a.t <= b.t
    for tr in trs:
        assert State(tr.target) in LEGAL[State(tr.source)] and tr.reason and math.isfinite(tr.t)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(0.0, 0.2), st.floats(0.3, 9.0), pixel, pixel, st.booleans()),
                min_size=1, max_size=80), st.sampled_from(["paper", "tagland", "pursuit"]))
def test_plausible_descents_are_deterministic(seq, preset):
    """Same inputs, same outputs: the pilot has no hidden clock or randomness."""
    runs = []
    for _ in range(2):
        p = Pilot(PRESETS[preset])
        t, out = 0.0, []
        air = VehicleState(armed=True, landed=False, altitude_m=8.0, mode=FlightMode.HOLD)
        for dt, h, x, y, small_tag in seq:
            t += dt
            s = 0.15 if small_tag else 0.5
            det = Detection(1 if small_tag else 0, np.zeros((4, 2)), (x, y), 205.46 * s / h, tag_size_m=s)
            out.append(p.step(Observation(vehicle=air, detections=(det,), capture_time=t, focal_px=205.46), t))
        runs.append((out, p.status))
    assert runs[0] == runs[1]


flight_steps = st.tuples(
    st.floats(0.0, 0.5),  # dt
    flying,
    st.lists(plausible_dets, max_size=2),
    st.floats(-0.6, 0.0),  # capture time relative to t (some frames too old)
    st.none() | st.tuples(st.floats(-300, 900), st.floats(-300, 700)),  # board centre, maybe off-frame
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(configs, st.lists(flight_steps, min_size=1, max_size=120))
def test_flights_with_gaps_and_tag_switches_stay_bounded_and_legal(cfg, seq):
    p = Pilot(cfg)
    t = 0.0
    for dt, veh, dets, cap, board in seq:
        t += dt
        o = Observation(vehicle=veh, detections=tuple(dets), capture_time=t + cap, focal_px=205.46,
                        board_center_px=board)
        _check(p.step(o, t), cfg)
    for tr in p.status.transitions:
        assert State(tr.target) in LEGAL[State(tr.source)] and tr.reason
