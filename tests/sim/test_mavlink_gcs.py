"""What a ground station sees on connecting: PX4-named parameters, honest SYS_STATUS, FTP NAKs.

The server is stepped in the test's own thread against a pymavlink client on loopback UDP.
"""

from __future__ import annotations

import struct
import time

import pytest

from tagland.sim.mavlink import ftp
from tagland.sim.mavlink.link import parse_link_url
from tagland.sim.mavlink.server import MavlinkServer
from tagland.sim.mavlink.telemetry import GEOFENCE
from tagland.sim.px4_params import FlightControllerParams
from tests.companion.fake_vehicle import FakeAutopilot, free_udp_port

MAG, BARO, BATTERY, RC = 0x4, 0x8, 0x2000000, 0x10000


class _Gcs:
    def __init__(self) -> None:
        from pymavlink import mavutil

        port = free_udp_port()
        self.client = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255, source_component=190)
        self.ap = FakeAutopilot()
        self.ap.c = FlightControllerParams(xy_p=0.91, att_p=(6.1, 6.2, 2.3))  # as the simulated autopilot holds it
        self.server = MavlinkServer(self.ap, self.ap.kinematics, parse_link_url(f"udpout://127.0.0.1:{port}"))
        self.t = 0.0
        self.wait("HEARTBEAT")  # the client learns the vehicle's address from its first datagram

    def wait(self, kind: str, until=lambda m: True, timeout: float = 3.0) -> list:
        """Step the vehicle until a `kind` message passes `until`; every `kind` seen, in order."""
        seen = []
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.t += 0.01
            self.server.step(self.t)
            while (m := self.client.recv_match(type=kind, blocking=False)) is not None:
                seen.append(m)
                if until(m):
                    return seen
            time.sleep(0.002)
        raise AssertionError(f"no {kind} within {timeout} s (seen {len(seen)})")

    def close(self) -> None:
        self.server.close()
        self.client.close()


@pytest.fixture()
def gcs():
    g = _Gcs()
    yield g
    g.close()


def test_parameters_carry_px4_names_and_the_autopilots_values(gcs):
    gcs.client.mav.param_request_list_send(1, 1)
    got = {}

    def all_in(m) -> bool:
        got[m.param_id] = m
        return len(got) == m.param_count

    gcs.wait("PARAM_VALUE", all_in)
    assert {"MIS_TAKEOFF_ALT", "COM_OF_LOSS_T", "COM_OBL_RC_ACT", "MPC_THR_HOVER", "MPC_XY_P", "MPC_TILTMAX_AIR",
            "MC_ROLL_P", "MC_YAW_P", "LNDMC_XY_VEL_MAX", "COM_DISARM_LAND"} <= set(got)
    assert got["MPC_XY_P"].param_value == pytest.approx(0.91)
    assert got["MC_PITCH_P"].param_value == pytest.approx(6.2) and got["MC_YAW_P"].param_value == pytest.approx(2.3)
    assert sorted(m.param_index for m in got.values()) == list(range(len(got)))
    assert not any(name.startswith("MC_ROLLRATE_P") for name in got)  # not PX4's unit: not under PX4's name


def test_read_only_parameters_keep_their_value_and_say_so(gcs):
    gcs.client.mav.param_set_send(1, 1, b"MPC_XY_P", 2.0, 9)
    reply = gcs.wait("PARAM_VALUE", lambda m: m.param_id == "MPC_XY_P")[-1]
    assert reply.param_value == pytest.approx(0.91)
    assert any("read-only" in m.text for m in gcs.wait("STATUSTEXT"))
    gcs.client.mav.param_set_send(1, 1, b"MIS_TAKEOFF_ALT", 5.0, 9)
    assert gcs.wait("PARAM_VALUE", lambda m: m.param_id == "MIS_TAKEOFF_ALT")[-1].param_value == 5.0
    assert gcs.server.params["MIS_TAKEOFF_ALT"] == 5.0


def test_sys_status_claims_only_what_the_vehicle_has(gcs):
    m = gcs.wait("SYS_STATUS")[-1]
    for absent in (MAG, BARO, BATTERY, RC, GEOFENCE):
        assert not m.onboard_control_sensors_present & absent
    assert m.onboard_control_sensors_present & 0x1 and m.onboard_control_sensors_present & 0x20  # gyro, GPS
    assert m.onboard_control_sensors_health & GEOFENCE  # not breached: no "fence breach" in a GCS
    assert (m.voltage_battery, m.current_battery, m.battery_remaining) == (65535, -1, -1)


def _ftp_request(seq: int, opcode: int, path: bytes = b"") -> list[int]:
    head = struct.pack("<HBBBBBBI", seq, 7, opcode, len(path), 0, 0, 0, 0)
    return list((head + path).ljust(251, b"\0"))


def test_ftp_requests_get_a_nak_at_once(gcs):
    gcs.client.mav.file_transfer_protocol_send(0, 1, 1, _ftp_request(41, 4, b"@PARAM/param.pck?withdefaults=1"))
    m = gcs.wait("FILE_TRANSFER_PROTOCOL", timeout=1.0)[-1]
    seq, session, opcode, size, req_opcode = struct.unpack_from("<HBBBB", bytes(m.payload))
    assert (seq, session, opcode, size, req_opcode) == (42, 7, ftp.OP_NAK, 1, 4)
    assert m.payload[12] == ftp.ERR_FILE_NOT_FOUND
    assert (m.target_system, m.target_component) == (255, 190)


def test_ftp_reply_rules():
    ack = ftp.reply(_ftp_request(65535, ftp.OP_RESET_SESSIONS))
    assert len(ack) == 251 and struct.unpack_from("<HBBBB", ack) == (0, 7, ftp.OP_ACK, 0, ftp.OP_RESET_SESSIONS)
    read = ftp.reply(_ftp_request(3, 5))  # ReadFile of a session that was never opened
    assert read[3] == ftp.OP_NAK and read[12] == ftp.ERR_INVALID_SESSION
    assert ftp.reply(_ftp_request(3, ftp.OP_NAK)) is None  # a reply is never answered
    assert ftp.reply([1, 2, 3]) is None
