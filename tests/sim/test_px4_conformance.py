"""The simulated vehicle against PX4's own code: one test per behaviour, each naming the PX4 source
(PX4-Autopilot, v1.14-v1.16 / main) it follows. The fly side's conformance (what `tagland fly` does
with these behaviours) is in tests/companion/test_fly_px4.py."""

from __future__ import annotations

import math
import time

import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.flight.failsafe import leads_to_hold_or_land, offboard_loss_action
from tagland.sim.hexacopter import DEFAULT_PARAMS
from tagland.sim.land_detector import LandDetectorInput, MulticopterLandDetector
from tagland.sim.mavlink.timesync import CONVERGED_AFTER, Px4Timesync, landing_target_age
from tagland.sim.px4_navigator import land_speed, rtl_return_altitude
from tagland.sim.px4_params import PX4Params
from tagland.sim.thrust_model import ThrustModel
from tagland.sim.world import SimWorld
from tagland.types import FlightMode

DT = 0.002


def _run_detector(thrust: float, climb: bool, vz_sp: float | None = None, vel=(0.0, 0.0, 0.0), seconds: float = 3.0,
                  px4: PX4Params | None = None) -> float | None:
    """Feed a vehicle sitting still at `thrust`; returns when it was detected landed (s) or None."""
    ld = MulticopterLandDetector(px4 or PX4Params(), hover_thrust=0.41)
    t = 0.0
    while t < seconds:
        t += DT
        if ld.update(LandDetectorInput(DT, True, climb, vz_sp, thrust, vel, (0.0, 0.0, 0.0))):
            return t
    return None


# ---- src/modules/land_detector/MulticopterLandDetector.cpp ---------------------------------------

def test_land_detector_offboard_needs_thrust_at_most_manthr_min_plus_001():
    """`_get_maybe_landed_state`: without climb-rate control the limit is MPC_MANTHR_MIN + 0.01 = 0.09."""
    assert _run_detector(0.10, climb=False) is None  # the old touchdown thrust: never landed
    assert _run_detector(0.095, climb=False) is None
    t = _run_detector(0.08, climb=False)
    # three hysteresis stages of LNDMC_TRIG_TIME / 3 (LandDetector.cpp `_update_params`)
    assert t is not None and t == pytest.approx(1.0, abs=3 * DT)
    px4 = PX4Params({"MPC_MANTHR_MIN": 0.12})
    assert _run_detector(0.125, climb=False, px4=px4) is not None  # the vehicle's own MPC_MANTHR_MIN counts


def test_land_detector_with_climb_rate_control_needs_a_commanded_descent():
    """`_get_ground_contact_state`: with climb-rate control ground contact needs a descent setpoint
    (HOLD on a deck never lands); the thrust limit is MPC_THR_MIN + 10 % of (hover - MPC_THR_MIN)."""
    assert _run_detector(0.12, climb=True, vz_sp=0.0) is None  # HOLD, pushed onto a deck
    assert _run_detector(0.12, climb=True, vz_sp=0.7) is not None  # LAND
    assert _run_detector(0.12 + 0.1 * (0.41 - 0.12) + 0.01, climb=True, vz_sp=0.7) is None


def test_land_detector_never_sees_ground_faster_than_lndmc_xy_vel_max():
    """`_get_ground_contact_state`: horizontal movement above LNDMC_XY_VEL_MAX (1.5 m/s) is no ground."""
    assert _run_detector(0.05, climb=False, vel=(1.4, 0.0, 0.0)) is not None
    assert _run_detector(0.05, climb=False, vel=(1.2, 1.2, 0.0)) is None  # 1.7 m/s
    assert _run_detector(0.05, climb=False, vel=(0.0, 0.0, 0.3)) is None  # > LNDMC_Z_VEL_MAX 0.25


def test_land_detector_hysteresis_drops_at_once():
    """systemlib::Hysteresis as the land detector sets it: true after the time, false immediately."""
    ld = MulticopterLandDetector(PX4Params(), hover_thrust=0.41)
    still = LandDetectorInput(DT, True, False, None, 0.05, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    for _ in range(int(1.1 / DT)):
        ld.update(still)
    assert ld.landed.state
    lifted = LandDetectorInput(DT, True, False, None, 0.5, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    ld.update(lifted)  # maybe-landed false at once; landed follows one step later
    assert not ld.maybe_landed.state and not ld.update(lifted)


@pytest.mark.slow  # MuJoCo in the loop for simulated seconds
def test_simulated_vehicle_lands_and_auto_disarms_only_at_px4s_touchdown_thrust():
    """The flight controller with the detector: OFFBOARD level at 0.1 stays armed on the ground;
    at 0.08 it is landed ~LNDMC_TRIG_TIME later, disarmed COM_DISARM_LAND after that (commander)."""
    for thrust, lands in ((0.10, False), (0.08, True)):
        w = SimWorld(ScenarioConfig())
        ap = w.autopilot
        ap.takeoff(1.5)
        w.advance(4.0)
        ap.set_attitude_target(0.0, 0.0, 0.0, 0.30, w.time)
        assert ap.start_offboard()
        t_end = w.time + 8.0
        while w.time < t_end:  # stream at 20 Hz: down onto the ground, then the touchdown thrust
            low = -w.truth().pos_ned[2] < 0.4
            ap.set_attitude_target(0.0, 0.0, 0.0, thrust if low else 0.30, w.time)
            w.advance(w.time + 0.05)
        events = [e for _, e in ap.events]
        assert ("landed" in events) is lands and ("disarmed" in events) is lands
        if lands:
            t_landed = next(t for t, e in ap.events if e == "landed")
            t_disarmed = next(t for t, e in ap.events if e == "disarmed")
            assert t_disarmed - t_landed == pytest.approx(ap.px4["COM_DISARM_LAND"], abs=0.01)


# ---- src/modules/commander/failsafe/failsafe.cpp --------------------------------------------------

@pytest.mark.parametrize("obl,rcl,old,expect", [
    (0, 2, False, FlightMode.RTL),  # Position without RC -> NAV_RCL_ACT Return (PR 26289)
    (0, 1, False, FlightMode.HOLD),
    (0, 3, False, FlightMode.LAND),
    (0, 2, True, FlightMode.POSITION),  # PX4 <= 1.16.0: stickless Position
    (1, 2, False, FlightMode.RTL),
    (3, 1, False, FlightMode.RTL),
    (4, 2, False, FlightMode.LAND),
    (5, 2, False, FlightMode.HOLD),
    (7, 1, False, "disarm"),
    (42, 1, False, FlightMode.HOLD),  # unknown value: PX4's default branch, Position
])
def test_offboard_loss_chain_follows_fromOffboardLossActParam(obl, rcl, old, expect):
    assert offboard_loss_action(obl, rcl, position_without_rc=old).action == expect


def test_only_hold_and_land_are_safe_on_every_px4():
    assert [a for a in range(8) if leads_to_hold_or_land(a)] == [4, 5]


@pytest.mark.slow  # MuJoCo in the loop for simulated seconds
def test_simulated_offboard_loss_runs_the_chain():
    """PX4's defaults (COM_OBL_RC_ACT 0, NAV_RCL_ACT 2): offboard loss away from home flies Return."""
    w = SimWorld(ScenarioConfig())
    ap = w.autopilot
    ap.takeoff(3.0)
    w.advance(4.0)
    ap.set_attitude_target(0.0, math.radians(-10.0), 0.0, 0.45, w.time)
    assert ap.start_offboard()
    for _ in range(25):  # 2.5 s north, then the targets stop
        ap.set_attitude_target(0.0, math.radians(-10.0), 0.0, 0.45, w.time)
        w.advance(w.time + 0.1)
    assert ap.mode is FlightMode.OFFBOARD and w.truth().pos_ned[0] > 2.0
    w.advance(w.time + 1.5)  # > COM_OF_LOSS_T
    assert ap.mode is FlightMode.RTL and "NAV_RCL_ACT 2 (Return)" in ap.failsafe
    ap.set_attitude_target(0.0, 0.0, 0.0, 0.45, w.time)
    ap.start_offboard()
    ap.px4.set("COM_OBL_RC_ACT", 4)  # set live, as a companion would with PARAM_SET
    w.advance(w.time + 1.5)
    assert ap.mode is FlightMode.LAND


# ---- src/modules/navigator/rtl.cpp (RTL_TYPE 0: home) ----------------------------------------------

@pytest.mark.parametrize("distance,altitude,expect", [
    (0.0, 0.3, 0.3),  # over home: 2 x 0 m, but never below the vehicle
    (5.0, 0.5, 10.0),  # within NAV_ACC_RAD 10 m: twice the distance (the rover's circle around home)
    (5.0, 12.0, 12.0),  # already higher: returns at its own altitude
    (15.0, 1.0, 60.0),  # beyond RTL_MIN_DIST 10 m: RTL_RETURN_ALT
])
def test_return_altitude_follows_calculate_return_alt_from_cone_half_angle(distance, altitude, expect):
    assert rtl_return_altitude(PX4Params(), distance, altitude) == pytest.approx(expect)


def test_return_altitude_inside_the_cone_and_without_one():
    px4 = PX4Params({"NAV_ACC_RAD": 2.0})
    assert rtl_return_altitude(px4, 6.0, 1.0) == pytest.approx(6.0)  # 45 deg cone: its height at 6 m
    assert rtl_return_altitude(px4, 3.0, 1.0) == pytest.approx(4.0)  # ... at least 2 x NAV_ACC_RAD
    px4.set("RTL_CONE_ANG", 0)
    assert rtl_return_altitude(px4, 3.0, 1.0) == pytest.approx(60.0)


@pytest.mark.slow  # MuJoCo in the loop for simulated seconds
def test_return_started_low_climbs_in_place_before_it_flies_home():
    """A Return started 1.5 m up, 5 m from home, climbs to 10 m over where it was (rtl.cpp RTL_STATE_CLIMB),
    then flies home: it never moves sideways near the ground, where a rover would be."""
    w = SimWorld(ScenarioConfig())
    ap = w.autopilot
    ap.takeoff(1.5)
    w.advance(3.0)
    def north_at_1_5_m():  # 8 deg forward, the thrust holding 1.5 m (P on height, D on climb rate)
        tr = w.truth()
        thrust = ap.hover / math.cos(math.radians(8.0)) + 0.1 * (1.5 + tr.pos_ned[2]) + 0.1 * tr.vel_ned[2]
        ap.set_attitude_target(0.0, math.radians(-8.0), 0.0, thrust, w.time)

    north_at_1_5_m()
    assert ap.start_offboard()
    while w.truth().pos_ned[0] < 5.0:
        north_at_1_5_m()
        w.advance(w.time + 0.05)
    assert -w.truth().pos_ned[2] < 2.5
    start_n = w.truth().pos_ned[0]
    assert ap.return_to_launch()
    path = []
    while w.time < 20.0 and ap.mode is FlightMode.RTL:
        w.advance(w.time + 0.05)
        p = w.truth().pos_ned
        path.append((-p[2], p[0]))
    low = [n for h, n in path if h < 8.0]
    assert min(low) > start_n - 1.5, "moved towards home before it had climbed"
    assert max(h for h, _ in path) == pytest.approx(10.0, abs=1.0)
    assert ap.mode is FlightMode.LAND and abs(w.truth().pos_ned[0]) < 1.5


# ---- parameters, hover thrust, thrust model ------------------------------------------------------

def test_mpc_thr_hover_is_px4s_static_default_and_the_true_hover_stays_internal():
    """mc_pos_control's MPC_THR_HOVER is a parameter (0.5); mc_hover_thrust_estimator's estimate is
    a uORB topic, never written back to it."""
    w = SimWorld(ScenarioConfig())
    assert w.autopilot.px4["MPC_THR_HOVER"] == 0.5
    assert w.autopilot.hover == pytest.approx(DEFAULT_PARAMS.hover_thrust, abs=1e-9)
    assert abs(w.autopilot.hover - 0.5) > 0.05


@pytest.mark.parametrize("a", [0.0, 0.3, 0.7, 1.0])
def test_thr_mdl_fac_follows_functionmotors_updatevalues(a):
    """src/lib/mixer_module/functions/FunctionMotors.hpp `updateValues`: rel_thrust = a x^2 + (1 - a) x."""
    m = ThrustModel(DEFAULT_PARAMS, PX4Params({"THR_MDL_FAC": a}))
    for u in (0.05, 0.3, 0.41, 0.8):  # below the rotor-speed limit
        x = m.motor_command(u)
        assert a * x * x + (1 - a) * x == pytest.approx(u, abs=1e-12)
        assert m.setpoint(m.force(u)) == pytest.approx(u, abs=1e-9)
    assert m.force(m.hover) == pytest.approx(DEFAULT_PARAMS.mass_kg * DEFAULT_PARAMS.gravity)


def test_thr_mdl_fac_changes_the_hover_setpoint():
    linear = ThrustModel(DEFAULT_PARAMS, PX4Params({"THR_MDL_FAC": 0.0})).hover
    quad = ThrustModel(DEFAULT_PARAMS, PX4Params({"THR_MDL_FAC": 1.0})).hover
    assert quad == pytest.approx(linear**2, abs=1e-9) and quad < linear


def test_unknown_or_non_finite_parameters_are_refused():
    p = PX4Params()
    assert not p.set("NO_SUCH_PARAM", 1.0) and not p.set("COM_OF_LOSS_T", math.nan)
    assert p.set("COM_OBL_RC_ACT", 5.7) and p["COM_OBL_RC_ACT"] == 5.0  # an int32 parameter
    with pytest.raises(ValueError):
        PX4Params({"MPC_THR_HOVR": 0.4})


# ---- src/modules/navigator (takeoff, land) ------------------------------------------------------

@pytest.mark.slow  # MuJoCo in the loop for simulated seconds
def test_takeoff_is_done_within_nav_mc_alt_rad_then_holds_the_takeoff_altitude():
    """navigator/takeoff.cpp `Takeoff::on_active`: reached within NAV_MC_ALT_RAD (0.8 m), then
    loiter at the take-off altitude (the last 0.8 m climbed in HOLD)."""
    w = SimWorld(ScenarioConfig())
    ap = w.autopilot
    ap.takeoff(5.0)
    while ap.mode is FlightMode.TAKEOFF and w.time < 10.0:
        w.advance(w.time + 0.01)
    alt_at_done = ap.state().altitude_m
    assert ap.mode is FlightMode.HOLD and 5.0 - 0.8 <= alt_at_done < 5.0 - 0.4
    w.advance(w.time + 4.0)
    assert ap.state().altitude_m == pytest.approx(5.0, abs=0.15)


def test_land_speed_profile_follows_flighttaskauto():
    """FlightTaskAuto `_prepareLandSetpoints`: MPC_Z_VEL_MAX_DN above MPC_LAND_ALT1, MPC_LAND_SPEED
    below MPC_LAND_ALT2, linear between."""
    p = PX4Params()
    assert land_speed(p, 12.0) == 1.5 and land_speed(p, 3.0) == 0.7 and land_speed(p, 5.0) == 0.7
    assert land_speed(p, 7.5) == pytest.approx(0.7 + 0.8 * 0.5)


# ---- src/modules/commander/Commander.cpp -------------------------------------------------------

@pytest.mark.slow  # MuJoCo in the loop for simulated seconds
def test_arming_refused_and_disarm_in_air_needs_force():
    """`Commander::arm`: a failed preflight check refuses arming; `Commander::disarm`: refused in the
    air unless forced (MAV_CMD_COMPONENT_ARM_DISARM param2 = 21196)."""
    w = SimWorld(ScenarioConfig())
    ap = w.autopilot
    ap.arm_refusal = "Preflight Fail: ekf2 missing data"
    assert not ap.arm() and not ap.state().armed
    ap.arm_refusal = None
    ap.takeoff(3.0)
    w.advance(3.0)
    assert not ap.disarm() and ap.state().armed
    assert ap.disarm(force=True) and not ap.state().armed


# ---- src/lib/timesync/Timesync.cpp, mavlink_receiver.cpp `handle_message_landing_target` ----------

def _synced(companion_minus_vehicle_s: float) -> Px4Timesync:
    """PX4's timesync after CONVERGENCE_WINDOW replies of a companion whose clock is ahead by the offset."""
    sync = Px4Timesync()
    now = 10.0
    for _ in range(CONVERGED_AFTER):
        tc1, ts1 = sync.request(now)
        now += 0.002  # 2 ms round trip
        sync.handle(int((now - 0.001 + companion_minus_vehicle_s) * 1e9), ts1, now)
        now += 0.1
    assert sync.converged and sync.offset_s == pytest.approx(companion_minus_vehicle_s, abs=1e-4)
    return sync


def test_landing_target_stamped_on_the_timesync_clock_is_fresh():
    sync = _synced(1000.0)
    now = 80.0
    captured = (now - 0.05 + 1000.0) * 1e6  # 50 ms old, on the companion's clock
    assert landing_target_age(sync, int(captured), now) == pytest.approx(0.05, abs=1e-3)


def test_landing_target_stamped_on_another_clock_is_stale_or_future():
    """A companion stamping with wall time (time.time()) while answering timesync with its monotonic
    clock: PX4's precland drops the target (older than PLD_BTOUT 5 s, or 'in the future')."""
    sync = _synced(1000.0)
    now = 80.0
    wall = (1.7e9 + now) * 1e6
    assert landing_target_age(sync, int(wall), now) == math.inf
    assert landing_target_age(sync, int((now - 30.0 + 1000.0) * 1e6), now) > PX4Params()["PLD_BTOUT"]


def test_before_convergence_px4_stamps_on_arrival():
    sync = Px4Timesync()
    assert landing_target_age(sync, 123, 50.0) == 0.0


# ---- ekf2 origin, commander/HomePosition.cpp, mavlink streams LOCAL_POSITION_NED / HOME_POSITION /
# ---- GPS_GLOBAL_ORIGIN / GLOBAL_POSITION_INT ------------------------------------------------------

def _latest(gcs, kind: str, timeout: float = 3.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        got = gcs.other.get(kind, [])
        if got:
            return got[-1]
        time.sleep(0.05)
    raise AssertionError(f"no {kind}")


def test_local_position_is_from_the_ekf_origin_and_home_is_set_at_arming():
    """EKF2's origin is where it initialised (GPS_GLOBAL_ORIGIN = vehicle_local_position ref_lat/lon/alt):
    LOCAL_POSITION_NED is NED from it, not from home. Home follows the vehicle while it is disarmed
    on the ground and is set at arming (`HomePosition::update`); HOME_POSITION carries its x, y, z in
    the local frame, GLOBAL_POSITION_INT's relative_alt is the height above home."""
    from tagland.frames import geodetic_to_ned
    from tests.companion.fake_vehicle import ServedFake, free_udp_port
    from tests.companion.gcs_listener import GcsListener

    gcs_port = free_udp_port()
    offset = (30.0, -20.0, 1.5)  # powered on 30 m north, 20 m west of here, 1.5 m lower
    with GcsListener(gcs_port) as gcs, ServedFake(free_udp_port(), gcs_port, ekf_origin_offset_ned=offset) as served:
        served.ap.pos = [5.0, 5.0, 0.0]  # carried 5 m north, 5 m east before arming
        time.sleep(2.5)
        served.ap.arm()
        time.sleep(0.3)
        served.ap.pos = [9.0, 1.0, -2.0]  # flown 2 m up, elsewhere: home stays where it armed
        time.sleep(2.5)
        origin = _latest(gcs, "GPS_GLOBAL_ORIGIN")
        home = _latest(gcs, "HOME_POSITION")
        lpos = _latest(gcs, "LOCAL_POSITION_NED")
        gpos = _latest(gcs, "GLOBAL_POSITION_INT")
    o = (origin.latitude * 1e-7, origin.longitude * 1e-7, origin.altitude * 1e-3)
    assert o == pytest.approx((47.397742, 8.545594, 488.0), abs=1e-6)  # PX4 SITL's origin
    assert (home.x, home.y, home.z) == pytest.approx((5.0 - 30.0, 5.0 + 20.0, -1.5), abs=1e-3)
    # HOME_POSITION's geodetic position and its x, y, z agree through the origin (MapProjection)
    assert geodetic_to_ned(o, home.latitude * 1e-7, home.longitude * 1e-7, home.altitude * 1e-3) == pytest.approx(
        (home.x, home.y, home.z), abs=0.02)
    assert (lpos.x, lpos.y, lpos.z) == pytest.approx((9.0 - 30.0, 1.0 + 20.0, -2.0 - 1.5), abs=1e-3)
    assert gpos.relative_alt == pytest.approx(2000, abs=2)  # above home, not above the origin
    assert geodetic_to_ned(o, gpos.lat * 1e-7, gpos.lon * 1e-7, gpos.alt * 1e-3) == pytest.approx(
        (lpos.x, lpos.y, lpos.z), abs=0.02)


def test_ekf_origin_flag_is_checked_at_the_boundary():
    from tagland.errors import UserError
    from tagland.sim.mavlink.vehicle import parse_ekf_origin

    assert parse_ekf_origin("30,-20,1.5") == (30.0, -20.0, 1.5) and parse_ekf_origin(None) == (0.0, 0.0, 0.0)
    for bad in ("1,2", "a,b,c", "nan,0,0", "1e6,0,0", ""):
        with pytest.raises(UserError, match="--ekf-origin"):
            parse_ekf_origin(bad)
