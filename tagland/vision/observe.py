"""Detections of one frame + the vehicle's state -> the Observation the pilot is given."""

from __future__ import annotations

import dataclasses

import numpy as np

from tagland.types import Detection, Observation, VehicleState
from tagland.vision.board import Board
from tagland.vision.camera import CameraModel
from tagland.vision.pose import board_pose, tag_pose


def board_center_from_homography(detections, camera: CameraModel, board: Board) -> tuple[float, float] | None:
    """Project the board centre through the board-plane -> image homography of the seen corners."""
    import cv2

    obj, img = [], []
    for d in detections:
        if board.has(d.tag_id):
            obj.append(board.corners_board(d.tag_id)[:, :2])
            img.append(np.asarray(d.corners, dtype=np.float64))
    if not obj:
        return None
    src = np.concatenate(obj)
    dst = np.concatenate(img)
    if camera.has_distortion:  # the homography holds for the ideal pinhole image only
        dst = cv2.undistortPoints(dst.reshape(-1, 1, 2), camera.K, camera.dist, P=camera.K).reshape(-1, 2)
    H, _ = cv2.findHomography(src, dst, 0)
    if H is None:
        return None
    c = H @ np.array([0.0, 0.0, 1.0])
    if abs(c[2]) < 1e-12:
        return None
    xy = c[:2] / c[2]
    if camera.has_distortion:
        xy = camera.project(camera.unproject(xy.reshape(1, 2)))[0]  # back through the lens
    return float(xy[0]), float(xy[1])


def build_observation(detections, vehicle: VehicleState, capture_time: float | None, camera: CameraModel,
                      board: Board, attitude=None, level: bool = True,
                      vehicle_history: tuple[VehicleState, ...] = ()) -> Observation:
    """Fill pose (per board tag), board pose and the board centre's pixel position.

    attitude: as `tagland.vision.pose.camera_down`; default the vehicle state (nadir gimbal camera).
    level: fix the board normal to the attitude's "down" in the poses (the deck is level and the
    gimbal holds the camera nadir); it keeps a 10 px tag's height within ~2 % (free pose: ~7 %).
    Detections of ids not on the board are dropped.
    vehicle_history: the caller's recent autopilot states (oldest first), passed through.
    """
    att = vehicle if attitude is None else attitude
    dets: list[Detection] = []
    for d in detections:
        if not board.has(d.tag_id):
            continue
        size = d.tag_size_m if d.tag_size_m is not None else board.tag(d.tag_id).size_m
        pose = d.pose if d.pose is not None else tag_pose(d, camera, size, attitude=att, level=level)
        dets.append(dataclasses.replace(d, tag_size_m=size, pose=pose))
    bpose = board_pose(dets, camera, board, attitude=att, level=level) if dets else None
    center = None
    if bpose is not None and bpose.t[2] > 0:
        px = camera.project(bpose.t.reshape(1, 3))[0]
        if np.all(np.isfinite(px)):
            center = (float(px[0]), float(px[1]))
    if center is None and dets:
        center = board_center_from_homography(dets, camera, board)
    return Observation(
        vehicle=vehicle,
        vehicle_history=tuple(vehicle_history),
        detections=tuple(dets),
        capture_time=capture_time,
        image_size=(camera.width, camera.height),
        focal_px=camera.fx,
        board_center_px=center,
        board_pose=bpose,
    )
