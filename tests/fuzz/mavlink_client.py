"""A hostile MAVLink client on loopback UDP, and the corpus it sends.

`corpus()` is the bounded set of inputs of the MAVLink fuzz: random bytes, truncated and
oversized frames, every MAV_CMD id (COMMAND_LONG and COMMAND_INT) with NaN, +-inf and
out-of-range params, every parameter set to what it cannot hold, broken attitude setpoints.
"""

from __future__ import annotations

import math
import os
import random
import select
import socket
import time

os.environ.setdefault("MAVLINK20", "1")
from pymavlink.dialects.v20 import common as mavlink2  # noqa: E402

BAD_FLOATS = [math.nan, math.inf, -math.inf, 1e30, -1e30, -1.0, 3.5, 1e9]
PARAMS = ["MIS_TAKEOFF_ALT", "COM_OF_LOSS_T", "COM_OBL_RC_ACT", "MPC_THR_HOVER", "NO_SUCH_PARAM"]


def encoder() -> mavlink2.MAVLink:
    return mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)


class Client:
    """Sends raw datagrams to a vehicle and reads what it answers (each datagram parsed alone)."""

    def __init__(self, vehicle: tuple[str, int] | None = None) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.vehicle = vehicle  # None: learn it from the first datagram received (a udpout vehicle)
        self.mav = encoder()

    @property
    def port(self) -> int:
        return self.sock.getsockname()[1]

    def send(self, data: bytes) -> None:
        self.sock.sendto(data, self.vehicle)

    def pack(self, msg) -> bytes:
        return msg.pack(self.mav)

    def receive(self, timeout: float = 0.0) -> list:
        out, deadline = [], time.monotonic() + timeout
        while True:
            wait = max(0.0, deadline - time.monotonic())
            if not select.select([self.sock], [], [], wait)[0]:
                return out
            data, addr = self.sock.recvfrom(65535)
            self.vehicle = self.vehicle or addr
            parser = encoder()
            parser.robust_parsing = True
            out += [m for m in (parser.parse_buffer(data) or []) if m.get_type() != "BAD_DATA"]

    def close(self) -> None:
        self.sock.close()


def command_long(cmd: int, params: list[float]):
    return mavlink2.MAVLink_command_long_message(1, 1, cmd, 0, *params)


def command_int(cmd: int, params: list[float]):
    p = params
    xy = [int(v) if math.isfinite(v) and abs(v) < 2**31 else 2**31 - 1 for v in p[4:6]]
    return mavlink2.MAVLink_command_int_message(1, 1, 0, cmd, 0, 0, p[0], p[1], p[2], p[3], xy[0], xy[1], p[6])


def command_ids() -> list[int]:
    """Every MAV_CMD of common.xml, and ids no dialect defines."""
    known = sorted(k for k in mavlink2.enums["MAV_CMD"] if k < 65536 and not str(mavlink2.enums["MAV_CMD"][k].name).endswith("ENUM_END"))
    return known + [0, 1, 65535, 12345]


def corpus(seed: int = 0):
    """(label, datagram bytes, is_command) for every input of the bounded MAVLink fuzz."""
    rng = random.Random(seed)
    mav = encoder()
    pack = lambda m: m.pack(mav)  # noqa: E731
    good = pack(mavlink2.MAVLink_param_request_list_message(1, 1))
    # random bytes, with and without a MAVLink start byte
    for i in range(200):
        n = rng.choice([1, 5, 12, 40, 280, 1500])
        head = rng.choice([b"", b"\xfd", b"\xfe"])
        yield "random bytes", head + bytes(rng.getrandbits(8) for _ in range(n)), False
    # truncated frames, and headers that claim more than their datagram holds
    for i in range(60):
        cut = rng.randrange(1, len(good))
        yield "truncated frame", good[:cut], False
    for claim in (255, 200, 64):
        yield "oversized header", bytes([0xFD, claim, 0, 0, 0, 255, 190, 21, 0, 0]), False
        yield "oversized header + garbage", bytes([0xFD, claim, 0, 0, 0, 255, 190, 76, 0, 0]) + b"\x00" * 20, False
    # every command id, both encodings, with every bad value in every param
    for cmd in command_ids():
        for bad in BAD_FLOATS:
            params = [bad] * 7
            yield "command (all params bad)", pack(command_long(cmd, params)), True
            yield "command_int (all params bad)", pack(command_int(cmd, params)), True
    for cmd in (20, 21, 22, 176, 400, 511, 512, 520):
        for slot in range(7):
            for bad in BAD_FLOATS:
                params = [1.0, 4.0, 3.0, 0.0, 0.0, 0.0, 500.0]
                params[slot] = bad
                yield "known command, one param bad", pack(command_long(cmd, params)), True
                yield "known command_int, one param bad", pack(command_int(cmd, params)), True
    # parameters set to what they cannot hold (floats, and int bit patterns)
    for name in PARAMS:
        for bad in BAD_FLOATS + [float.fromhex("0x1.fffffep+127"), 5.6e-45]:
            yield "param_set", pack(mavlink2.MAVLink_param_set_message(1, 1, name.encode(), bad, 6)), False
            yield "param_set", pack(mavlink2.MAVLink_param_set_message(1, 1, name.encode(), bad, 9)), False
        yield "param_request_read", pack(mavlink2.MAVLink_param_request_read_message(1, 1, name.encode(), -1)), False
    for index in (-2, -1, 0, 3, 4, 32767):
        yield "param_request_read", pack(mavlink2.MAVLink_param_request_read_message(1, 1, b"", index)), False
    # attitude setpoints the vehicle cannot fly
    for q in ([math.nan, 0, 0, 0], [0, 0, 0, 0], [math.inf, 0, 0, 1], [1e30, 1e30, 0, 0], [1, 0, 0, 0]):
        for thrust in (0.5, math.nan, -math.inf, 2.0, -0.5):
            msg = mavlink2.MAVLink_set_attitude_target_message(0, 1, 1, 0, q, 0, 0, 0, thrust)
            yield "set_attitude_target", pack(msg), False
    # the same message many times in one datagram (a flood in one packet)
    yield "flood in one datagram", good * 200, False
