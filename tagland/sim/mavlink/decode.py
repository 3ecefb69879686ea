"""The MAVLink decoding boundary of the simulated vehicle: bytes from a client -> checked messages.

Everything a client sends enters the server here and nowhere else (`Inbox.read`), so the rest of
the server only ever sees messages whose fields it can use:

- UDP is parsed per datagram with a fresh parser state: a header that claims more bytes than its
  datagram holds loses that datagram only, never the valid traffic that follows (TCP is a
  stream, so its parser carries over between reads);
- bytes that are not MAVLink, bad CRCs and unknown message ids are counted and dropped;
- every field the server uses is checked finite and in range (`problem`); a message that fails
  comes out as a `Rejected` with a one-line reason, which the server answers (COMMAND_ACK
  MAV_RESULT_DENIED for a command, STATUSTEXT for everything) instead of acting on it;
- PARAM_SET of an integer parameter is decoded bytewise (PX4's encoding, the same the server
  uses to send them), and its value checked against the parameter's PX4 range;
- the messages handled per step and those waiting are bounded, so a flood delays the flood only.
"""

from __future__ import annotations

import contextlib
import io
import math
import struct
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass

# Commands the server implements -> checks of the params it reads (1..7; the others are never read,
# so anything goes there). `nan_ok` params may be NaN (MAVLink's "use the default"), never +-inf.
_U8 = (0.0, 255.0)
_MSG_ID = (0.0, 2.0**24 - 1)
COMMAND_PARAMS: dict[int, dict[int, tuple[str, tuple[float, float]]]] = {
    20: {},  # NAV_RETURN_TO_LAUNCH
    21: {},  # NAV_LAND (here, now)
    # NAV_TAKEOFF: param7 altitude AMSL (NaN: MIS_TAKEOFF_ALT above home); a physical AMSL range
    22: {7: ("nan_ok", (-1000.0, 10000.0))},
    176: {1: ("integer", _U8), 2: ("integer", _U8), 3: ("integer", _U8)},  # DO_SET_MODE: base, main, sub
    400: {1: ("integer", (0.0, 1.0))},  # COMPONENT_ARM_DISARM: param1 arm (param2, force, is not read)
    # SET_MESSAGE_INTERVAL: message id, interval us (-1 off, 0 default, else at most 1 kHz .. one a day)
    511: {1: ("integer", _MSG_ID), 2: ("interval", (1000.0, 86_400e6))},
    512: {1: ("integer", _MSG_ID)},  # REQUEST_MESSAGE
    520: {},  # REQUEST_AUTOPILOT_CAPABILITIES
}
# PX4's ranges of the parameters the server holds (PX4 parameter metadata)
PARAM_RANGES: dict[str, tuple[float, float]] = {
    "MIS_TAKEOFF_ALT": (0.0, 80.0),
    "COM_OF_LOSS_T": (0.0, 60.0),
    "COM_OBL_RC_ACT": (0.0, 7.0),
    "MPC_THR_HOVER": (0.1, 0.8),
}
PARAM_INT32 = 6
MAX_PENDING = 2000  # decoded messages waiting for the next steps; beyond this a flood is dropped


@dataclass(frozen=True)
class Rejected:
    """A message the server must not act on, and why (one line, fits a STATUSTEXT after its prefix)."""

    msg: object  # the pymavlink message
    reason: str


@dataclass(frozen=True)
class Accepted:
    msg: object
    param_value: float | None = None  # PARAM_SET: the value decoded (integers bytewise)


def _float_problem(name: str, v: float, rule: str, lo: float, hi: float) -> str | None:
    if rule == "nan_ok" and math.isnan(v):
        return None
    if not math.isfinite(v):
        return f"{name} {v!r} is not finite"
    if rule == "interval" and v in (-1.0, 0.0):
        return None
    if rule == "integer" and v != int(v):
        return f"{name} {v!r} is not an integer"
    if not lo <= v <= hi:
        return f"{name} {v:g} out of range {lo:g}..{hi:g}"
    return None


def command_problem(msg) -> str | None:
    """Why COMMAND_LONG / COMMAND_INT `msg` cannot be executed, or None (unknown commands pass:
    the server answers them MAV_RESULT_UNSUPPORTED without reading their params)."""
    spec = COMMAND_PARAMS.get(msg.command)
    if spec is None:
        return None
    is_int = msg.get_type() == "COMMAND_INT"
    for index, (rule, (lo, hi)) in spec.items():
        # COMMAND_INT carries params 5..7 as x (int), y (int), z (float)
        v = float({5: msg.x, 6: msg.y, 7: msg.z}[index] if is_int and index >= 5 else getattr(msg, f"param{index}"))
        why = _float_problem(f"param{index}", v, rule, lo, hi)
        if why:
            return f"command {msg.command}: {why}"
    return None


def param_set_value(msg, params: dict[str, tuple[float, int]]) -> tuple[float | None, str | None]:
    """(value, None) for a PARAM_SET the server can apply, else (None, reason)."""
    name = msg.param_id
    if name not in params:
        return None, f"PARAM_SET {name[:16]!r}: no such parameter"
    value = float(msg.param_value)
    if params[name][1] == PARAM_INT32:  # MAVLink carries int params bytewise in the float field
        value = float(struct.unpack("<i", struct.pack("<f", value))[0])
    lo, hi = PARAM_RANGES.get(name, (-math.inf, math.inf))
    if not math.isfinite(value):
        return None, f"PARAM_SET {name}: {value!r} is not finite"
    if not lo <= value <= hi:
        return None, f"PARAM_SET {name}: {value:g} out of range {lo:g}..{hi:g}"
    return value, None


def attitude_target_problem(msg) -> str | None:
    if msg.type_mask & 0x80:  # ATTITUDE_IGNORE: rates only, which this vehicle does not fly
        return None
    q = [float(c) for c in msg.q]
    if not all(math.isfinite(c) for c in q) or not math.isfinite(float(msg.thrust)):
        return "SET_ATTITUDE_TARGET: non-finite quaternion or thrust"
    norm = math.sqrt(sum(c * c for c in q))
    if not 0.5 <= norm <= 1.5:
        return f"SET_ATTITUDE_TARGET: quaternion norm {norm:.3g} is not ~1"
    if not 0.0 <= msg.thrust <= 1.0:
        return f"SET_ATTITUDE_TARGET: thrust {msg.thrust:g} out of range 0..1"
    return None


def check(msg, params: dict[str, tuple[float, int]]) -> Accepted | Rejected:
    kind = msg.get_type()
    if kind in ("COMMAND_LONG", "COMMAND_INT"):
        why = command_problem(msg)
    elif kind == "SET_ATTITUDE_TARGET":
        why = attitude_target_problem(msg)
    elif kind == "PARAM_SET":
        value, why = param_set_value(msg, params)
        if why is None:
            return Accepted(msg, value)
    elif kind == "PARAM_REQUEST_READ":
        why = None if -1 <= msg.param_index < 1 << 15 else f"PARAM_REQUEST_READ: index {msg.param_index}"
    else:
        why = None
    return Accepted(msg) if why is None else Rejected(msg, why)


class Inbox:
    """The decoder of one link: reads its socket, parses, checks, and queues (bounded)."""

    def __init__(self, conn, datagrams: bool) -> None:
        from pymavlink.dialects.v20 import common as mavlink2

        self.conn = conn  # the pymavlink connection (its recv registers UDP clients for replies)
        self.datagrams = datagrams
        self.parser = mavlink2.MAVLink(None)
        self.parser.robust_parsing = True
        self.pending: deque = deque()
        self.undecodable = 0  # datagrams / bytes that held no valid MAVLink
        self.dropped = 0  # messages dropped because the queue was full (a flood)
        self.library_output: list[str] = []  # what pymavlink printed (it prints onto stdout)

    def _recv(self) -> bytes:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            try:
                data = self.conn.recv(65535)
            except OSError:
                data = b""
        if out.getvalue().strip() and len(self.library_output) < 20:
            self.library_output.append(" ".join(out.getvalue().split())[:200])
        return data.encode("latin-1") if isinstance(data, str) else bytes(data)

    def _parse(self, data: bytes) -> list:
        if self.datagrams:  # one datagram, one parse: nothing carries over to the next
            self.parser.buf, self.parser.buf_index = bytearray(), 0
            self.parser.expected_length = 6 + 2  # HEADER_LEN_V1 + 2, as a new parser starts
            self.parser.have_prefix_error = False
        try:
            msgs = self.parser.parse_buffer(data) or []
        except Exception:  # noqa: BLE001 -- pymavlink on bytes it cannot decode: the bytes are garbage
            self.parser.buf, self.parser.buf_index = bytearray(), 0
            self.undecodable += 1
            return []
        good = [m for m in msgs if m.get_type() != "BAD_DATA"]
        self.undecodable += len(msgs) - len(good)
        return good

    def read(self, params: dict[str, tuple[float, int]], budget: int = 200) -> Iterator[Accepted | Rejected]:
        """Up to `budget` checked messages: what is queued first, then what the socket holds."""
        for _ in range(budget):
            if len(self.pending) >= budget:
                break
            data = self._recv()
            if not data:
                break
            for m in self._parse(data):
                if len(self.pending) < MAX_PENDING:
                    self.pending.append(m)
                else:
                    self.dropped += 1
        for _ in range(min(budget, len(self.pending))):
            yield check(self.pending.popleft(), params)
