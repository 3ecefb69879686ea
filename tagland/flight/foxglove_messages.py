"""Foxglove messages of one flight instant: transforms, camera image and calibration, annotations, scene.

Frames (Foxglove frame ids): `world` is world NED (the project's world frame); `map` is its ENU
twin (x east, y north, z up), a fixed parent so Foxglove's 3D panel shows the flight the right
way up; `vehicle` is body FRD; `deck` is the board frame (x forward, y right, z down, origin at
the board centre on the deck top); `camera` is the camera's OpenCV frame (x right, y down, z out
of the lens). Quaternions are (x, y, z, w) of the child frame in the parent frame.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from tagland.frames import euler_to_R, quaternion_xyzw

WORLD, MAP, VEHICLE, DECK, CAMERA = "world", "map", "vehicle", "deck", "camera"
# ENU from NED: x_enu = east, y_enu = north, z_enu = -down
R_MAP_FROM_WORLD = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


@functools.cache
def messages():
    """`foxglove.messages`, imported on first use (a run without a flight log never loads the SDK) and
    then held: a `from ... import` in each builder cost ~20 us a telemetry row."""
    import foxglove.messages

    return foxglove.messages


def ts(t: float):
    t = max(0.0, float(t))
    sec = int(math.floor(t))
    return messages().Timestamp(sec, min(999_999_999, int(round((t - sec) * 1e9))))


def transform(stamp, parent: str, child: str, translation, R):
    """One FrameTransform at `stamp` (a foxglove Timestamp: one per instant, shared by its transforms);
    R: the child's axes in the parent (3x3 array or nested rows)."""
    x, y, z = translation.tolist() if isinstance(translation, np.ndarray) else (float(v) for v in translation)
    return _transform(stamp, parent, child, x, y, z, quaternion_xyzw(R))


def _transform(stamp, parent: str, child: str, x: float, y: float, z: float, q):
    M = messages()
    return M.FrameTransform(timestamp=stamp, parent_frame_id=parent, child_frame_id=child,
                            translation=M.Vector3(x=x, y=y, z=z), rotation=M.Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]))


def static_transforms(t: float) -> list:
    """map -> world (ENU -> NED): fixed, so it goes on `/tf_static` at the slow rate, not every record."""
    return [transform(ts(t), MAP, WORLD, (0.0, 0.0, 0.0), R_MAP_FROM_WORLD)]


def flight_transforms(rec, camera_offset_frd) -> list:
    """world -> vehicle (truth if the path has it, else the autopilot's estimate), world -> deck
    (simulator only), vehicle -> camera (the gimbal holds it nadir, turning with the heading).

    In plain floats (rows of lists, not 3x3 arrays): it runs for every 50 Hz record, where numpy's
    small arrays and products cost more than the arithmetic."""
    tr, v = rec.truth, rec.vehicle
    if tr is not None:
        pos, R = tr.pos_ned.tolist(), np.asarray(tr.R_ned_frd, dtype=np.float64).tolist()
    elif v is not None:
        pos, R = [float(c) for c in v.position_ned], euler_to_R(v.roll, v.pitch, v.yaw).tolist()
    else:
        return []
    stamp = ts(rec.t)
    out = [_transform(stamp, WORLD, VEHICLE, *pos, quaternion_xyzw(R))]
    out.append(_transform(stamp, VEHICLE, CAMERA, *camera_offset_frd, quaternion_xyzw(_vehicle_from_camera(R))))
    if tr is not None:
        ro = tr.rover
        c, s = math.cos(ro.yaw), math.sin(ro.yaw)  # yaw_matrix(ro.yaw)'s entries
        out.append(_transform(stamp, WORLD, DECK, ro.north, ro.east, tr.deck_down,
                              quaternion_xyzw(((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0)))))
    return out


def _vehicle_from_camera(R) -> tuple:
    """R_wv.T @ nadir_camera_rotation(heading of R_wv), rows of floats: the gimbal's camera, level and turning
    with the vehicle's heading, in the vehicle's body FRD. R: R_wv as rows."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    yaw = math.atan2(r10, r00)
    c, s = math.cos(yaw), math.sin(yaw)
    # nadir_camera_rotation(yaw) = [[-s, -c, 0], [c, -s, 0], [0, 0, 1]]; row i of the product is column i of R_wv
    return ((-s * r00 + c * r10, -c * r00 - s * r10, r20),
            (-s * r01 + c * r11, -c * r01 - s * r11, r21),
            (-s * r02 + c * r12, -c * r02 - s * r12, r22))


def compressed_image(t: float, gray: np.ndarray, quality: int):
    import cv2

    ok, buf = cv2.imencode(".jpg", gray, [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:
        raise RuntimeError("JPEG encoding failed")
    return messages().CompressedImage(timestamp=ts(t), frame_id=CAMERA, data=buf.tobytes(), format="jpeg")


def camera_calibration(t: float, camera):
    from foxglove.messages import CameraCalibration

    K = [float(v) for v in np.asarray(camera.K).reshape(-1)]
    P = [K[0], K[1], K[2], 0.0, K[3], K[4], K[5], 0.0, K[6], K[7], K[8], 0.0]
    D = [float(v) for v in camera.dist] or [0.0] * 5
    return CameraCalibration(timestamp=ts(t), frame_id=CAMERA, width=int(camera.width), height=int(camera.height),
                             distortion_model="plumb_bob", D=D, K=K, R=[1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0], P=P)


def _color(r, g, b, a=1.0):
    return messages().Color(r=r, g=g, b=b, a=a)


@functools.lru_cache(maxsize=4)
def _grid(width: int, height: int, grid_n: int) -> list:
    """The line list of the 11x11 matrix's inner lines (the same for every frame of a camera)."""
    from foxglove.messages import Point2

    grid = []
    for i in range(1, grid_n):
        x, y = i * width / grid_n - 0.5, i * height / grid_n - 0.5
        grid += [Point2(x=x, y=-0.5), Point2(x=x, y=height - 0.5), Point2(x=-0.5, y=y), Point2(x=width - 0.5, y=y)]
    return grid


def image_annotations(t: float, detections, cell, width: int, height: int, grid_n: int = 11):
    """Tag outlines and ids, the 11x11 matrix (Figure 4) and the pilot's selected cell."""
    from foxglove.messages import ImageAnnotations, Point2, PointsAnnotation, PointsAnnotationType, TextAnnotation

    stamp = ts(t)
    points = [PointsAnnotation(timestamp=stamp, type=PointsAnnotationType.LineList, points=_grid(width, height, grid_n),
                               outline_color=_color(1.0, 1.0, 1.0, 0.5), thickness=1.0)]
    texts = []
    if cell is not None:
        i, j = cell
        x0, y0 = i * width / grid_n - 0.5, j * height / grid_n - 0.5
        x1, y1 = x0 + width / grid_n, y0 + height / grid_n
        points.append(PointsAnnotation(
            timestamp=stamp, type=PointsAnnotationType.LineLoop, thickness=2.0,
            points=[Point2(x=x0, y=y0), Point2(x=x1, y=y0), Point2(x=x1, y=y1), Point2(x=x0, y=y1)],
            outline_color=_color(1.0, 0.85, 0.0), fill_color=_color(1.0, 0.85, 0.0, 0.25)))
    for d in detections or ():
        corners = [Point2(x=float(x), y=float(y)) for x, y in d.corners]
        points.append(PointsAnnotation(timestamp=stamp, type=PointsAnnotationType.LineLoop, points=corners,
                                       outline_color=_color(0.0, 1.0, 0.0), thickness=2.0))
        texts.append(TextAnnotation(timestamp=stamp, position=Point2(x=float(d.center[0]), y=float(d.center[1])),
                                    text=f"id {d.tag_id}", font_size=14.0, text_color=_color(1.0, 0.2, 0.2),
                                    background_color=_color(0.0, 0.0, 0.0, 0.5)))
    return ImageAnnotations(points=points, texts=texts)


def scene(t: float, board, rover_size=(3.2, 1.2, 0.5)):
    """The board (white, with its tags in black) on top of the rover (grey), both in the deck frame."""
    from foxglove.messages import CubePrimitive, Pose, Quaternion, SceneEntity, SceneUpdate, Vector3

    def cube(x, y, z, sx, sy, sz, color):
        return CubePrimitive(pose=Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=0, y=0, z=0, w=1)),
                             size=Vector3(x=sx, y=sy, z=sz), color=color)

    stamp = ts(t)
    L, W, H = rover_size
    rover = SceneEntity(timestamp=stamp, frame_id=DECK, id="rover", frame_locked=True,
                        cubes=[cube(0.0, 0.0, H / 2 + 0.011, L, W, H, _color(0.35, 0.35, 0.4))])
    board_cubes = [cube(0.0, 0.0, 0.005, board.length_m, board.width_m, 0.01, _color(0.95, 0.95, 0.95))]
    for tag in board.tags:
        board_cubes.append(cube(float(tag.center_xy[0]), float(tag.center_xy[1]), -0.001, tag.size_m, tag.size_m,
                                0.002, _color(0.05, 0.05, 0.05)))
    plate = SceneEntity(timestamp=stamp, frame_id=DECK, id="board", frame_locked=True, cubes=board_cubes)
    return SceneUpdate(entities=[plate, rover])
