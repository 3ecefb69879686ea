"""Builders of observations as the vision layer would produce them (default camera, the board)."""

from __future__ import annotations

import math

import numpy as np

from tagland.types import Detection, FlightMode, Observation, VehicleState

F = 320.0 / math.tan(1.0)  # default camera fx, px
W, H = 640, 480
CX, CY = (W - 1) / 2, (H - 1) / 2
LARGE, SMALL = 0.5, 0.15

AIRBORNE = VehicleState(armed=True, landed=False, altitude_m=8.0, mode=FlightMode.HOLD)


def tag(height_m: float, x: float = CX, y: float = CY, size_m: float = LARGE, tag_id: int | None = None,
        known_size: bool = True) -> Detection:
    """A nadir view of a tag `height_m` below the camera, centred at pixel (x, y)."""
    pw = F * size_m / height_m
    half = pw / 2
    corners = np.array([[x - half, y - half], [x + half, y - half], [x + half, y + half], [x - half, y + half]])
    tid = tag_id if tag_id is not None else (0 if size_m == LARGE else 1)
    return Detection(tid, corners, (x, y), pw, tag_size_m=size_m if known_size else None)


def obs(t: float, *dets: Detection, vehicle: VehicleState = AIRBORNE, board=None, capture=None) -> Observation:
    return Observation(vehicle=vehicle, detections=tuple(dets), capture_time=t if capture is None else capture,
                       image_size=(W, H), focal_px=F, board_center_px=board)


def blind(t: float, vehicle: VehicleState = AIRBORNE) -> Observation:
    """A frame with no tag in it."""
    return Observation(vehicle=vehicle, capture_time=t, image_size=(W, H), focal_px=F)
