"""A printable landing board at true scale: vector PDF (matplotlib) or raster PNG with its DPI set.

The board is drawn as seen from above with board +x (the rover's heading) up; tags from the
official tag36h11 patterns (`tag_images.tag_image`), black on white, with their white quiet zone.
A thin grey outline marks the board's edge and a caption under the tags says what it is.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tagland.errors import UserError
from tagland.vision.board import Board
from tagland.vision.tag_images import BORDER_CELLS, CELLS, board_texture, tag_image

M_PER_INCH = 0.0254


def caption(board: Board) -> str:
    tags = ", ".join(f"id {t.tag_id}: {t.size_m * 1000:.0f} mm" for t in board.tags)
    return (f"tagland board {board.length_m:g} m x {board.width_m:g} m, {board.family} ({tags}; "
            f"size = black border edge). Print at 100 %. Arrow side = front (rover heading).")


def _draw_vector(board: Board, path: str, fmt: str = "pdf", dpi: float = 72.0) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    W, L = board.width_m, board.length_m
    fig = Figure(figsize=(W / M_PER_INCH, L / M_PER_INCH))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, W)
    ax.set_ylim(0, L)  # page y up = board +x (forward); page x right = board +y
    ax.set_axis_off()
    ax.add_patch(Rectangle((0, 0), W, L, facecolor="white", edgecolor="0.6", linewidth=1.0))
    for t in board.tags:
        img = tag_image(t.tag_id, board.family)
        cell = t.size_m / BORDER_CELLS
        x0 = t.center_xy[1] + W / 2 - CELLS / 2 * cell  # page coordinates of the image's left edge
        y_top = t.center_xy[0] + L / 2 + CELLS / 2 * cell
        for r in range(CELLS):
            for c in range(CELLS):
                if img[r, c] < 128:
                    ax.add_patch(Rectangle((x0 + c * cell, y_top - (r + 1) * cell), cell, cell,
                                           facecolor="black", edgecolor="black", linewidth=0.05))
    ax.annotate("", xy=(W / 2, L - 0.02), xytext=(W / 2, L - 0.12),
                arrowprops=dict(arrowstyle="-|>", color="0.5", lw=2))
    ax.text(W / 2, 0.03, caption(board), ha="center", va="bottom", fontsize=14, color="0.4", wrap=True)
    fig.savefig(path, format=fmt, dpi=dpi)


def _draw_png(board: Board, path: str, dpi: float) -> None:
    import cv2
    from PIL import Image

    ppm = dpi / M_PER_INCH
    tex = board_texture(board, ppm, black=0, white=255, board_grey=255)
    h, w = tex.shape
    cv2.rectangle(tex, (0, 0), (w - 1, h - 1), 150, max(1, int(round(ppm * 0.002))))
    a = int(round(0.1 * ppm))  # heading arrow near the front edge
    if a >= 4:
        cv2.arrowedLine(tex, (w // 2, int(0.12 * ppm)), (w // 2, int(0.02 * ppm)), 128, max(1, a // 20),
                        tipLength=0.4)
    scale = ppm * 0.012 / 22.0  # ~12 mm text
    if scale > 0.2:
        import textwrap

        lines = textwrap.wrap(caption(board), 60)
        for k, line in enumerate(lines):
            y = h - int(0.02 * ppm) - int((len(lines) - 1 - k) * 0.018 * ppm)
            cv2.putText(tex, line, (int(0.02 * ppm), y), cv2.FONT_HERSHEY_SIMPLEX, scale, 110,
                        max(1, int(scale * 2)), cv2.LINE_AA)
    Image.fromarray(tex).save(path, format="PNG", dpi=(dpi, dpi))


def draw_board(board: Board, out: str | Path, dpi: float = 100.0) -> Path:
    """Write the board to `out` (.pdf vector, .png raster at `dpi`), atomically."""
    p = Path(out)
    ext = p.suffix.lower()
    if ext not in (".pdf", ".png"):
        raise UserError(f"{p}: --out must end in .pdf or .png")
    if not dpi > 0:
        raise UserError(f"--dpi: must be positive, got {dpi}")
    px = board.length_m / M_PER_INCH * dpi * board.width_m / M_PER_INCH * dpi
    if ext == ".png" and px > 1.5e9:
        raise UserError(f"--dpi {dpi:g}: the PNG would have {px / 1e6:.0f} Mpx; use a lower --dpi or .pdf")
    from tagland.output_dir import write_file_atomic

    return write_file_atomic(p, lambda tmp: _draw_vector(board, tmp) if ext == ".pdf" else _draw_png(board, tmp, dpi))


def read_png_dpi(path: str | Path) -> tuple[float, np.ndarray]:
    """(dpi, grey image) of a board PNG, for checks."""
    from PIL import Image

    with Image.open(path) as im:
        return float(im.info.get("dpi", (0, 0))[0]), np.array(im.convert("L"))
