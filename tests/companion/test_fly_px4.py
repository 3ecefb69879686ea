"""`tagland fly` against PX4's behaviours (served by the fake vehicle over real MAVSDK and loopback
UDP): each exit ends with the vehicle in a safe mode. Each test names the PX4 source it follows;
the simulated vehicle's side is tests/sim/test_px4_conformance.py."""

from __future__ import annotations

import json
import threading
import time

import pytest

from tagland.config.fly import FlyConfig
from tagland.companion.fly import fly
from tagland.companion.mavsdk_link import FlyError, MavsdkLink
from tagland.errors import UserError
from tagland.types import FlightMode
from tests.companion.fake_vehicle import ServedFake, free_udp_port
from tests.companion.fly_harness import LOADED_MACHINE_WATCHDOG, ScriptedPilot, SyntheticCamera

pytestmark = pytest.mark.slow  # real time over MAVSDK: a few seconds each


def _cfg(port: int, camera: str, out, **kw) -> FlyConfig:
    kw.setdefault("max_duration_s", 30.0)
    kw.setdefault("watchdog", LOADED_MACHINE_WATCHDOG)  # about PX4's parameters and modes, not the watchdog
    return FlyConfig(connect=f"udpin://127.0.0.1:{port}", camera=camera, out=str(out), connect_timeout_s=5.0, **kw)


def _when(pred, timeout: float) -> bool:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if pred():
            return True
        time.sleep(0.01)
    return False


def _fly(port, cam, out, **kw):
    return fly(_cfg(port, cam.url, out, **kw), pilot_factory=lambda cfg, td: ScriptedPilot(roll_deg=5.0),
               say=lambda s: None)


@pytest.mark.parametrize("obl,words", [(0, "Return"), (3, "Return"), (1, "Return"), (7, "disarm")])
def test_offboard_loss_that_is_not_hold_or_land_refuses_before_arming(tmp_path, obl, words):
    """commander/failsafe/failsafe.cpp `fromOffboardLossActParam` (+ PR 26289: Position without RC ->
    NAV_RCL_ACT, default Return): fly refuses with one line, nothing armed."""
    port = free_udp_port()
    with ServedFake(port, px4_params={"COM_OBL_RC_ACT": obl}) as vehicle, SyntheticCamera() as cam:
        with pytest.raises(UserError, match=f"COM_OBL_RC_ACT = {obl}") as err:
            _fly(port, cam, tmp_path / "fly")
        assert "arm" not in vehicle.ap.calls and not vehicle.ap.armed
    assert "\n" not in str(err.value) and words in str(err.value) and "--set-failsafe" in str(err.value)
    assert not (tmp_path / "fly").exists()  # nothing half-written


def test_set_failsafe_sets_hold_for_the_flight_and_restores_both_parameters(tmp_path):
    """MAVSDK's take-off writes MIS_TAKEOFF_ALT and PX4 saves it: fly puts it and COM_OBL_RC_ACT back."""
    port = free_udp_port()
    with ServedFake(port, px4_params={"COM_OBL_RC_ACT": 0, "MIS_TAKEOFF_ALT": 2.5}) as vehicle, SyntheticCamera() as cam:
        seen = {}

        def watch():
            if _when(lambda: vehicle.ap.mode == FlightMode.OFFBOARD, 20.0):
                seen["obl"] = vehicle.server.params["COM_OBL_RC_ACT"]
                seen["alt"] = vehicle.server.params["MIS_TAKEOFF_ALT"]
        th = threading.Thread(target=watch, daemon=True)
        th.start()
        with pytest.raises(FlyError, match="no landing after"):
            _fly(port, cam, tmp_path / "fly", set_failsafe="hold", max_duration_s=8.0)
        th.join(timeout=5)
        after = (vehicle.server.params["COM_OBL_RC_ACT"], vehicle.server.params["MIS_TAKEOFF_ALT"])
        assert vehicle.ap.mode == FlightMode.HOLD
    assert seen == {"obl": 5.0, "alt": 3.0}  # Hold during the flight; the scripted pilot's 3 m take-off
    assert after == (0.0, 2.5)
    summary = json.loads((tmp_path / "fly" / "summary.json").read_text())
    assert summary["realtime"]["px4_parameters"]["COM_OBL_RC_ACT"] == 0 and not summary["realtime"]["px4_not_restored"]


def test_refused_arming_is_reported_with_px4s_statustext(tmp_path):
    """commander `Commander::arm`: preflight failure -> TEMPORARILY_REJECTED, reason in STATUSTEXT."""
    port = free_udp_port()
    with ServedFake(port) as vehicle, SyntheticCamera() as cam:
        vehicle.ap.arm_refusal = "Preflight Fail: ekf2 missing data"
        vehicle.ap.arm = lambda: False
        with pytest.raises(FlyError, match=r"PX4 refused arming: .*\(Preflight Fail: ekf2 missing data\)") as err:
            _fly(port, cam, tmp_path / "fly")
        assert not vehicle.ap.armed
    assert "\n" not in str(err.value)


def test_no_setpoint_set_on_the_first_start_is_resent_and_retried(tmp_path, monkeypatch):
    """MAVSDK clears its offboard setpoint on heartbeats outside OFFBOARD (offboard_impl.cpp): the first
    start may say NO_SETPOINT_SET. fly sends the setpoint again and retries; the flight goes on."""
    from mavsdk.plugins.offboard import OffboardError, OffboardResult

    real = MavsdkLink._offboard_start_blocking
    calls = []

    def first_fails(self):
        calls.append(time.monotonic())
        if len(calls) == 1:
            raise OffboardError(OffboardResult.NO_SETPOINT_SET, "start")
        return real(self)

    monkeypatch.setattr(MavsdkLink, "_offboard_start_blocking", first_fails)
    port = free_udp_port()
    with ServedFake(port) as vehicle, SyntheticCamera() as cam:
        reached = {}
        threading.Thread(target=lambda: reached.setdefault(
            "offboard", _when(lambda: vehicle.ap.mode == FlightMode.OFFBOARD, 20.0)), daemon=True).start()
        with pytest.raises(FlyError, match="no landing after"):
            _fly(port, cam, tmp_path / "fly", max_duration_s=8.0)
        assert vehicle.ap.mode == FlightMode.HOLD
    assert reached["offboard"] and len(calls) == 2
    events = [e["event"] for e in json.loads((tmp_path / "fly" / "summary.json").read_text())["autopilot_events"]]
    assert any("NO_SETPOINT_SET" in e for e in events)


def test_no_setpoint_set_every_time_ends_within_the_bound_in_hold(tmp_path, monkeypatch):
    from mavsdk.plugins.offboard import OffboardError, OffboardResult

    def always(self):
        raise OffboardError(OffboardResult.NO_SETPOINT_SET, "start")

    monkeypatch.setattr(MavsdkLink, "_offboard_start_blocking", always)
    port = free_udp_port()
    with ServedFake(port) as vehicle, SyntheticCamera() as cam:
        with pytest.raises(FlyError, match=r"refused offboard 5 times \(last: NO_SETPOINT_SET\)"):
            _fly(port, cam, tmp_path / "fly")
        assert vehicle.ap.mode == FlightMode.HOLD and vehicle.ap.armed


def test_autopilot_leaving_offboard_to_position_without_rc_is_held(tmp_path):
    """PX4 <= 1.16.0 falls back to Position without RC (stickless); nobody chose it: fly commands HOLD."""
    port = free_udp_port()
    with ServedFake(port) as vehicle, SyntheticCamera() as cam:
        def switch():
            if _when(lambda: vehicle.ap.mode == FlightMode.OFFBOARD, 20.0):
                time.sleep(1.5)
                vehicle.ap.mode = FlightMode.POSITION  # PX4 switching by itself
        threading.Thread(target=switch, daemon=True).start()
        with pytest.raises(FlyError, match=r"left offboard by itself \(now position.*no RC.*HOLD commanded") as err:
            _fly(port, cam, tmp_path / "fly")
        assert vehicle.ap.mode == FlightMode.HOLD
    assert "\n" not in str(err.value)
