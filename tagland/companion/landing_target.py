"""LANDING_TARGET from tagland's vision, for an autopilot's own precision landing.

The board pose (camera <- board, OpenCV camera frame) becomes the board centre's vector c in the
camera frame. The gimbal holds the camera nadir with image up = body forward, so in the
yaw-only ("level body") frame: forward = -c_y, right = c_x, down = c_z.

- `px4`: PX4's landing_target_estimator takes a position (position_valid = 1) in
  MAV_FRAME_LOCAL_NED: x/y/z = vehicle local position + Rz(yaw) @ (forward, right, down).
- `ardupilot`: AC_PrecLand's companion backend takes MAV_FRAME_BODY_FRD angles of the line of
  sight, angle_x = atan(c_x / c_z) (to the right), angle_y = atan(c_y / c_z) (down the image,
  i.e. backwards), and the range in `distance`.
Angles and distance are filled in both frames (they cost nothing and help a viewer).
"""

from __future__ import annotations

import math

import numpy as np

from tagland.frames import LEVEL_FROM_CAMERA, heading_to_ned

MAV_FRAME_LOCAL_NED = 1
MAV_FRAME_BODY_FRD = 12
LANDING_TARGET_TYPE_VISION_FIDUCIAL = 3


def target_vector_camera(obs) -> np.ndarray | None:
    """Board centre in the camera frame (m), from the board pose or the best tag pose."""
    if obs.board_pose is not None:
        return np.asarray(obs.board_pose.t, dtype=float)
    poses = [d.pose for d in obs.detections if d.pose is not None]
    return np.asarray(poses[0].t, dtype=float) if poses else None


def camera_to_level_body(c: np.ndarray) -> np.ndarray:
    """Camera OpenCV (x right, y down, z out, nadir) -> yaw-only body frame (forward, right, down)."""
    return LEVEL_FROM_CAMERA @ np.asarray(c, dtype=float)


def landing_target_fields(
    obs, vehicle_ned: tuple[float, float, float], yaw: float, frame: str, time_usec: int
) -> dict | None:
    """The LANDING_TARGET fields (common.xml names) for this observation, or None if no target."""
    c = target_vector_camera(obs)
    if c is None or not np.all(np.isfinite(c)) or c[2] <= 0.0:
        return None
    angle_x = math.atan2(c[0], c[2])
    angle_y = math.atan2(c[1], c[2])
    fields = {
        "time_usec": int(time_usec),
        "target_num": 0,
        "angle_x": angle_x,
        "angle_y": angle_y,
        "distance": float(np.linalg.norm(c)),
        "size_x": 0.0,
        "size_y": 0.0,
        "x": 0.0,
        "y": 0.0,
        "z": 0.0,
        "q": [1.0, 0.0, 0.0, 0.0],
        "type": LANDING_TARGET_TYPE_VISION_FIDUCIAL,
        "position_valid": 0,
    }
    if frame == "px4":
        b = camera_to_level_body(c)
        dn, de = heading_to_ned(b[0], b[1], yaw)
        n, e = vehicle_ned[0] + dn, vehicle_ned[1] + de
        d = vehicle_ned[2] + b[2]
        fields.update(frame=MAV_FRAME_LOCAL_NED, x=float(n), y=float(e), z=float(d), position_valid=1)
    elif frame == "ardupilot":
        fields.update(frame=MAV_FRAME_BODY_FRD)
    else:
        raise ValueError(f"unknown landing-target frame {frame!r}")
    return fields


class LandingTargetSender:
    """Sends LANDING_TARGET through MAVSDK's MavlinkDirect plugin."""

    def __init__(self, system, frame: str) -> None:
        from mavsdk.asyncio.plugins.mavlink_direct import MavlinkDirectAsync

        self._direct = MavlinkDirectAsync(system)
        self.frame = frame
        self.sent = 0

    async def send(self, fields: dict) -> None:
        import json

        from mavsdk.plugins.mavlink_direct import MavlinkMessage

        msg = MavlinkMessage(message_name="LANDING_TARGET", target_system_id=0, target_component_id=0,
                             fields_json=json.dumps(fields))
        await self._direct.send_message(msg)
        self.sent += 1
