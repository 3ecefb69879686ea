"""Pose from tags (paper eq. 1): T = [R t; 0 1], camera <- tag and camera <- board.

Frames: camera OpenCV (x right, y down, z out). Tag frame as `tagland.types.TagPose`: origin at
the tag centre, x right and y down as printed, z into the tag. Board frame as
`tagland.vision.board`: x forward, y right, z down into the deck. For tags printed with their top
towards board +x the two are related by tag x = board y, tag y = -board x, tag z = board z.

A square seen small and far is ambiguous: IPPE returns two poses that both fit the corners (the
tag tilted one way or the other). The right one is the one whose plane normal (tag/board +z, down
into the deck) agrees with where "down" is in the camera frame: camera +z for a nadir gimbal
camera, R_world_from_camera^T e_down in general.
"""

from __future__ import annotations

import math

import numpy as np

from tagland.types import Detection, TagPose, VehicleState
from tagland.vision.board import Board
from tagland.vision.camera import CameraModel

# OpenCV's IPPE_SQUARE object points (tag frame with y up, z out of the tag): TL, TR, BR, BL.
_IPPE_SQUARE = np.array([[-0.5, 0.5, 0.0], [0.5, 0.5, 0.0], [0.5, -0.5, 0.0], [-0.5, -0.5, 0.0]])
_FLIP_YZ = np.diag([1.0, -1.0, -1.0])  # IPPE tag frame (y up, z out) -> ours (y down, z in)
_EYE = np.eye(3)


def camera_down(attitude) -> np.ndarray | None:
    """World "down" as a unit vector in the camera frame.

    attitude: None (unknown), a VehicleState (the camera is a nadir gimbal camera, which holds
    down along camera +z whatever the vehicle's roll and pitch), or a 3x3 R_world_from_camera.
    """
    if attitude is None:
        return None
    if isinstance(attitude, VehicleState):
        return np.array([0.0, 0.0, 1.0])
    R = np.asarray(attitude, dtype=np.float64).reshape(3, 3)
    return R[2, :].copy()  # R^T @ (0, 0, 1)


def _pick(rvecs, tvecs, errs, down: np.ndarray | None, R_obj: np.ndarray) -> tuple[int, np.ndarray]:
    """(index of the solution to keep, its rotation times R_obj): best agreement of the plane normal
    with `down`, else the first (the lowest error)."""
    import cv2

    if down is None or len(rvecs) < 2:
        return 0, cv2.Rodrigues(rvecs[0])[0] @ R_obj
    rotations = [cv2.Rodrigues(rv)[0] @ R_obj for rv in rvecs]
    k = int(np.argmax([float(R[:, 2] @ down) for R in rotations]))
    return k, rotations[k]


def tag_pose(det: Detection, camera: CameraModel, size_m: float | None = None, attitude=None,
             level: bool = False) -> TagPose | None:
    """camera <- tag pose of one detection (IPPE_SQUARE, both solutions, ambiguity by attitude).

    level: also fix the tag's normal to the attitude's "down" (`level_pose`)."""
    import cv2

    s = size_m if size_m is not None else det.tag_size_m
    if s is None or not s > 0:
        return None
    img = np.asarray(det.corners, dtype=np.float64).reshape(4, 1, 2)
    obj = (_IPPE_SQUARE * s).reshape(4, 1, 3)
    try:
        n, rvecs, tvecs, errs = cv2.solvePnPGeneric(obj, img, camera.K, camera.dist, flags=cv2.SOLVEPNP_IPPE_SQUARE)
    except cv2.error:
        return None
    if n < 1:
        return None
    down = camera_down(attitude)
    k, R = _pick(rvecs, tvecs, errs, down, _FLIP_YZ)
    t = np.asarray(tvecs[k], dtype=np.float64).reshape(3)
    err = float(np.asarray(errs).reshape(-1)[k]) if errs is not None and len(errs) else 0.0
    pose = TagPose(R=R, t=t, reprojection_error_px=err)
    if level and down is not None:
        obj_ours = (_IPPE_SQUARE * s) @ _FLIP_YZ  # same points in our tag frame
        pose = level_pose(obj_ours, img, camera, down, pose)
    return pose


def board_pose(detections, camera: CameraModel, board: Board, attitude=None, level: bool = False) -> TagPose | None:
    """camera <- board pose from every corner of every board tag seen (planar IPPE + LM refine).

    The returned pose's "tag frame" is the board frame (x forward, y right, z down into the deck).
    attitude picks the IPPE solution; level=True also fixes the board normal to it (`level_pose`).
    """
    import cv2

    obj, img = [], []
    for d in detections:
        if board.has(d.tag_id):
            obj.append(board.corners_board(d.tag_id))
            img.append(np.asarray(d.corners, dtype=np.float64))
    if not obj:
        return None
    obj_a = np.concatenate(obj).reshape(-1, 1, 3)
    img_a = np.concatenate(img).reshape(-1, 1, 2)
    try:
        n, rvecs, tvecs, errs = cv2.solvePnPGeneric(obj_a, img_a, camera.K, camera.dist, flags=cv2.SOLVEPNP_IPPE)
        if n < 1:
            return None
        down = camera_down(attitude)
        k, R = _pick(rvecs, tvecs, errs, down, _EYE)
        if level and down is not None:
            # the level fit starts from the IPPE pose and converges on its own (Gauss-Newton to 1e-8):
            # an LM refinement first would only move its start; its reprojection error replaces the free pose's
            t = np.asarray(tvecs[k], dtype=np.float64).reshape(3)
            return level_pose(obj_a, img_a, camera, down, TagPose(R=R, t=t, reprojection_error_px=0.0))
        rv, tv = cv2.solvePnPRefineLM(obj_a, img_a, camera.K, camera.dist, rvecs[k].copy(), tvecs[k].copy())
    except cv2.error:
        return None
    R, t = cv2.Rodrigues(rv)[0], np.asarray(tv, dtype=np.float64).reshape(3)
    proj, _ = cv2.projectPoints(obj_a, rv, tv, camera.K, camera.dist)
    err = float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - img_a.reshape(-1, 2)) ** 2, axis=1))))
    return TagPose(R=R, t=t, reprojection_error_px=err)


def _align_z(down: np.ndarray) -> np.ndarray:
    """A rotation taking e_z to the unit vector `down` (camera frame)."""
    zx, zy, zz = (np.asarray(down, dtype=np.float64) / np.linalg.norm(down)).tolist()
    x = (zz, 0.0, -zx)  # e_y x z
    if math.hypot(zz, zx) < 1e-6:
        x = (0.0, -zz, zy)  # e_x x z
    n = math.sqrt(x[0] ** 2 + x[1] ** 2 + x[2] ** 2)
    xx, xy, xz = x[0] / n, x[1] / n, x[2] / n
    y = (zy * xz - zz * xy, zz * xx - zx * xz, zx * xy - zy * xx)  # z x x
    return np.array([[xx, y[0], zx], [xy, y[1], zy], [xz, y[2], zz]])


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _solve_augmented(M: list[list[float]]) -> list[float] | None:
    """x of the n x (n + 1) augmented system [A | b] (A x = b), by Gaussian elimination with partial
    pivoting, in place; None if A is singular. For the 4 x 4 normal equations below: numpy's
    per-call cost was most of the fit's time."""
    n = len(M)
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(M[r][c]))
        if M[p][c] == 0.0:
            return None
        M[c], M[p] = M[p], M[c]
        pivot = M[c]
        for r in range(c + 1, n):
            row = M[r]
            f = row[c] / pivot[c]
            if f != 0.0:
                for j in range(c, n + 1):
                    row[j] -= f * pivot[j]
    x = [0.0] * n
    for r in range(n - 1, -1, -1):
        row = M[r]
        x[r] = (row[n] - sum(row[j] * x[j] for j in range(r + 1, n))) / row[r]
    return x


def level_pose(obj: np.ndarray, img: np.ndarray, camera: CameraModel, down: np.ndarray, init: TagPose) -> TagPose:
    """Refine a pose whose plane normal (object +z) is known to be `down` (4 DoF: yaw about it + t).

    With a gimbal holding the camera nadir (and the deck level) the normal is known far better
    than a few-pixel tag can tell it; fixing it removes the tilt/distance coupling that makes the
    free pose of a small, far tag misjudge its height. Gauss-Newton on normalised image coordinates,
    with the analytic Jacobian of the projection (u, v) = (P_x, P_y) / P_z of P = A Rz(yaw) o + t.
    """
    obj = np.asarray(obj, dtype=np.float64).reshape(-1, 3)
    pts = np.asarray(img, dtype=np.float64).reshape(-1, 2)
    if camera.has_distortion:
        rays = camera.unproject(pts)
        xy = rays[:, :2] / rays[:, 2:3]
        meas = xy.tolist()
    else:  # the pinhole's normalised coordinates directly (unproject's unit rays, not normalised)
        fx, fy, cx, cy, skew = camera.fx, camera.fy, camera.cx, camera.cy, float(camera.K[0, 1])
        meas = [((u - cx - skew * y) / fx, y) for u, y in ((u, (v - cy) / fy) for u, v in pts.tolist())]
        xy = np.array(meas)
    A = _align_z(np.asarray(down, dtype=np.float64))
    Rl = A.T @ init.R  # init rotation in the aligned frame; keep its rotation about z
    yaw = float(np.arctan2(Rl[1, 0] - Rl[0, 1], Rl[0, 0] + Rl[1, 1]))
    t = [float(v) for v in np.asarray(init.t, dtype=np.float64).reshape(3)]
    # a handful of points: plain floats beat numpy's per-call cost here
    pts_o = obj.tolist()
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = A.tolist()
    for _ in range(20):
        c, s = math.cos(yaw), math.sin(yaw)
        # J^T J (upper triangle h_ik) and J^T r over the rows (u and v of each point)
        h00 = h01 = h02 = h03 = h11 = h13 = h22 = h23 = h33 = g0 = g1 = g2 = g3 = 0.0
        for (ox, oy, oz), (mx, my) in zip(pts_o, meas):
            rx, ry = c * ox - s * oy, s * ox + c * oy  # Rz(yaw) o (its z is oz); d/dyaw is (-ry, rx, 0)
            iz = 1.0 / (a20 * rx + a21 * ry + a22 * oz + t[2])
            u = (a00 * rx + a01 * ry + a02 * oz + t[0]) * iz
            v = (a10 * rx + a11 * ry + a12 * oz + t[1]) * iz
            dz = a21 * rx - a20 * ry
            # rows of d(u, v)/d(yaw, t_x, t_y, t_z), with d(u, v)/dP = [[1, 0, -u], [0, 1, -v]] / P_z
            ju = ((a01 * rx - a00 * ry) - u * dz) * iz
            jv = ((a11 * rx - a10 * ry) - v * dz) * iz
            ru, rv = u - mx, v - my
            wu, wv = -u * iz, -v * iz
            h00 += ju * ju + jv * jv
            h01 += ju * iz
            h02 += jv * iz
            h03 += ju * wu + jv * wv
            h11 += iz * iz
            h13 += iz * wu
            h22 += iz * iz
            h23 += iz * wv
            h33 += wu * wu + wv * wv
            g0 += ju * ru + jv * rv
            g1 += iz * ru
            g2 += iz * rv
            g3 += wu * ru + wv * rv
        H = [[h00, h01, h02, h03, -g0], [h01, h11, 0.0, h13, -g1], [h02, 0.0, h22, h23, -g2], [h03, h13, h23, h33, -g3]]
        step = _solve_augmented(H)
        if step is None:
            break
        yaw += step[0]
        t = [t[0] + step[1], t[1] + step[2], t[2] + step[3]]
        if max(abs(x) for x in step) < 1e-8:  # radians and metres: far below what the pixels resolve
            break
    R = A @ _rz(yaw)
    P = obj @ R.T + np.array(t)
    r = P[:, :2] / P[:, 2:3] - xy
    err = float(np.sqrt(np.mean(r**2 @ [camera.fx**2, camera.fy**2])))
    return TagPose(R=R, t=np.array(t), reprojection_error_px=err)


def height_above_board(pose: TagPose) -> float:
    """Distance of the camera centre from the tag/board plane, metres (|normal . t|)."""
    return float(abs(pose.R[:, 2] @ pose.t))


def range_from_size(pixel_width: float, size_m: float, focal_px: float) -> float:
    """h ~ f * S / Pw: range to a fronto-parallel tag from its apparent size."""
    return float(focal_px * size_m / pixel_width) if pixel_width > 0 else float("inf")
