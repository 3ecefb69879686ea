"""`tagland bench vision`: ms per 640x480 rendered frame, full-frame and tracking, one thread.

Frames: the default camera descending from 8 m to 0.7 m over the paper's deck (circle, r 5 m,
1 m/s) with the vehicle wandering around it, rendered by the planar renderer (seeded).
"""

from __future__ import annotations

import json

import typer

bench_app = typer.Typer(help="Benchmarks (single thread; report them, never assert them in tests).", no_args_is_help=True)


def register(app: typer.Typer) -> None:
    app.add_typer(bench_app, name="bench")
    bench_app.command("vision")(vision)
    bench_app.command("stream")(_stream)
    from tagland.cli.bench_sim import sim  # typer and the standard library only

    bench_app.command("sim")(sim)


def _stream(
    frames: int = typer.Option(300, "--frames", min=10, max=100000, help="Frames to measure (30 fps)."),
) -> None:
    """Latency of the simulator's MJPEG camera stream on loopback: median, p95, max, frames received."""
    from tagland.cli.bench_stream import stream

    stream(frames)


def _frames(n: int, seed: int):
    import numpy as np

    from tagland.sim.render import PlanarRenderer, nadir_rotation
    from tagland.vision.board import default_board
    from tagland.vision.camera import default_camera

    r = PlanarRenderer(default_camera(), default_board(), ground_seed=seed)
    rng = np.random.default_rng(seed)
    ph = rng.uniform(0, 2 * np.pi, 3)
    for k in range(n):
        t = k / 30.0
        h = 8.0 + (0.7 - 8.0) * k / max(n - 1, 1)
        deck = (5 * np.cos(t / 5), 5 * np.sin(t / 5), -0.5, t / 5 + np.pi / 2)
        cam = [deck[0] + 0.3 * h * np.sin(3 * t + ph[0]), deck[1] + 0.25 * h * np.cos(4 * t + ph[1]), -0.5 - h]
        R = nadir_rotation(0.1 * np.sin(t + ph[2]))
        yield t, r, (cam, R, deck), h


def vision(
    frames: int = typer.Option(300, "--frames", min=10, max=100000, help="Frames in the descent (30 fps)."),
    seed: int = typer.Option(0, "--seed", min=0, help="Ground texture and path seed."),
    as_json: bool = typer.Option(False, "--json", help="Print the numbers as JSON."),
) -> None:
    """Median/p95 ms per frame: render, full-frame detect (decimate 1 and 2), tracking detect;
    and the height error of the observation's board pose against the rendered truth."""
    import time

    import cv2
    import numpy as np

    from tagland import __version__
    from tagland.vision.board import default_board
    from tagland.vision.detector import TagDetector
    from tagland.vision.tracking import TrackingDetector

    cv2.setNumThreads(1)
    board = default_board()
    full1, full2 = TagDetector(board, decimate=1.0), TagDetector(board, decimate=2.0)
    trk = TrackingDetector(board, decimate=1.0)
    ms: dict[str, list[float]] = {"render": [], "full_decimate1": [], "full_decimate2": [], "tracking": []}
    same = found_full = found_trk = 0
    modes: dict[str, int] = {}
    from tagland.types import VehicleState
    from tagland.vision.camera import default_camera
    from tagland.vision.observe import build_observation
    from tagland.vision.pose import height_above_board

    camera = default_camera()
    height_err: list[float] = []
    for t, r, (cam, R, deck), h in _frames(frames, seed):
        a = time.perf_counter()
        img = r.render(cam, R, deck)
        b = time.perf_counter()
        F1 = full1.detect(img)
        c = time.perf_counter()
        full2.detect(img)
        d = time.perf_counter()
        T = trk.detect(img, t)
        e = time.perf_counter()
        for key, dt in zip(ms, (b - a, c - b, d - c, e - d)):
            ms[key].append(dt * 1e3)
        modes[trk.last_mode] = modes.get(trk.last_mode, 0) + 1
        obs = build_observation(T, VehicleState(), t, camera, board)
        if obs.board_pose is not None:
            height_err.append(abs(height_above_board(obs.board_pose) / h - 1.0) * 100.0)
        found_full += bool(F1)
        found_trk += bool(T)
        same += [x.tag_id for x in F1] == [x.tag_id for x in T] and all(
            float(np.max(np.abs(x.corners - y.corners))) < 0.5 for x, y in zip(F1, T))
    out = {
        "tagland": __version__, "frames": frames, "seed": seed, "threads": 1, "size": [640, 480],
        "ms": {k: {"median": round(float(np.median(v)), 3), "p95": round(float(np.percentile(v, 95)), 3)}
               for k, v in ms.items()},
        "tracking_agrees_with_full_frame": round(same / frames, 4),
        "frames_with_tags": {"full_decimate1": found_full, "tracking": found_trk},
        "tracking_modes": modes,
        "height_error_pct": {"frames": len(height_err), "median": round(float(np.median(height_err)), 3),
                             "p95": round(float(np.percentile(height_err, 95)), 3),
                             "max": round(float(np.max(height_err)), 3)} if height_err else None,
    }
    if as_json:
        typer.echo(json.dumps(out))
        return
    typer.echo(f"tagland bench vision: {frames} frames 640x480, descent 8 m -> 0.7 m, 1 thread, seed {seed}")
    for k, v in out["ms"].items():
        typer.echo(f"  {k:<16} median {v['median']:7.3f} ms   p95 {v['p95']:7.3f} ms")
    typer.echo(f"  tracking = full frame (ids, corners < 0.5 px) in {same}/{frames} frames; "
               f"frames with tags: full {found_full}, tracking {found_trk}; modes {modes}")
    if out["height_error_pct"]:
        he = out["height_error_pct"]
        typer.echo(f"  board height error (observation, level pose): median {he['median']:.2f} %  "
                   f"p95 {he['p95']:.2f} %  max {he['max']:.2f} % over {he['frames']} frames")
