"""A loopback UDP relay between a vehicle (udpout to `vehicle_port`) and a companion listening
on `companion_port`, that a test can cut to simulate radio loss."""

from __future__ import annotations

import select
import socket
import threading


class UdpProxy:
    def __init__(self, vehicle_port: int, companion_port: int) -> None:
        self.companion = ("127.0.0.1", companion_port)
        self.a = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)  # faces the vehicle
        self.a.bind(("127.0.0.1", vehicle_port))
        self.b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)  # faces the companion
        self.b.bind(("127.0.0.1", 0))
        self.vehicle_addr = None
        self.cut = threading.Event()
        self._stop = threading.Event()
        self.forwarded = 0
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        while not self._stop.is_set():
            r, _, _ = select.select([self.a, self.b], [], [], 0.05)
            for s in r:
                data, addr = s.recvfrom(65536)
                if self.cut.is_set():
                    continue
                if s is self.a:
                    self.vehicle_addr = addr
                    self.b.sendto(data, self.companion)
                elif self.vehicle_addr is not None:
                    self.a.sendto(data, self.vehicle_addr)
                self.forwarded += 1

    def __enter__(self) -> "UdpProxy":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(timeout=1)
        self.a.close()
        self.b.close()
