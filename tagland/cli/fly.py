"""`tagland fly`: the pilot flying PX4 through MAVSDK, on a real or simulated camera."""

from __future__ import annotations

import sys
from typing import Optional

import typer


def register(app: typer.Typer) -> None:
    app.command("fly")(fly)


def fly(
    connect: str = typer.Option(..., "--connect", help="Autopilot URL (MAVSDK), e.g. udpin://0.0.0.0:14540."),
    camera: str = typer.Option(..., "--camera", help="Camera device (0, /dev/video0), video file, or stream URL."),
    board: str = typer.Option(None, "--board", help="Board file (default: the 3 m x 1 m tag36h11 board)."),
    calibration: str = typer.Option(None, "--calibration", help="OpenCV / ROS camera calibration file."),
    out: str = typer.Option(None, "--out", help="Write telemetry.csv and summary.json here (a new directory)."),
    controller: Optional[str] = typer.Option(None, "--controller", help="Pilot preset: deck, tagland, paper or pursuit [default: deck]."),
    profile: str = typer.Option("linear", "--profile", help="Matrix-law profile: linear or table."),
    connect_timeout: float = typer.Option(10.0, "--connect-timeout", help="Wait this long for an autopilot, s."),
    camera_timeout: float = typer.Option(5.0, "--camera-timeout", help="Wait this long for the first frame, s."),
    max_duration: float = typer.Option(600.0, "--max-duration", help="Give up into HOLD after this long, s."),
    on_interrupt: str = typer.Option("hold", "--on-interrupt", help="Ctrl-C leaves offboard into: hold or land."),
    landing_target_only: bool = typer.Option(
        False, "--landing-target-only", help="Only send LANDING_TARGET (never arm or fly offboard)."
    ),
    landing_target_frame: str = typer.Option("px4", "--landing-target-frame", help="px4 (LOCAL_NED x/y/z) or ardupilot (BODY_FRD angles)."),
    pilot_limit: float = typer.Option(0.25, "--watchdog-pilot-limit", help="Pilot loop stall limit, s."),
    camera_limit: float = typer.Option(1.0, "--watchdog-camera-limit", help="Camera stall limit, s."),
    set_failsafe: str = typer.Option(None, "--set-failsafe", help="Let fly set PX4's offboard-loss action (COM_OBL_RC_ACT) "
                                     "to hold or land for the flight, and put it back after."),
    target_hint: str = typer.Option(None, "--target-hint", metavar="URL", help="Listen at udpin://HOST:PORT for the "
                                    "rover's own position (GLOBAL_POSITION_INT or FOLLOW_TARGET), given to the pilot."),
    foxglove: bool = typer.Option(False, "--foxglove", help="Also serve the flight live to Foxglove (ws://127.0.0.1:8765)."),
) -> None:
    """Fly the landing on PX4 (arm, take off to 8 m, hold, track the board in offboard attitude, land)."""
    from tagland.config import validate
    from tagland.config.fly import FlyConfig
    from tagland.companion.fly import fly as run
    from tagland.companion.mavsdk_link import FlyError

    cfg = validate(FlyConfig, {
        "connect": connect, "camera": camera, "board": board, "calibration": calibration, "out": out,
        **({"controller": controller} if controller is not None else {}),  # None: FlyConfig's default, defined once
        "profile": profile, "connect_timeout_s": connect_timeout,
        "camera_timeout_s": camera_timeout, "max_duration_s": max_duration, "on_interrupt": on_interrupt,
        "landing_target_only": landing_target_only, "landing_target_frame": landing_target_frame,
        "watchdog": {"pilot_limit_s": pilot_limit, "camera_limit_s": camera_limit}, "set_failsafe": set_failsafe,
        "target_hint": target_hint,
        "foxglove": foxglove,
    }, "fly")
    try:
        summary = run(cfg)
    except FlyError as exc:
        print(f"tagland fly: stopped: {' '.join(str(exc).split())}", file=sys.stderr)
        raise typer.Exit(1) from None
    parts = [f"tagland fly: {summary['outcome']} after {summary['wall_time_s']:.1f} s"]
    if summary.get("time_to_land_s") is not None:
        parts.append(f"{summary['time_to_land_s']:.1f} s from the tag seen at altitude to landed")
    if out:
        parts.append(f"log in {out}/")
    typer.echo("; ".join(parts))
