"""`tagland sim --mavlink URL --rover-gnss URL`: the rover's own GNSS reports, sent as a rover would.

The reports are the lockstep simulator's (`scenario.target_hint`, sim/target_hint.py: the rover's
true deck position and velocity with seeded GNSS errors, `rate_hz`, delivered `latency_s` late).
Each one goes out once, when it is delivered, as GLOBAL_POSITION_INT from a second MAVLink system
(system id 2, MAV_TYPE_GROUND_ROVER, its own 1 Hz HEARTBEAT) to the URL, where `tagland fly
--target-hint udpin://HOST:PORT` listens (companion/target_hint.py). Its lat/lon go through the
served vehicle's EKF origin (local_frame.py), so fly's conversion back through GPS_GLOBAL_ORIGIN
lands the report where the rover was in the vehicle's local frame.
"""

from __future__ import annotations

import os

from tagland.errors import UserError
from tagland.sim.mavlink.link import LinkUrl, parse_link_url, resolve
from tagland.sim.mavlink.local_frame import LocalFrame
from tagland.types import TargetHint

ROVER_SYSID = 2
HEARTBEAT_S = 1.0
MAV_TYPE_GROUND_ROVER, MAV_AUTOPILOT_GENERIC = 10, 0


def parse_rover_gnss_url(url: str) -> LinkUrl:
    """Only a destination makes sense (the rover sends to fly's listening port): udpout / udp://HOST:PORT."""
    link = parse_link_url(url, "--rover-gnss")
    if link.scheme != "udpout":
        raise UserError(f"--rover-gnss {url!r}: expected udpout://HOST:PORT or udp://HOST:PORT (where fly's "
                        "--target-hint listens)")
    resolve(link, "--rover-gnss")
    return link


class RoverGnssSender:
    """Sends each newly delivered TargetHint (world NED) as GLOBAL_POSITION_INT."""

    def __init__(self, url: LinkUrl, frame: LocalFrame, deck_down_m: float = 0.0) -> None:
        """`url`: from parse_rover_gnss_url (checked and resolved once, before the flight starts)."""
        os.environ.setdefault("MAVLINK20", "1")
        from pymavlink import mavutil

        self.url = url
        self.frame, self.deck_down_m = frame, deck_down_m
        self._conn = mavutil.mavlink_connection(self.url.pymavlink_device(), source_system=ROVER_SYSID,
                                                source_component=1)
        self._last_stamp: float | None = None
        self._next_heartbeat = 0.0
        self.sent = 0

    def step(self, t: float, hint: TargetHint | None) -> None:
        mav = self._conn.mav
        if t >= self._next_heartbeat:
            mav.heartbeat_send(MAV_TYPE_GROUND_ROVER, MAV_AUTOPILOT_GENERIC, 0, 0, 0)
            self._next_heartbeat = t + HEARTBEAT_S
        if hint is None or hint.time_s == self._last_stamp:
            return
        self._last_stamp = hint.time_s
        n, e = hint.position_ne
        lat, lon, alt = self.frame.geodetic(self.frame.local((n, e, self.deck_down_m)))
        vn, ve = hint.velocity_ne if hint.velocity_ne is not None else (0.0, 0.0)
        mav.global_position_int_send(int(hint.time_s * 1000) & 0xFFFFFFFF, int(round(lat * 1e7)),
                                     int(round(lon * 1e7)), int(alt * 1000), 0, int(round(vn * 100)),
                                     int(round(ve * 100)), 0, 65535)
        self.sent += 1

    def close(self) -> None:
        self._conn.close()
