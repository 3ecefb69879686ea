"""The MAVLink server against the real MAVSDK client over real loopback UDP (fake autopilot)."""

from __future__ import annotations

import asyncio
import time

import pytest

from tagland.sim.mavlink import px4_modes
from tagland.sim.mavlink.link import parse_link_url
from tagland.errors import UserError
from tagland.types import FlightMode
from tests.companion.fake_vehicle import ServedFake, free_udp_port


@pytest.mark.parametrize("mode", [FlightMode.TAKEOFF, FlightMode.HOLD, FlightMode.OFFBOARD, FlightMode.LAND])
def test_px4_custom_mode_round_trip(mode):
    assert px4_modes.decode_custom_mode(px4_modes.encode_custom_mode(mode)) == mode


def test_px4_custom_mode_known_values():
    # PX4 AUTO.LOITER = main 4, sub 3; OFFBOARD = main 6 (px4_custom_mode.h)
    assert px4_modes.encode_custom_mode(FlightMode.HOLD) == (4 << 16) | (3 << 24)
    assert px4_modes.encode_custom_mode(FlightMode.OFFBOARD) == 6 << 16
    assert px4_modes.base_mode(FlightMode.HOLD, armed=True) & px4_modes.FLAG_SAFETY_ARMED
    assert not px4_modes.base_mode(FlightMode.HOLD, armed=False) & px4_modes.FLAG_SAFETY_ARMED


@pytest.mark.parametrize("bad", ["udp:14540", "udpout://:14540", "http://x:1", "udpin://127.0.0.1:99999", ""])
def test_bad_link_urls(bad):
    with pytest.raises(UserError, match="--mavlink"):
        parse_link_url(bad)


def test_link_url_spellings():
    assert str(parse_link_url("udp://127.0.0.1:14540")) == "udpout://127.0.0.1:14540"  # PX4 SITL style
    assert str(parse_link_url("udp://:14540")) == "udpin://:14540"  # MAVSDK's legacy listening spelling
    assert parse_link_url("tcpout://localhost:5760").pymavlink_device() == "tcp:localhost:5760"


async def _fly_fake(port: int, served: ServedFake) -> dict:
    from mavsdk.asyncio import Configuration, ComponentType, Mavsdk
    from mavsdk.asyncio.plugins.action import ActionAsync, ActionError
    from mavsdk.asyncio.plugins.offboard import Attitude, OffboardAsync
    from mavsdk.asyncio.plugins.telemetry import FlightMode as MFM, TelemetryAsync

    out: dict = {}
    cfg = Configuration.create_with_component_type(ComponentType.COMPANION_COMPUTER)
    async with Mavsdk(cfg) as m:
        await m.add_any_connection(f"udpin://127.0.0.1:{port}")
        system = await m.first_autopilot(timeout_s=5.0)
        assert system is not None
        action, offboard, tel = ActionAsync(system), OffboardAsync(system), TelemetryAsync(system)
        with pytest.raises(ActionError):  # PX4 refuses takeoff while disarmed
            await action.takeoff()
        await action.set_takeoff_altitude(3.0)
        out["takeoff_alt"] = await action.get_takeoff_altitude()
        await action.arm()
        await action.takeoff()
        async def until(gen, pred, timeout=8.0):
            async def inner():
                async for v in gen:
                    if pred(v):
                        return v
            return await asyncio.wait_for(inner(), timeout)
        await until(tel.subscribe_position(), lambda p: p.relative_altitude_m > 2.9)
        await until(tel.subscribe_flight_mode(), lambda fm: fm == MFM.HOLD)
        await offboard.set_attitude(Attitude(10.0, -5.0, 0.0, 0.5))
        await offboard.start()
        await until(tel.subscribe_flight_mode(), lambda fm: fm == MFM.OFFBOARD)
        e = await until(tel.subscribe_attitude_euler(), lambda e: abs(e.roll_deg - 10.0) < 0.5)
        out["roll_deg"], out["pitch_deg"] = e.roll_deg, e.pitch_deg
        await offboard.stop()
        await until(tel.subscribe_flight_mode(), lambda fm: fm == MFM.HOLD)
        await action.land()
        await until(tel.subscribe_armed(), lambda a: not a, timeout=10.0)
    return out


def test_mavsdk_flies_the_served_fake():
    port = free_udp_port()
    with ServedFake(port) as served:
        out = asyncio.run(_fly_fake(port, served))
    assert out["takeoff_alt"] == pytest.approx(3.0)
    assert out["roll_deg"] == pytest.approx(10.0, abs=0.5)
    assert out["pitch_deg"] == pytest.approx(-5.0, abs=0.5)
    calls = served.ap.calls
    assert calls.index("arm") < calls.index("takeoff 3.0") < calls.index("offboard") < calls.index("land")
    assert served.server.attitude_targets > 5


def test_offboard_loss_failsafe_switches_to_hold():
    port = free_udp_port()

    async def run(served: ServedFake):
        from mavsdk.asyncio import Configuration, ComponentType, Mavsdk
        from mavsdk.asyncio.plugins.action import ActionAsync
        from mavsdk.asyncio.plugins.offboard import Attitude, OffboardAsync

        cfg = Configuration.create_with_component_type(ComponentType.COMPANION_COMPUTER)
        async with Mavsdk(cfg) as m:
            await m.add_any_connection(f"udpin://127.0.0.1:{port}")
            system = await m.first_autopilot(timeout_s=5.0)
            action, offboard = ActionAsync(system), OffboardAsync(system)
            await action.arm()
            await action.takeoff()
            await asyncio.sleep(1.6)
            await offboard.set_attitude(Attitude(0.0, 0.0, 0.0, 0.5))
            await offboard.start()
            await asyncio.sleep(0.5)
            served.paused.set()  # the link goes silent: no more setpoints reach the vehicle
            t_cut = time.monotonic()
            while served.ap.mode == FlightMode.OFFBOARD and time.monotonic() - t_cut < 5:
                await asyncio.sleep(0.01)
            return time.monotonic() - t_cut

    with ServedFake(port) as served:
        dt = asyncio.run(run(served))
    assert served.ap.mode == FlightMode.HOLD
    assert served.server.failsafes and "offboard lost" in served.server.failsafes[0].reason
    assert 0.9 < dt < 3.0  # COM_OF_LOSS_T = 1 s (not at once; the upper bound leaves room for a loaded machine)


def test_a_ground_station_on_the_second_link():
    """What QGroundControl / MAVProxy do on connect, on the GCS link (pymavlink as the GCS)."""
    from tests.companion.gcs_listener import GcsListener

    port, gcs_port = free_udp_port(), free_udp_port()
    with GcsListener(gcs_port) as gcs, ServedFake(port, gcs_port=gcs_port):
        t0 = time.monotonic()
        while not gcs.modes and time.monotonic() - t0 < 5:
            time.sleep(0.05)
        gcs.conn.mav.param_request_list_send(1, 1)
        gcs.conn.mav.mission_request_list_send(1, 1, 0)
        t0 = time.monotonic()
        while time.monotonic() - t0 < 3 and not ("MISSION_COUNT" in gcs.other and len(gcs.other.get("PARAM_VALUE", [])) >= 5):
            time.sleep(0.05)
    assert gcs.modes and gcs.modes[-1][3] == 12  # MAV_AUTOPILOT_PX4
    assert gcs.attitude  # the telemetry streams reach the GCS link too
    params = {m.param_id: m.param_value for m in gcs.other["PARAM_VALUE"]}
    assert params["MIS_TAKEOFF_ALT"] == pytest.approx(2.5) and params["COM_OF_LOSS_T"] == pytest.approx(1.0)
    assert gcs.other["MISSION_COUNT"][-1].count == 0
