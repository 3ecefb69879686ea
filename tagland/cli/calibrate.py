"""`tagland calibrate INPUT...`: camera intrinsics and distortion from views of a chessboard or ChArUco.

INPUTs are images, videos or a camera (/dev/video0 or 0), read as `tagland detect` reads them.
Frames without the pattern and near-duplicates of a kept view are skipped; Ctrl-C while reading
a camera stops reading and calibrates what was kept. The file is written only when the
calibration succeeded; an existing --out is never overwritten.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from tagland.errors import UserError


def register(app: typer.Typer) -> None:
    app.command("calibrate")(calibrate)


def calibrate(
    inputs: list[str] = typer.Argument(..., metavar="INPUT...", help="Images, videos, or a camera (/dev/video0 or 0)."),
    pattern: str = typer.Option(..., "--pattern", help="chessboard or charuco."),
    cols: int = typer.Option(..., "--cols", help="Squares across the pattern (a 10 x 7 chessboard has 9 x 6 inner corners)."),
    rows: int = typer.Option(..., "--rows", help="Squares down the pattern."),
    square: float = typer.Option(..., "--square", help="Side of one square, metres."),
    marker: Optional[float] = typer.Option(None, "--marker", help="ChArUco: side of one marker, metres."),
    dictionary: str = typer.Option("DICT_6X6_250", "--dictionary", help="ChArUco: the ArUco dictionary."),
    out: Path = typer.Option(Path("camera.yaml"), "--out", help="OpenCV FileStorage YAML to write (must not exist)."),
    min_views: int = typer.Option(6, "--min-views", min=3, help="Fail with fewer usable views than this."),
    max_views: int = typer.Option(40, "--max-views", min=3, max=500, help="Stop reading once this many views are kept."),
    max_frames: Optional[int] = typer.Option(None, "--max-frames", min=1, help="Read at most N frames of a video or camera."),
) -> None:
    """Calibrate a camera (OpenCV); write the YAML that every --calibration flag reads."""
    from tagland.cli.detect import VIDEO_EXTS, _camera_index, open_source
    from tagland.vision.calibrate import Pattern, ViewPicker, calibrate as solve, write_calibration

    spec = Pattern(pattern, cols, rows, square, marker, dictionary)
    _check_out(out)
    picker = ViewPicker(spec, max_views=max_views)
    for src in inputs:
        frames = open_source(src, max_frames=max_frames)
        is_stream = _camera_index(src) is not None
        numbered = is_stream or Path(src).suffix.lower() in VIDEO_EXTS  # frames of a video: src#k
        try:
            for k, gray, _ in frames:
                name = f"{src}#{k}" if numbered or k > 0 else src
                if picker.add(gray, name) == "kept":
                    typer.echo(f"  view {len(picker.views)}: {name}")
                if picker.full:
                    break
        except KeyboardInterrupt:
            if not is_stream:
                raise
            typer.echo("  stopped reading the camera (Ctrl-C)")
        if picker.full:
            typer.echo(f"  {max_views} views kept: the rest of the input is not read")
            break
    if picker.size is None:
        raise UserError("no frame was read")
    W, H = picker.size
    typer.echo(f"{picker.frames} frame(s) {W}x{H}: {picker.no_pattern} without the pattern, "
               f"{picker.duplicates} near-duplicate(s), {len(picker.views)} view(s) kept")
    if not picker.views:
        raise UserError(f"the {spec.kind} ({cols} x {rows} squares) was found in none of the {picker.frames} "
                        "frame(s): check --cols/--rows (squares, not inner corners) and --pattern")
    result = solve(picker.views, picker.size, min_views=min_views)
    typer.echo(report(result))
    write_calibration(out, result, spec)
    typer.echo(f"wrote {out}")


def _check_out(out: Path) -> None:
    import os

    if out.exists():
        raise UserError(f"--out {out}: exists (a calibration is not overwritten; move it or choose another name)")
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise UserError(f"--out {out}: {parent} is not a directory")
    if not os.access(parent, os.W_OK):
        raise UserError(f"--out {out}: {parent} is not writable")


def report(result) -> str:
    """RMS, each intrinsic with its 1-sigma uncertainty, per-view errors (worst first), coverage."""
    cam = result.camera
    sx = result.std_fx_fy_cx_cy
    lines = [f"RMS reprojection error {result.rms_px:.3f} px over {len(result.view_errors_px)} views",
             f"fx {cam.fx:.2f} ± {sx[0]:.2f} px   fy {cam.fy:.2f} ± {sx[1]:.2f} px   "
             f"cx {cam.cx:.2f} ± {sx[2]:.2f} px   cy {cam.cy:.2f} ± {sx[3]:.2f} px",
             "   ".join(f"{n} {v:.5f} ± {s:.5f}" for n, v, s in zip(("k1", "k2", "p1", "p2", "k3"), cam.dist,
                                                                   result.std_dist))]
    worst = sorted(result.view_errors_px.items(), key=lambda kv: -kv[1])
    lines.append("per-view RMS (px, worst first): " + ", ".join(f"{n} {e:.3f}" for n, e in worst))
    if result.dropped:
        lines.append(f"dropped as outliers (over 3x the median error): {', '.join(result.dropped)}")
    if result.uncovered:
        from tagland.vision.calibrate import COVERAGE_MIN

        level = "warning" if result.coverage < COVERAGE_MIN else "note"
        lines.append(f"{level}: the pattern never reached {len(result.uncovered)} of 16 image cells "
                     f"({', '.join(result.uncovered)}); the lens there is extrapolated: add views with the "
                     "pattern in those parts of the image")
    return "\n".join(lines)
