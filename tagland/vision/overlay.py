"""The Figure 4 overlay: the N x N matrix, the highlighted cell, each tag's box and id, a HUD line.

Pixels in OpenCV convention; drawing uses cv2's fixed-point `shift` so sub-pixel corners land
where they are. Returns a new BGR image; the input is left as it was.
"""

from __future__ import annotations

import numpy as np

from tagland.vision.grid import cell_corners, line_positions

GRID_BGR = (200, 200, 200)
CELL_BGR = (0, 200, 255)  # amber
BOX_BGR = (0, 255, 0)
CORNER0_BGR = (0, 0, 255)  # the printed TL corner, so the tag's orientation shows
TEXT_BGR = (255, 255, 255)
_SHIFT = 4
_ONE = 1 << _SHIFT


def _fx(p) -> tuple[int, int]:
    return int(round(p[0] * _ONE)), int(round(p[1] * _ONE))


def draw_overlay(bgr: np.ndarray, detections=(), *, grid_n: int = 11, cell: tuple[int, int] | None = None,
                 hud: str | None = None, board_center: tuple[float, float] | None = None) -> np.ndarray:
    """Grid lines, the highlighted `cell` (i column, j row), tag boxes + ids, and `hud` at the bottom."""
    import cv2

    img = cv2.cvtColor(bgr, cv2.COLOR_GRAY2BGR) if bgr.ndim == 2 else bgr.copy()
    h, w = img.shape[:2]
    scale = max(0.35, min(w, h) / 960.0)
    thick = max(1, int(round(min(w, h) / 480.0)))
    if cell is not None and 0 <= cell[0] < grid_n and 0 <= cell[1] < grid_n:
        quad = np.array([_fx(p) for p in cell_corners(cell[0], cell[1], w, h, grid_n)], np.int32)
        # blend inside the cell's bounding box only (outside it the blend is the image itself)
        x0, y0 = np.maximum((quad.min(axis=0) >> _SHIFT) - 2, 0)
        x1, y1 = np.minimum((quad.max(axis=0) >> _SHIFT) + 3, (w, h))
        roi = img[y0:y1, x0:x1]
        layer = roi.copy()
        cv2.fillPoly(layer, [quad - np.array([x0, y0], np.int32) * _ONE], CELL_BGR, cv2.LINE_AA, _SHIFT)
        cv2.addWeighted(layer, 0.35, roi, 0.65, 0, dst=roi)
        cv2.polylines(img, [quad], True, CELL_BGR, thick, cv2.LINE_AA, _SHIFT)
    for x in line_positions(w, grid_n):
        cv2.line(img, _fx((x, -0.5)), _fx((x, h - 0.5)), GRID_BGR, 1, cv2.LINE_AA, _SHIFT)
    for y in line_positions(h, grid_n):
        cv2.line(img, _fx((-0.5, y)), _fx((w - 0.5, y)), GRID_BGR, 1, cv2.LINE_AA, _SHIFT)
    for d in detections:
        c = np.asarray(d.corners, dtype=np.float64)
        quad = np.array([_fx(p) for p in c], np.int32)
        cv2.polylines(img, [quad], True, BOX_BGR, thick + 1, cv2.LINE_AA, _SHIFT)
        cv2.circle(img, _fx(c[0]), 3 * _ONE, CORNER0_BGR, -1, cv2.LINE_AA, _SHIFT)
        cx, cy = d.center
        cv2.drawMarker(img, (int(round(cx)), int(round(cy))), BOX_BGR, cv2.MARKER_CROSS, 8, thick)
        label = f"id {d.tag_id}"
        org = (int(round(c[:, 0].min())), max(12, int(round(c[:, 1].min())) - 4))
        cv2.putText(img, label, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), thick + 2, cv2.LINE_AA)
        cv2.putText(img, label, org, cv2.FONT_HERSHEY_SIMPLEX, scale, BOX_BGR, thick, cv2.LINE_AA)
    if board_center is not None and np.all(np.isfinite(board_center)):
        cv2.drawMarker(img, (int(round(board_center[0])), int(round(board_center[1]))), CELL_BGR,
                       cv2.MARKER_TILTED_CROSS, 14, thick + 1)
    if hud:
        (tw, th), base = cv2.getTextSize(hud, cv2.FONT_HERSHEY_SIMPLEX, scale, thick)
        y0 = h - th - base - 6
        cv2.rectangle(img, (0, y0), (min(w, tw + 10), h), (0, 0, 0), -1)
        cv2.putText(img, hud, (5, h - base - 3), cv2.FONT_HERSHEY_SIMPLEX, scale, TEXT_BGR, thick, cv2.LINE_AA)
    return img


def hud_text(cell=None, command: str | None = None, pixel_width: float | None = None,
             height_m: float | None = None, state: str | None = None) -> str:
    """The HUD line: 'cell (i,j) | cmd ... | Pw 42.1 px | h 3.20 m'."""
    parts = []
    if state:
        parts.append(state)
    parts.append(f"cell ({cell[0]},{cell[1]})" if cell is not None else "cell -")
    if command:
        parts.append(command)
    parts.append(f"Pw {pixel_width:.1f} px" if pixel_width is not None else "Pw -")
    parts.append(f"h {height_m:.2f} m" if height_m is not None else "h -")
    return " | ".join(parts)
