"""A tiny in-test Autopilot (point mass, first-order attitude) served over real UDP.

Not a flight model: just enough physics for the MAVLink server and the MAVSDK client to be
tested without the simulator: takeoff climbs, hold stops, offboard tilts (tau 0.1 s) and
accelerates horizontally by g*tan(tilt), land descends and disarms on the ground.
"""

from __future__ import annotations

import math
import socket
import threading
import time

from tagland.sim.mavlink.link import parse_link_url
from tagland.sim.mavlink.server import MavlinkServer
from tagland.types import FlightMode, VehicleState

G = 9.81


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class FakeAutopilot:
    def __init__(self) -> None:
        self.pos = [0.0, 0.0, 0.0]  # NED m
        self.vel = [0.0, 0.0, 0.0]
        self.att = [0.0, 0.0, 0.0]
        self.target = None  # (roll, pitch, yaw, thrust, t)
        self.armed = False
        self.mode = FlightMode.HOLD
        self.goal_alt = 0.0
        self.t = 0.0
        self.lock = threading.Lock()
        self.calls: list[str] = []

    # ---- Autopilot protocol ----
    def state(self) -> VehicleState:
        landed = -self.pos[2] < 0.05 and self.mode != FlightMode.TAKEOFF
        return VehicleState(
            roll=self.att[0], pitch=self.att[1], yaw=self.att[2], velocity_ned=tuple(self.vel),
            altitude_m=-self.pos[2], armed=self.armed, landed=landed, mode=self.mode,
        )

    def arm(self) -> bool:
        self.calls.append("arm")
        self.armed = True
        return True

    def disarm(self, force: bool = False) -> bool:
        self.calls.append("force-disarm" if force else "disarm")
        if -self.pos[2] > 0.1 and not force:
            return False
        self.armed = False
        return True

    def takeoff(self, altitude_m: float) -> bool:
        self.calls.append(f"takeoff {altitude_m:.1f}")
        self.armed = True
        self.goal_alt = altitude_m
        self.mode = FlightMode.TAKEOFF
        return True

    def hold(self) -> bool:
        self.calls.append("hold")
        self.mode = FlightMode.HOLD
        self.goal_alt = -self.pos[2]
        return True

    def land(self) -> bool:
        self.calls.append("land")
        self.mode = FlightMode.LAND
        return True

    def set_attitude_target(self, roll, pitch, yaw, thrust, t) -> None:
        self.target = (roll, pitch, yaw, thrust, t)

    def start_offboard(self) -> bool:
        self.calls.append("offboard")
        if self.target is None or self.t - self.target[4] > 0.5:
            return False
        self.mode = FlightMode.OFFBOARD
        return True

    @property
    def collective(self) -> float:  # for ATTITUDE_TARGET: the thrust it commands (hover: 0.5)
        return self.target[3] if self.mode == FlightMode.OFFBOARD and self.target else 0.5

    @property
    def attitude_setpoint(self) -> tuple[float, float, float]:
        return tuple(self.target[:3]) if self.mode == FlightMode.OFFBOARD and self.target else (0.0, 0.0, self.att[2])

    # ---- physics ----
    def kinematics(self) -> VehicleState:
        r, p, y = self.att
        return VehicleState(roll=r, pitch=p, yaw=y, velocity_ned=tuple(self.vel), position_ned=tuple(self.pos))

    def step(self, dt: float) -> None:
        self.t += dt
        alt = -self.pos[2]
        goal_att = (0.0, 0.0, self.att[2])
        if self.mode == FlightMode.OFFBOARD and self.target is not None:
            r, p, y, th, _ = self.target
            goal_att = (r, p, y)
            self.vel[0] += -G * math.tan(self.att[1]) * dt
            self.vel[1] += G * math.tan(self.att[0]) * dt
            self.vel[2] += -(th - 0.5) * 2 * G * dt
        elif self.mode == FlightMode.TAKEOFF:
            self.vel = [0.0, 0.0, -2.0 if alt < self.goal_alt else 0.0]
            if alt >= self.goal_alt:
                self.mode = FlightMode.HOLD
        elif self.mode == FlightMode.HOLD:
            self.vel = [0.0, 0.0, 0.0] if self.armed and alt > 0.05 else [0.0, 0.0, 0.0]
        elif self.mode == FlightMode.LAND:
            self.vel = [0.0, 0.0, 1.0]
        k = min(1.0, dt / 0.1)
        self.att = [a + k * (g - a) for a, g in zip(self.att, goal_att)]
        self.pos = [p + v * dt for p, v in zip(self.pos, self.vel)]
        if self.pos[2] > 0.0:
            self.pos[2] = 0.0
            self.vel[2] = min(self.vel[2], 0.0)
            if self.mode == FlightMode.LAND and self.armed:
                self.armed = False


class ServedFake:
    """FakeAutopilot + MavlinkServer stepping in a background thread in real time."""

    def __init__(self, port: int, gcs_port: int | None = None, **server_kw) -> None:
        self.ap = FakeAutopilot()
        gcs = parse_link_url(f"udpout://127.0.0.1:{gcs_port}") if gcs_port else None
        # a vehicle set up as the README asks: offboard loss -> Hold (PX4's default 0 makes fly refuse)
        server_kw.setdefault("px4_params", {"COM_OBL_RC_ACT": 5})
        self.server = MavlinkServer(
            self.ap, self.ap.kinematics, parse_link_url(f"udpout://127.0.0.1:{port}"), gcs, **server_kw
        )
        self.paused = threading.Event()  # set: the vehicle's links are cut (nothing sent or read)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self.history: list[tuple[float, float, float, str]] = []  # (t, roll, pitch, mode)

    def _run(self) -> None:
        t0 = self.t0 = time.monotonic()  # the vehicle's clock is monotonic - t0
        last = t0
        while not self._stop.is_set():
            now = time.monotonic()
            self.ap.step(now - last)
            last = now
            if not self.paused.is_set():
                self.server.step(now - t0)
            else:
                self.server._check_offboard_loss(now - t0)
            self.history.append((now, self.ap.att[0], self.ap.att[1], self.ap.mode.value))
            time.sleep(0.002)

    def __enter__(self) -> "ServedFake":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self.server.close()
