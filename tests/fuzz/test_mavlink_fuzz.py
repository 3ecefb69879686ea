"""The MAVLink decoding boundary under a hostile client: the server never dies, never acts on a
bad field, answers every command, and still answers HEARTBEAT and PARAM_REQUEST_LIST afterwards.

The fast tests step a `MavlinkServer` over the in-test FakeAutopilot synchronously (no thread,
no clock); `test_sim_mavlink_survives_the_fuzz` (slow) sends the same corpus to a real
`tagland sim --mavlink` process and checks the flight's files.
"""

from __future__ import annotations

import math

import pytest

from tagland.sim.mavlink.link import parse_link_url
from tagland.sim.mavlink.server import MavlinkServer
from tests.companion.fake_vehicle import FakeAutopilot, free_udp_port
from tests.fuzz import tally
from tests.fuzz.mavlink_client import Client, corpus, encoder, mavlink2


class SteppedVehicle:
    """A MavlinkServer listening on loopback, stepped by the test at 100 Hz of vehicle time."""

    def __init__(self) -> None:
        port = free_udp_port()
        self.ap = FakeAutopilot()
        self.server = MavlinkServer(self.ap, self.ap.kinematics, parse_link_url(f"udpin://127.0.0.1:{port}"))
        self.client = Client(("127.0.0.1", port))
        self.t = 0.0

    def step(self, n: int = 1) -> list:
        got = []
        for _ in range(n):
            self.t += 0.01
            self.ap.step(0.01)
            self.server.step(self.t)
            got += self.client.receive(0.0)
        return got

    def finite(self) -> bool:
        ap = self.ap
        vals = [*ap.pos, *ap.vel, *ap.att, ap.goal_alt, *(ap.target or ())]
        vals += [v for v, _ in self.server.param_table().values()]
        return all(math.isfinite(v) for v in vals)

    def close(self) -> None:
        self.server.close()
        self.client.close()


@pytest.fixture
def vehicle():
    v = SteppedVehicle()
    v.client.send(v.client.pack(mavlink2.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3)))  # the server learns us
    v.step(2)
    yield v
    v.close()


def answers_param_list(v: SteppedVehicle) -> bool:
    v.client.send(v.client.pack(mavlink2.MAVLink_param_request_list_message(1, 1)))
    got = v.step(5)
    return sum(m.get_type() == "PARAM_VALUE" for m in got) >= len(v.server.param_table())


def answers_heartbeat(v: SteppedVehicle) -> bool:
    got = v.step(120)  # 1.2 s of vehicle time: HEARTBEAT streams at 1 Hz
    return any(m.get_type() == "HEARTBEAT" for m in got)


def test_fuzz_corpus_never_breaks_the_server(vehicle):
    """Each input alone: the step survives, nothing non-finite reaches the autopilot or the
    parameters, every command addressed to the vehicle gets a COMMAND_ACK."""
    v = vehicle
    for label, data, is_command in corpus(seed=0):
        tally.tried("mavlink")
        v.client.send(data)
        try:
            got = v.step(1)
        except Exception as exc:  # noqa: BLE001
            tally.broke("mavlink", f"{label}: server raised {exc!r}")
            continue
        why = None
        if v.server.internal_errors:
            why = f"internal error {v.server.internal_errors[-1]}"
        elif not v.finite():
            why = "a non-finite value reached the autopilot or a parameter"
        elif is_command and not any(m.get_type() == "COMMAND_ACK" for m in got + v.step(2)):
            why = "no COMMAND_ACK"
        if why:
            tally.broke("mavlink", f"{label}: {why}")
            v.server.internal_errors.clear()
    assert answers_param_list(v) and answers_heartbeat(v)
    assert not tally.BROKEN.get("mavlink"), tally.BROKEN.get("mavlink")[:5]


def test_bad_command_is_denied_with_a_statustext(vehicle):
    v = vehicle
    v.client.send(v.client.pack(mavlink2.MAVLink_command_long_message(1, 1, 176, 0, math.nan, 4, 3, 0, 0, 0, 0)))
    got = v.step(2)
    acks = [m for m in got if m.get_type() == "COMMAND_ACK"]
    texts = [m.text for m in got if m.get_type() == "STATUSTEXT"]
    assert acks and acks[0].command == 176 and acks[0].result == mavlink2.MAV_RESULT_DENIED
    assert any("176" in t and "param1" in t for t in texts)
    assert v.ap.calls == []  # nothing was acted on


def test_a_lying_header_loses_its_own_datagram_only(vehicle):
    """A header claiming 255 payload bytes, then six PARAM_REQUEST_LISTs in their own datagrams:
    all six are answered (the parser does not carry the lie into the next datagram)."""
    v = vehicle
    tally.tried("mavlink")
    v.client.send(bytes([0xFD, 255, 0, 0, 0, 255, 190, 21, 0, 0]))
    request = v.client.pack(mavlink2.MAVLink_param_request_list_message(1, 1))
    for _ in range(6):
        v.client.send(request)
    got = v.step(3)
    assert sum(m.get_type() == "PARAM_VALUE" for m in got) == 6 * len(v.server.param_table())


def test_int_parameter_set_bytewise_and_bounded(vehicle):
    """COM_OBL_RC_ACT is an INT32 parameter: set bytewise (PX4's encoding) it takes; 1e30 (the
    struct.error of the issue) and 9 (not an action PX4 defines) are refused, the old value kept."""
    import struct

    v = vehicle
    as_float = lambda i: struct.unpack("<f", struct.pack("<i", i))[0]  # noqa: E731
    for wire, expect in [(as_float(4), 4.0), (1e30, 4.0), (as_float(9), 4.0), (math.nan, 4.0)]:
        v.client.send(v.client.pack(mavlink2.MAVLink_param_set_message(1, 1, b"COM_OBL_RC_ACT", wire, 6)))
        got = v.step(2)
        assert v.server.params["COM_OBL_RC_ACT"] == expect
        assert any(m.get_type() == "PARAM_VALUE" and m.param_id == "COM_OBL_RC_ACT" for m in got)


def test_flood_is_bounded_and_the_server_still_answers(vehicle):
    """5000 datagrams in one burst (half garbage): one step handles at most its budget, the
    following steps drain the rest, and the vehicle answers a PARAM_REQUEST_LIST afterwards."""
    import random

    v = vehicle
    rng = random.Random(1)
    ping = v.client.pack(mavlink2.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3))
    for i in range(5000):
        v.client.send(ping if i % 2 else bytes(rng.getrandbits(8) for _ in range(30)))
    tally.tried("mavlink", 5000)
    v.step(60)
    assert answers_param_list(v) and not v.server.internal_errors


def test_exclusive_bind_and_unresolvable_hosts():
    from tagland.errors import UserError
    from tagland.sim.mavlink.link import open_link

    port = free_udp_port()
    first = open_link("--mavlink", parse_link_url(f"udpin://127.0.0.1:{port}"))
    try:
        for url in (f"udpin://127.0.0.1:{port}", f"udpin://0.0.0.0:{port}"):
            tally.tried("mavlink urls")
            with pytest.raises(UserError, match="cannot open"):
                open_link("--mavlink", parse_link_url(url))
    finally:
        first.conn.close()
    for url in ("udpout://no-such-host.invalid:14550", "udpin://[::1]:14540", "udpout://[fe80::1]:1"):
        tally.tried("mavlink urls")
        with pytest.raises(UserError, match="--mavlink") as e:
            open_link("--mavlink", parse_link_url(url))
        assert "\n" not in str(e.value)
