"""A point-mass multirotor under a nadir camera, for closed-loop sign checks of the pilot only.

Not the simulator (that is MuJoCo, elsewhere): a few lines of physics so the pilot's signs and
its thrust loop can be seen to close a loop. World NED, yaw 0 (image up = north, right = east).
- attitude follows the command with a first-order lag; thrust accelerates along -z_body:
  a = -T [sin p cos r, -sin r, cos p cos r] + g z - drag * v,  T = thrust / hover_true * g;
- HOLD brakes to a stop and holds altitude; LAND brakes and descends at 0.7 m/s (PX4 LAND);
- the camera sees a tag if its four corners are in the 640x480 frame and it is >= 8 px wide;
- the deck (3 m x 1 m, top 0.3 m above ground) drives a circle; the large tag at its centre,
  the small one 0.45 m ahead of it along its heading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tagland.types import (AttitudeSetpoint, Detection, FlightMode, HoldSetpoint, IdleSetpoint, LandSetpoint,
                           Observation, TakeoffSetpoint, VehicleState)

G = 9.81
F, W, H = 320.0 / math.tan(1.0), 640, 480
CX, CY = (W - 1) / 2, (H - 1) / 2
DECK_UP = 0.3


@dataclass
class World:
    radius: float = 5.0
    speed: float = 1.0
    drag: float = 0.5
    tau: float = 0.15
    hover_true: float = 0.55

    def __post_init__(self):
        self.p = np.array([0.0, 0.0, -8.0])
        self.v = np.zeros(3)
        self.att = np.zeros(2)  # roll, pitch
        self.mode = FlightMode.HOLD
        self.armed, self.landed = True, False
        self.touch = None

    def deck(self, t: float):
        w = self.speed / self.radius if self.radius > 0 else 0.0
        a = w * t
        c = self.radius * np.array([math.cos(a), math.sin(a)])  # circle round home, starts 5 m north
        heading = a + math.pi / 2  # direction of travel (counter-clockwise seen from above: north -> east)
        return c, heading

    def detections(self, t: float):
        c, yaw = self.deck(t)
        h = -self.p[2] - DECK_UP
        if h <= 0.05:
            return (), None
        fwd = np.array([math.cos(yaw), math.sin(yaw)])
        out = []
        for tid, size, offset in [(0, 0.5, 0.0), (1, 0.15, 0.45)]:
            cn, ce = c + offset * fwd - self.p[:2]
            x, y = CX + F * ce / h, CY - F * cn / h
            pw = F * size / h
            if pw >= 8 and -0.5 <= x - pw / 2 and x + pw / 2 <= W - 0.5 and -0.5 <= y - pw / 2 and y + pw / 2 <= H - 0.5:
                out.append(Detection(tid, np.zeros((4, 2)), (x, y), pw, tag_size_m=size))
        bn, be = c - self.p[:2]
        board = (CX + F * be / h, CY - F * bn / h)
        return tuple(out), (board if out else None)

    def state(self) -> VehicleState:
        return VehicleState(roll=self.att[0], pitch=self.att[1], yaw=0.0, velocity_ned=tuple(self.v),
                            altitude_m=-self.p[2], armed=self.armed, landed=self.landed, mode=self.mode)

    def step(self, sp, t: float, dt: float) -> None:
        if self.landed:
            if isinstance(sp, LandSetpoint):
                self.armed = False
            return
        a = np.array([0.0, 0.0, 0.0])
        if isinstance(sp, AttitudeSetpoint):
            self.mode = FlightMode.OFFBOARD
            self.att += (np.array([sp.roll, sp.pitch]) - self.att) * min(dt / self.tau, 1.0)
            T = sp.thrust / self.hover_true * G
            r, p = self.att
            a = -T * np.array([math.sin(p) * math.cos(r), -math.sin(r), math.cos(p) * math.cos(r)])
            a += np.array([0.0, 0.0, G]) - self.drag * self.v
        elif isinstance(sp, (HoldSetpoint, LandSetpoint)):
            self.mode = FlightMode.HOLD if isinstance(sp, HoldSetpoint) else FlightMode.LAND
            self.att *= max(1.0 - dt / self.tau, 0.0)
            vz = 0.0 if isinstance(sp, HoldSetpoint) else 0.7
            a = -2.0 * (self.v - np.array([0.0, 0.0, vz]))
        elif isinstance(sp, (TakeoffSetpoint, IdleSetpoint)):
            return
        self.v += a * dt
        self.p += self.v * dt
        c, yaw = self.deck(t)
        d = self.p[:2] - c
        along = d @ np.array([math.cos(yaw), math.sin(yaw)])
        across = d @ np.array([-math.sin(yaw), math.cos(yaw)])
        on_deck = abs(along) <= 1.5 and abs(across) <= 0.5
        floor = DECK_UP if on_deck else 0.0
        if -self.p[2] <= floor:
            self.landed, self.touch = True, (on_deck, float(np.hypot(*d)), t)
            self.p[2] = -floor


def fly(pilot, world: World, duration: float = 90.0, dt: float = 0.02, frame_dt: float = 1 / 30):
    """Run until touchdown; returns (on_deck, offset from the board centre m, time of touchdown)."""
    t, next_frame = 0.0, 0.0
    obs = Observation(vehicle=world.state(), image_size=(W, H), focal_px=F)
    while t < duration and world.touch is None:
        if t >= next_frame - 1e-9:
            dets, board = world.detections(t)
            obs = Observation(vehicle=world.state(), detections=dets, capture_time=t, image_size=(W, H),
                              focal_px=F, board_center_px=board)
            next_frame += frame_dt
        else:
            obs = Observation(vehicle=world.state(), detections=obs.detections, capture_time=obs.capture_time,
                              image_size=(W, H), focal_px=F, board_center_px=obs.board_center_px)
        sp = pilot.step(obs, t)
        world.step(sp, t, dt)
        t += dt
    return world.touch
