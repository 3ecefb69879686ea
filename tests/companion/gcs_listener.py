"""A ground station on loopback (what QGroundControl does on UDP 14550): listens with pymavlink
and records the vehicle's mode (PX4 custom mode) and attitude with arrival times."""

from __future__ import annotations

import os
import threading
import time

os.environ.setdefault("MAVLINK20", "1")

from tagland.sim.mavlink.px4_modes import decode_custom_mode  # noqa: E402


class GcsListener:
    def __init__(self, port: int) -> None:
        from pymavlink import mavutil

        self.conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255, dialect="common")
        self.modes: list[tuple[float, str, bool, int]] = []  # (monotonic, mode, armed, autopilot)
        self.attitude: list[tuple[float, float, float]] = []  # (monotonic, roll, pitch) rad
        self.texts: list[tuple[float, str]] = []  # (monotonic, STATUSTEXT)
        self.other: dict[str, list] = {}  # every other message type: its latest 50 messages
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        while not self._stop.is_set():
            msg = self.conn.recv_match(blocking=True, timeout=0.1)
            if msg is None:
                continue
            now, kind = time.monotonic(), msg.get_type()
            if kind == "HEARTBEAT":
                self.modes.append((now, decode_custom_mode(msg.custom_mode).value, bool(msg.base_mode & 128),
                                   msg.autopilot))
            elif kind == "ATTITUDE":
                self.attitude.append((now, msg.roll, msg.pitch))
            elif kind == "STATUSTEXT":
                self.texts.append((now, msg.text))
            else:
                lst = self.other.setdefault(kind, [])
                lst.append(msg)
                del lst[:-50]

    def mode(self) -> str | None:
        return self.modes[-1][1] if self.modes else None

    def wait_mode(self, mode: str, timeout: float, since: float = 0.0) -> float | None:
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            for t, m, _, _ in list(self.modes):
                if t >= since and m == mode:
                    return t
            time.sleep(0.02)
        return None

    def __enter__(self) -> "GcsListener":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(timeout=1)
        self.conn.close()
