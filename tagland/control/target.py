"""Which tag to track, which point to aim at, and how high above it the camera is.

Tracked tag: the physically largest tag seen (by `tag_size_m`; by pixel width when sizes are
unknown), ties broken by the lower id. That is the paper's use of the board: the large tag while
it is in the frame, the small one for the last metres when the large one has left it.

Aim point (pixels, OpenCV convention): the tracked tag's centre ('tag', the paper), or the board
centre from the vision layer ('board'), falling back to the tag centre when the board centre is
missing or not finite. A board centre outside the frame is clamped onto the frame's edge: its
direction is still right and the edge cell's command pulls towards it.

Height above the tag (camera depth; the gimbal keeps the camera nadir): from the tag's known size,
h = f*S/Pw (exact for a tag parallel to the image plane, wherever it is in the frame), or from the
pose's z. `metres_per_px` converts image offsets of the aim point to metres at that depth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tagland.config.pilot import PilotConfig
from tagland.types import Detection, Observation, TagPose


@dataclass(frozen=True)
class Target:
    detection: Detection
    aim_px: tuple[float, float]
    aim_source: str  # "tag <id>" | "board"
    height_m: float | None
    metres_per_px: float | None


def select(dets: list[Detection]) -> Detection:
    def key(d: Detection):
        s = d.tag_size_m if d.tag_size_m is not None and math.isfinite(d.tag_size_m) and d.tag_size_m > 0 else 0.0
        return (-s, -float(d.pixel_width), d.tag_id)

    return min(dets, key=key)


def _pose_depth(pose: TagPose | None) -> float | None:
    try:
        z = float(pose.t[2]) if pose is not None else None
    except (TypeError, ValueError, IndexError):
        return None
    return z if z is not None and math.isfinite(z) and 0.0 < z < 1e4 else None


def height_of(det: Detection, obs: Observation, cfg: PilotConfig) -> tuple[float | None, float | None]:
    """(height_m, metres_per_px) of the tracked tag, either None when unknown."""
    focal = obs.focal_px
    focal = float(focal) if focal is not None and math.isfinite(focal) and focal > 0 else cfg.descent.reference_focal_px
    src = cfg.descent.range_source
    if src in ("pose", "auto"):
        z = _pose_depth(obs.board_pose) or _pose_depth(det.pose)
        if z is not None:
            return z, z / focal  # z < 1e4 and focal > 0: finite
        if src == "pose":
            return None, None
    s = det.tag_size_m
    if s is None or not math.isfinite(s) or s <= 0:
        return None, None
    mpp = s / float(det.pixel_width)
    h = focal * mpp
    return (h, mpp) if math.isfinite(h) and 0.0 < h < 1e4 else (None, None)


def _aim(obs: Observation, det: Detection, cfg: PilotConfig, size: tuple[int, int]) -> tuple[tuple[float, float], str]:
    if cfg.grid.aim == "board" and obs.board_center_px is not None:
        try:
            bx, by = (float(v) for v in obs.board_center_px)
        except (TypeError, ValueError):
            bx = by = math.nan
        if math.isfinite(bx) and math.isfinite(by):
            w, h = size
            return (min(max(bx, -0.5), w - 0.5), min(max(by, -0.5), h - 0.5)), "board"
    return (float(det.center[0]), float(det.center[1])), f"tag {det.tag_id}"


def target_of(obs: Observation, dets: list[Detection], cfg: PilotConfig, size: tuple[int, int]) -> Target:
    det = select(dets)
    aim, src = _aim(obs, det, cfg, size)
    h, mpp = height_of(det, obs, cfg)
    return Target(det, aim, src, h, mpp)
