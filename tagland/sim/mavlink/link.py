"""One MAVLink endpoint of the simulated vehicle: URL parsing, socket, per-link stream rates.

URLs (MAVSDK's spelling, so one vocabulary serves `tagland sim` and `tagland fly`):

- `udpout://HOST:PORT`: send to HOST:PORT (what PX4 SITL does towards 14540 / a GCS on 14550);
  the peer's replies come back to our ephemeral port.
- `udpin://HOST:PORT`: listen on HOST:PORT, answer whoever last sent to us.
- `tcpout://HOST:PORT`, `tcpin://HOST:PORT`: the same over TCP.
- `udp://HOST:PORT` = udpout (PX4 SITL's habit of sending to the companion's port);
  `udp://:PORT` = udpin on all interfaces (MAVSDK's legacy spelling of a listening port).
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import socket
from dataclasses import dataclass, field

os.environ.setdefault("MAVLINK20", "1")  # PX4 speaks MAVLink 2; must be set before pymavlink loads

from tagland.errors import UserError
from tagland.sim.mavlink.decode import Inbox

_URL = re.compile(r"^(udp|udpin|udpout|tcpin|tcpout)://([A-Za-z0-9_.\-]*|\[[0-9a-fA-F:]+\]):(\d{1,5})$")


@dataclass(frozen=True)
class LinkUrl:
    scheme: str  # udpin | udpout | tcpin | tcpout
    host: str
    port: int

    def pymavlink_device(self) -> str:
        host = self.host or "0.0.0.0"
        return {"udpin": "udpin", "udpout": "udpout", "tcpin": "tcpin", "tcpout": "tcp"}[self.scheme] + f":{host}:{self.port}"

    def __str__(self) -> str:
        return f"{self.scheme}://{self.host}:{self.port}"


def parse_link_url(url: str, what: str = "--mavlink") -> LinkUrl:
    """Parse a MAVLink endpoint URL; a bad one is a one-line UserError naming the flag."""
    m = _URL.match(url.strip())
    if not m:
        raise UserError(
            f"{what} {url!r}: not a MAVLink URL (expected udpout://HOST:PORT, udpin://HOST:PORT, "
            "udp://HOST:PORT, tcpin://HOST:PORT or tcpout://HOST:PORT)"
        )
    scheme, host, port = m.group(1), m.group(2), int(m.group(3))
    if scheme == "udp":
        scheme = "udpout" if host else "udpin"
    if not 0 < port < 65536:
        raise UserError(f"{what} {url!r}: port {port} out of range 1..65535")
    if scheme in ("udpout", "tcpout") and not host:
        raise UserError(f"{what} {url!r}: {scheme} needs a host to send to")
    if ":" in host:  # pymavlink's UDP and TCP links are IPv4 only
        raise UserError(f"{what} {url!r}: IPv6 addresses are not supported; use an IPv4 address such as 127.0.0.1")
    return LinkUrl(scheme, host, port)


def resolve(url: LinkUrl, what: str) -> None:
    """Fail now (one line) if the host does not resolve to an IPv4 address: pymavlink would
    otherwise resolve it on every send and drop the error, serving nothing for the whole flight."""
    if not url.host:
        return
    try:
        socket.getaddrinfo(url.host, url.port, socket.AF_INET)
    except (socket.gaierror, UnicodeError):
        raise UserError(f"{what} {url}: host {url.host!r} does not resolve to an IPv4 address") from None


# Default PX4 stream rates on a companion/GCS link (Hz), changed by MAV_CMD_SET_MESSAGE_INTERVAL.
DEFAULT_RATES_HZ = {
    "HEARTBEAT": 1.0,
    "SYS_STATUS": 1.0,
    "EXTENDED_SYS_STATE": 5.0,
    "GLOBAL_POSITION_INT": 30.0,
    "LOCAL_POSITION_NED": 30.0,
    "ATTITUDE": 50.0,
    "HOME_POSITION": 0.5,
    "GPS_GLOBAL_ORIGIN": 0.1,  # PX4 sends it on change and on request; repeated for late clients
    "GPS_RAW_INT": 5.0,
    "ALTITUDE": 10.0,
    "ATTITUDE_TARGET": 10.0,  # PX4's onboard-link rates (mavlink_main.cpp, MAVLINK_MODE_ONBOARD)
    "TIMESYNC": 10.0,
}


@dataclass
class Link:
    """A pymavlink connection plus the streams it carries and when each was last sent."""

    name: str
    url: LinkUrl
    conn: object  # pymavlink mavfile
    inbox: Inbox  # every byte received goes through it (the decoding boundary)
    rates_hz: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_RATES_HZ))
    last_sent: dict[str, float] = field(default_factory=dict)
    last_heard: float | None = None  # vehicle time of the last message from the peer

    @property
    def mav(self):
        return self.conn.mav

    def due(self, stream: str, t: float) -> bool:
        """True (and marks it sent) if `stream` should go out now at vehicle time t."""
        rate = self.rates_hz.get(stream, 0.0)
        if rate <= 0.0:
            return False
        last = self.last_sent.get(stream)
        if last is not None and t - last < 1.0 / rate - 1e-4 and t >= last:
            return False
        self.last_sent[stream] = t
        return True


def open_link(name: str, url: LinkUrl, system_id: int = 1, component_id: int = 1) -> Link:
    """Open the socket (bind or resolve now, so a bad address fails before the flight starts).

    A listening UDP port is bound exclusively: pymavlink sets SO_REUSEADDR, which on Linux lets a
    second server bind the same port and split the traffic; clearing it after the bind makes any
    later bind of that port fail. What pymavlink prints while connecting is kept off stdout.
    """
    from pymavlink import mavutil

    resolve(url, name)
    printed = io.StringIO()
    try:
        with contextlib.redirect_stdout(printed):
            conn = mavutil.mavlink_connection(
                url.pymavlink_device(),
                source_system=system_id,
                source_component=component_id,
                dialect="common",
                autoreconnect=True,
            )
    except OSError as exc:
        raise UserError(f"{name} {url}: cannot open ({exc.strerror or exc})") from None
    port = getattr(conn, "port", None)
    if url.scheme == "udpin" and isinstance(port, socket.socket):
        port.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 0)
    return Link(name=name, url=url, conn=conn, inbox=Inbox(conn, datagrams=url.scheme.startswith("udp")))
