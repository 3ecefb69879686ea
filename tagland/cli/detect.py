"""`tagland detect INPUT...`: AprilTags in image files, video files or a camera device.

Each INPUT is processed on its own: a bad one (missing, a directory, not an image, a truncated
JPEG, a video that will not open) prints one `tagland: error: INPUT: problem` line on stderr and
nothing is written for it; the others are still processed; the exit status is then 2.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Iterator, Optional

import typer

from tagland.config.vision import DECODE_SHARPENING
from tagland.errors import UserError
from tagland.output_dir import write_file_atomic
from tagland.quiet import quiet_stderr

VIDEO_EXTS = {".mp4", ".avi", ".mkv", ".mov", ".webm", ".m4v", ".mpg", ".mpeg", ".wmv", ".flv", ".ts", ".mjpeg"}
IMAGE_EXTS = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".pgm", ".ppm", ".pnm"}
_MAGIC = [(b"\xff\xd8\xff", "JPEG"), (b"\x89PNG\r\n\x1a\n", "PNG"), (b"BM", "BMP"), (b"II*\x00", "TIFF"),
          (b"MM\x00*", "TIFF"), (b"RIFF", "WEBP"), (b"P5", "PNM"), (b"P6", "PNM"), (b"P2", "PNM"), (b"P3", "PNM")]


def register(app: typer.Typer) -> None:
    app.command("detect")(detect)


def detect(
    inputs: list[str] = typer.Argument(..., metavar="INPUT...", help="Image files, video files, or a camera (/dev/video0 or 0)."),
    as_json: bool = typer.Option(False, "--json", help="One JSON object per frame on stdout."),
    annotate: Optional[Path] = typer.Option(None, "--annotate", help="Write annotated frames (PNG) into this directory."),
    calibration: Optional[Path] = typer.Option(None, "--calibration", help="OpenCV or ROS camera calibration file."),
    board_file: Optional[Path] = typer.Option(None, "--board", help="Board file (TOML/JSON): report only its ids."),
    decimate: float = typer.Option(2.0, "--decimate", min=1.0, max=8.0, help="AprilTag quad_decimate."),
    refine_edges: bool = typer.Option(True, "--refine-edges/--no-refine-edges", help="AprilTag refine_edges."),
    decode_sharpening: float = typer.Option(DECODE_SHARPENING, "--decode-sharpening", min=0.0, max=10.0,
                                            help="AprilTag decode_sharpening (its own default: 0.25)."),
    max_frames: Optional[int] = typer.Option(None, "--max-frames", min=1, help="Stop a video/camera after N frames."),
) -> None:
    """Detect tag36h11 tags; print them per frame (--json for machine-readable lines)."""

    from tagland.vision.board import load_board
    from tagland.vision.calibration import load_calibration
    from tagland.vision.detector import TagDetector

    board = load_board(board_file) if board_file is not None else None
    camera = load_calibration(calibration) if calibration is not None else None
    made_annotate = annotate is not None and not annotate.exists()
    if annotate is not None:
        if annotate.exists() and not annotate.is_dir():
            raise UserError(f"{annotate}: --annotate needs a directory, this is a file")
        try:
            annotate.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UserError(f"{annotate}: cannot create directory ({exc.strerror})") from None
        if not os.access(annotate, os.W_OK):
            raise UserError(f"{annotate}: directory is not writable")
    detector = TagDetector(board, decimate=decimate, refine_edges=refine_edges, decode_sharpening=decode_sharpening)
    bad = 0
    for src in inputs:
        try:
            frames = open_source(src, want_color=annotate is not None, max_frames=max_frames)
            for k, gray, color in frames:
                dets = detector.detect(gray)
                _report(src, k, gray, dets, as_json)
                if annotate is not None:
                    _write_annotated(annotate, src, k, color if color is not None else gray, dets, board, camera)
        except UserError as exc:
            bad += 1
            sys.stdout.flush()
            print(f"tagland: error: {' '.join(str(exc).split())}", file=sys.stderr)
    if made_annotate and not any(annotate.iterdir()):
        annotate.rmdir()  # every input was bad: leave nothing behind
    if bad:
        raise typer.Exit(2)


def _report(src: str, k: int, gray, dets, as_json: bool) -> None:
    from tagland.vision.grid import cell_of

    h, w = gray.shape[:2]
    rows = []
    for d in dets:
        cell = cell_of(d.center[0], d.center[1], w, h, 11)
        rows.append({"id": d.tag_id, "corners": [[round(float(x), 4), round(float(y), 4)] for x, y in d.corners],
                     "center": [round(d.center[0], 4), round(d.center[1], 4)], "pixel_width": round(d.pixel_width, 4),
                     "cell": list(cell) if cell is not None else None})
    if as_json:
        print(json.dumps({"source": src, "frame": k, "width": w, "height": h, "detections": rows}), flush=False)
    else:
        found = ", ".join(f"id {r['id']} at ({r['center'][0]:.1f}, {r['center'][1]:.1f}) Pw {r['pixel_width']:.1f} px "
                          f"cell ({r['cell'][0]},{r['cell'][1]})" for r in rows) or "no tags"
        print(f"{src} [{k}] {w}x{h}: {found}")


# ---- inputs --------------------------------------------------------------------------------------


def _camera_index(src: str) -> int | str | None:
    if src.isdigit():
        return int(src)
    if src.startswith("/dev/video"):
        return src
    return None


def open_source(src: str, want_color: bool = False, max_frames: int | None = None) -> Iterator[tuple]:
    """Yield (frame index, grey uint8, colour BGR or None). Raises UserError naming `src` on a bad input.

    Images are checked completely before the first frame is yielded (nothing is reported for a
    broken file); a video must open and deliver its first frame.
    """
    cam = _camera_index(src)
    if cam is not None:
        return _video(src, cam, want_color, max_frames, "camera")
    p = Path(src)
    if not p.exists():
        raise UserError(f"{src}: no such file")
    if p.is_dir():
        raise UserError(f"{src}: is a directory, not an image or video")
    if not p.is_file():  # reading a FIFO blocks until a writer comes; a device is not a file
        raise UserError(f"{src}: is {'a FIFO' if p.is_fifo() else 'a socket' if p.is_socket() else 'a device'}, "
                        "not an image or video file (cameras: /dev/videoN or N)")
    try:
        with open(p, "rb") as f:
            head = f.read(16)
    except OSError as exc:
        raise UserError(f"{src}: cannot read ({exc.strerror})") from None
    kind = next((name for magic, name in _MAGIC if head.startswith(magic)), None)
    if kind == "WEBP" and head[8:12] != b"WEBP":
        kind = None
    ext = p.suffix.lower()
    if kind is not None:
        return iter([_image(p, src, want_color)])
    if ext in IMAGE_EXTS:
        raise UserError(f"{src}: not an image (the content is not {ext[1:].upper()} or any image format)")
    return _video(src, str(p), want_color, max_frames, "video")


def _image(p: Path, src: str, want_color: bool) -> tuple:
    import cv2
    from PIL import Image, UnidentifiedImageError

    Image.MAX_IMAGE_PIXELS = None  # a large photo is not a decompression bomb here
    try:  # full decode by a strict decoder: cv2 fills a truncated JPEG with grey and says nothing
        with Image.open(p) as im:
            im.load()
    except (UnidentifiedImageError, Exception) as exc:  # any failure of the strict decoder (EOFError, struct.error...)
        msg = str(exc).split("(")[0].strip() or exc.__class__.__name__
        raise UserError(f"{src}: broken image ({msg})") from None
    with quiet_stderr():  # libpng's warnings on odd chunks
        gray = cv2.imread(str(p), cv2.IMREAD_GRAYSCALE)
        color = cv2.imread(str(p), cv2.IMREAD_COLOR) if want_color and gray is not None else None
    if gray is None:
        raise UserError(f"{src}: cannot decode the image")
    return 0, gray, color


def _video(src: str, target, want_color: bool, max_frames: int | None, what: str) -> Iterator[tuple]:
    import cv2

    with quiet_stderr():
        cap = cv2.VideoCapture(target)
        opened = cap.isOpened()
    with quiet_stderr():
        ok, frame = cap.read() if opened else (False, None)
    if not opened:
        cap.release()
        raise UserError(f"{src}: {what} will not open")
    if not ok or frame is None:
        cap.release()
        raise UserError(f"{src}: {what} opened but gave no frame")

    def frames():
        nonlocal ok, frame
        k = 0
        try:
            while ok and frame is not None and (max_frames is None or k < max_frames):
                gray = frame if frame.ndim == 2 else cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
                yield k, gray, (frame if want_color else None)
                k += 1
                with quiet_stderr():
                    ok, frame = cap.read()
        finally:
            cap.release()

    return frames()


# ---- annotation ------------------------------------------------------------------------------------


def _write_annotated(out_dir: Path, src: str, k: int, image, dets, board, camera) -> None:
    import cv2

    from tagland.types import VehicleState
    from tagland.vision.grid import cell_of
    from tagland.vision.overlay import draw_overlay, hud_text

    h, w = image.shape[:2]
    big = max(dets, key=lambda d: d.pixel_width) if dets else None
    cell = cell_of(big.center[0], big.center[1], w, h, 11) if big is not None else None
    height = None
    if big is not None and board is not None and camera is not None:
        from tagland.vision.pose import board_pose, height_above_board

        cam = camera if (camera.width, camera.height) == (w, h) else camera.scaled(w, h)
        pose = board_pose(dets, cam, board, attitude=VehicleState())
        height = height_above_board(pose) if pose is not None else None
    hud = hud_text(cell, None, big.pixel_width if big is not None else None, height)
    img = draw_overlay(image, dets, cell=cell, hud=hud)
    stem = Path(src).stem if _camera_index(src) is None else f"camera{Path(src).name}"
    name = f"{stem}.png" if k == 0 and Path(src).suffix.lower() not in VIDEO_EXTS and _camera_index(src) is None \
        else f"{stem}_{k:06d}.png"
    def write(tmp: Path) -> None:
        if not cv2.imwrite(str(tmp), img):
            raise OSError(f"OpenCV could not write {tmp.name}")

    write_file_atomic(out_dir / name, write)
