"""Shared by fly's MAVSDK side: the connection-URL check, the flight-ending error, MAVSDK's logs,
MAVSDK flight modes -> tagland's."""

from __future__ import annotations

import re

from tagland.errors import UserError
from tagland.types import FlightMode

_URL = re.compile(r"^(udp|tcp|udpin|udpout|tcpin|tcpout)://([A-Za-z0-9_.\-]*):(\d{1,5})$|^serial://\S+(:\d+)?$")
_LEGACY = {"udp": "udpin", "tcp": "tcpout"}  # MAVSDK's deprecated spellings (udp://:14540 listens)


OFFBOARD_CONFIRM_S = 2.5  # PX4 heartbeats at 1 Hz: allow two of them to show the new mode


class FlyError(Exception):
    """The flight cannot go on (link lost, offboard refused, watchdog tripped); str is one line."""


def check_connect_url(url: str) -> str:
    u = url.strip()
    m = _URL.match(u)
    if not m or (m.group(3) and not 0 < int(m.group(3)) < 65536):
        raise UserError(
            f"--connect {url!r}: not a MAVSDK connection URL (e.g. udpin://0.0.0.0:14540, "
            "udpout://HOST:PORT, tcpout://HOST:PORT, serial:///dev/ttyACM0:57600)"
        )
    scheme = _LEGACY.get(m.group(1), m.group(1))
    if scheme in ("udpout", "tcpout") and not m.group(2):
        raise UserError(f"--connect {url!r}: {scheme} needs a host")
    if not m.group(1):
        return u  # serial
    host = m.group(2) or ("0.0.0.0" if scheme in ("udpin", "tcpin") else "")
    return f"{scheme}://{host}:{m.group(3)}"


def mode_of(fm) -> FlightMode:
    name = getattr(fm, "name", str(fm))
    return {
        "TAKEOFF": FlightMode.TAKEOFF, "HOLD": FlightMode.HOLD, "OFFBOARD": FlightMode.OFFBOARD,
        "LAND": FlightMode.LAND, "RETURN_TO_LAUNCH": FlightMode.RTL, "MANUAL": FlightMode.MANUAL,
        "POSCTL": FlightMode.POSITION,
    }.get(name, FlightMode.UNKNOWN)


def quiet_mavsdk_logs(sink=None) -> None:
    """Route MAVSDK's C++ log lines (stdout by default) to `sink(level, text)`, or drop them."""
    from mavsdk.logging import LogLevel, log_subscribe

    def cb(level, message, file, line) -> bool:
        if sink is not None and level >= LogLevel.WARN:
            sink(level.name.lower(), message)
        return True

    log_subscribe(cb)


