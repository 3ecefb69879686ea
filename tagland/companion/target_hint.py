"""`tagland fly --target-hint URL`: the rover's own position reports, as the pilot's `TargetHint`.

The rover (its own autopilot, or a GNSS bridge on it) sends MAVLink to a UDP port fly listens on
(`udpin://HOST:PORT`, or `udp://HOST:PORT` as MAVSDK spells it):
- GLOBAL_POSITION_INT: lat, lon (degE7) and vx, vy (cm/s, NED);
- FOLLOW_TARGET: lat, lon (degE7), and vel (m/s, NED) when `est_capabilities` has the velocity bit.
Each report goes into the vehicle's local frame (PX4's LOCAL_POSITION_NED, NED from the EKF origin,
which the vehicle gives as GPS_GLOBAL_ORIGIN: `set_origin`) with `frames.geodetic_to_ned`, and is
stamped with its arrival on the caller's clock (`latest(t0)`): the rover's `time_boot_ms` is on the rover's clock, so its
age on the link is not known (on a telemetry radio, tens of ms; inside `sigma_m` at rover speeds).
Reports before the origin is known, and reports with a field out of range (lat/lon, speeds over
100 m/s), are dropped and counted. Any system on the port is taken to be the rover.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import socket
import threading
import time

from tagland.companion.worker_thread import WorkerThread
from tagland.errors import UserError
from tagland.frames import geodetic_to_ned
from tagland.types import TargetHint

_URL = re.compile(r"^(udpin|udp)://([A-Za-z0-9_.\-]*):(\d{1,5})$")
_FOLLOW_TARGET_VEL = 0x2  # FOLLOW_TARGET est_capabilities bit 1: vel is valid
MAX_SPEED_M_S = 100.0


def parse_hint_url(url: str) -> tuple[str, int]:
    """`udpin://HOST:PORT` | `udp://HOST:PORT` (HOST may be empty: every interface) -> (host, port)."""
    m = _URL.match(url.strip())
    if not m or not 0 < int(m.group(3)) < 65536:
        raise UserError(f"--target-hint {url!r}: expected udpin://HOST:PORT (a UDP port to hear the rover's "
                        "GLOBAL_POSITION_INT or FOLLOW_TARGET on)")
    return m.group(2) or "0.0.0.0", int(m.group(3))


class TargetHintSource(WorkerThread):
    """Listens on one UDP port in a thread; `latest()` is the newest valid report as a TargetHint."""

    def __init__(self, url: str, sigma_m: float = 3.0, sigma_m_s: float = 0.5) -> None:
        os.environ.setdefault("MAVLINK20", "1")
        from pymavlink import mavutil

        host, port = parse_hint_url(url)
        self.url = url
        self.sigma_m, self.sigma_m_s = sigma_m, sigma_m_s
        try:
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:  # a clear line, not pymavlink's
                probe.bind((host, port))
        except OSError as exc:
            raise UserError(f"--target-hint {url}: cannot listen ({exc.strerror or exc})") from None
        except (UnicodeError, OverflowError):
            raise UserError(f"--target-hint {url}: not a local address") from None
        self._conn = mavutil.mavlink_connection(f"udpin:{host}:{port}", dialect="common")
        self._lock = threading.Lock()
        self._origin: tuple[float, float, float] | None = None
        self._hint: TargetHint | None = None
        self.received = self.used = self.dropped = 0
        super().__init__("target-hint")
        self.start()

    def set_origin(self, lat: float, lon: float, alt: float) -> None:
        """The vehicle's EKF origin (GPS_GLOBAL_ORIGIN): the frame the hints are put in."""
        with self._lock:
            self._origin = (float(lat), float(lon), float(alt))

    def latest(self, t0_mono: float) -> TargetHint | None:
        """The newest report, stamped on the caller's clock (seconds since `t0_mono`, time.monotonic())."""
        with self._lock:
            hint = self._hint
        return None if hint is None else dataclasses.replace(hint, time_s=hint.time_s - t0_mono)

    def report(self) -> dict:
        return {"url": self.url, "received": self.received, "used": self.used, "dropped": self.dropped,
                "origin": self._origin}

    def close(self) -> None:
        self.stop(timeout_s=2.0)
        self._conn.close()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                msg = self._conn.recv_match(type=["GLOBAL_POSITION_INT", "FOLLOW_TARGET"], blocking=True, timeout=0.2)
            except Exception:  # noqa: BLE001 (a malformed datagram: counted, never fatal)
                self.dropped += 1
                continue
            if msg is None:
                continue
            self.received += 1
            hint = self._to_hint(msg, time.monotonic())  # time_s: the arrival, time.monotonic() until `latest`
            if hint is None:
                self.dropped += 1
                continue
            with self._lock:
                self._hint = hint
            self.used += 1

    def _to_hint(self, msg, t: float) -> TargetHint | None:
        lat, lon = msg.lat * 1e-7, msg.lon * 1e-7
        if msg.get_type() == "GLOBAL_POSITION_INT":
            vel = (msg.vx / 100.0, msg.vy / 100.0)
        else:
            vel = (float(msg.vel[0]), float(msg.vel[1])) if msg.est_capabilities & _FOLLOW_TARGET_VEL else None
        with self._lock:
            origin = self._origin
        if origin is None or not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0) or (lat, lon) == (0.0, 0.0):
            return None
        if vel is not None and not (all(math.isfinite(v) for v in vel) and math.hypot(*vel) <= MAX_SPEED_M_S):
            return None
        n, e, _ = geodetic_to_ned(origin, lat, lon, origin[2])
        return TargetHint(time_s=t, position_ne=(n, e), velocity_ne=vel, sigma_m=self.sigma_m, sigma_m_s=self.sigma_m_s)
