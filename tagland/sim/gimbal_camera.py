"""The gimbal-stabilised nadir camera: its pose in the world from the vehicle's pose.

The Typhoon H480's CGO3 gimbal holds the camera level, pointing straight down, and turns with
the vehicle's heading (yaw follows the body). Image up = body forward, image right = body right
(lead's default geometry). The stabilisation is taken as ideal (the SDF's gimbal PIDs settle in
a few tens of ms, well inside a 30 fps frame period).

Frames: world NED; body FRD; camera OpenCV (x right, y down, z out of the lens).
"""

from __future__ import annotations

import math

import numpy as np

from tagland.frames import nadir_camera_rotation

FRAME_RATE_HZ = 30.0  # the paper's camera (640x480 at 30 fps)

def camera_pose(body_pos_ned: np.ndarray, R_ned_frd: np.ndarray, camera_offset_frd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return (camera position NED, R_world_from_camera) for a nadir gimbal camera.

    camera_offset_frd: the camera's position on the body, FRD, metres (the gimbal turns the
    camera, not its mounting point).
    """
    yaw = math.atan2(R_ned_frd[1, 0], R_ned_frd[0, 0])
    return body_pos_ned + R_ned_frd @ camera_offset_frd, nadir_camera_rotation(yaw)
