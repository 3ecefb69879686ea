"""`tagland fly`: the same pilot core, in real time, against PX4 through MAVSDK.

Order of things (everything that can be wrong with the user's input fails first, with one line,
before anything is armed): URL syntax and output directory -> camera model and board files ->
camera opens and yields a frame -> an autopilot answers and streams telemetry. Then:

- the vision thread turns the newest frame into the newest Observation;
- the pilot task runs `pilot.step(observation, t)` at `pilot_hz` (10 Hz) and hands the setpoint
  to `MavsdkLink.apply` (mode commands on change; offboard after a streamed pre-roll);
- the watchdog thread levels the vehicle and then HOLDs if the pilot loop or the camera stalls
  while the vehicle is under offboard control;
- link loss (no heartbeat), PX4 refusing what the flight needs, or PX4 leaving offboard by itself
  end the flight with a clear one-line reason (`FlyError`); Ctrl-C levels and leaves offboard
  into HOLD (or LAND). A telemetry log and a summary are written like the simulator's.
"""

from __future__ import annotations

import asyncio
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

from tagland.config.fly import FlyConfig
from tagland.errors import UserError
from tagland.flight.summary import Outcome, write_summary
from tagland.output_dir import check_out_dir, discard_staged, make_staging_dir, publish
from tagland import stop_signals
from tagland.companion.mavsdk_link import FlyError, check_connect_url


def _vision_setup(cfg: FlyConfig):
    from tagland.vision.board import default_board, load_board
    from tagland.vision.calibration import load_calibration
    from tagland.vision.camera import default_camera

    board = load_board(cfg.board) if cfg.board else default_board()
    camera = load_calibration(cfg.calibration) if cfg.calibration else default_camera()
    return camera, board


def _fit_camera(camera, cfg: FlyConfig, w: int, h: int):
    if camera.size == (w, h):
        return camera
    if cfg.calibration:
        raise UserError(f"--calibration {cfg.calibration}: calibrated for {camera.size[0]}x{camera.size[1]} "
                        f"but --camera {cfg.camera} gives {w}x{h}")
    return camera.scaled(w, h)  # the default camera's field of view at this resolution


def _pilot_for(cfg: FlyConfig, touchdown_thrust: float | None):
    """The pilot preset, its touchdown thrust (`thrust.min_thrust`) the vehicle's MPC_MANTHR_MIN when
    it has one: PX4 detects landing in OFFBOARD only at or below MPC_MANTHR_MIN + 0.01."""
    from tagland.config.pilot import pilot_config
    from tagland.control.pilot import Pilot

    over = {}
    if touchdown_thrust is not None:
        over["thrust"] = {"min_thrust": touchdown_thrust}
    if cfg.board:  # the board the camera looks for is the one whose other tags confirm a track of it (deck.board)
        from tagland.config import load_config_file

        over["deck"] = {"board": load_config_file(cfg.board)}
    return Pilot(pilot_config(cfg.controller, cfg.profile, over or None, source="fly"))


def fly(cfg: FlyConfig, pilot_factory: Callable | None = None, say: Callable[[str], None] | None = None) -> dict:
    """Run one flight; returns the summary. UserError for bad input (before arming), FlyError for a
    flight that had to stop; KeyboardInterrupt after leaving offboard on Ctrl-C."""
    with stop_signals.asyncio_sigint():  # the first Ctrl-C cancels the flight's task: it leaves offboard
        summary = asyncio.run(fly_async(cfg, pilot_factory, say))
    if summary.get("outcome") == Outcome.INTERRUPTED:  # left offboard cleanly; the CLI exits 130
        raise KeyboardInterrupt
    return summary


async def fly_async(cfg: FlyConfig, pilot_factory=None, say=None) -> dict:
    from tagland import __version__
    from tagland.companion.camera_source import CameraSource
    from tagland.companion.mavsdk_link import MavsdkLink, quiet_mavsdk_logs
    from tagland.companion.px4_setup import read_and_check, restore

    say = say or (lambda s: print(s, file=sys.stderr, flush=True))
    check_connect_url(cfg.connect)
    if cfg.target_hint is not None:
        from tagland.companion.target_hint import parse_hint_url

        parse_hint_url(cfg.target_hint)
    out = check_out_dir(cfg.out) if cfg.out is not None else None
    camera, board = _vision_setup(cfg)
    quiet_mavsdk_logs(lambda level, text: None)
    source = CameraSource.open(cfg.camera, timeout_s=cfg.camera_timeout_s)
    link = setup = hints = None
    tmp = None
    try:
        if cfg.target_hint is not None and not cfg.landing_target_only:
            from tagland.companion.target_hint import TargetHintSource

            hints = TargetHintSource(cfg.target_hint)  # cannot listen: one line, nothing armed
        first = source.latest()
        camera = _fit_camera(camera, cfg, first.image.shape[1], first.image.shape[0])
        link = await MavsdkLink.connect(cfg.connect, timeout_s=cfg.connect_timeout_s)
        say(f"tagland fly: autopilot on {cfg.connect}, camera {cfg.camera} ({camera.size[0]}x{camera.size[1]})")
        if cfg.landing_target_only:
            from tagland.companion.landing_target_loop import run_landing_target

            if out is not None:
                tmp = make_staging_dir(out)
            summary = await run_landing_target(cfg, link, source, camera, board, say)
        else:
            setup = await read_and_check(link.param, cfg.set_failsafe, say)  # UserError before anything is armed
            if hints is not None:
                await _hint_origin(link, hints, cfg, say)
            if out is not None:
                tmp = make_staging_dir(out)
            td = setup.touchdown_thrust()
            pilot = pilot_factory(cfg, td) if pilot_factory else _pilot_for(cfg, td)
            from tagland.companion.fly_loop import FlightLoop

            loop = FlightLoop(cfg, link, source, camera, board, pilot, tmp, say, setup, hints)
            try:
                summary = await loop.run()
            finally:
                loop.finish()
            not_restored = await restore(link.param, setup, link.connected)
            setup.changed.clear()
            summary["realtime"].update(px4_parameters=setup.values, px4_notes=setup.notes,
                                       px4_not_restored=not_restored)
            if not_restored:
                summary["outcome_reason"] = f"{summary['outcome_reason']}; " + "; ".join(not_restored)
        summary["version"] = __version__
        summary["realtime"]["config"] = cfg.model_dump()
        log = None if cfg.landing_target_only else loop.log
        if tmp is not None and log is not None and log.rows:
            from tagland.flight.figures import write_figures

            write_figures(log, tmp, summary)
        if tmp is not None:
            write_summary(tmp, summary)
            publish(tmp, out)
            tmp = None
        if summary["realtime"]["error"] and summary["outcome"] != Outcome.INTERRUPTED:
            raise FlyError(summary["outcome_reason"])
        return summary
    finally:
        if link is not None and setup is not None and setup.changed:  # stopped early: still put them back
            await restore(link.param, setup, link.connected)
        if link is not None:
            await link.close()
        if hints is not None:
            hints.close()
        source.close()
        if tmp is not None:  # the flight stopped: keep what was logged, under the requested name
            _salvage(tmp, out)
        elif out is not None:  # stopped before its staging directory had a name here (or published): none left
            discard_staged(out)


async def _hint_origin(link, hints, cfg: FlyConfig, say) -> None:
    """The vehicle's EKF origin (GPS_GLOBAL_ORIGIN) for the rover's reports; none: one line, nothing armed."""
    try:
        o = await asyncio.wait_for(link.telemetry.get_gps_global_origin(), 5.0)
        origin = (float(o.latitude_deg), float(o.longitude_deg), float(o.altitude_m))
    except Exception:  # noqa: BLE001 (TelemetryError, timeout)
        origin = None
    if origin is None or not all(map(math.isfinite, origin)):
        raise UserError(f"--target-hint {cfg.target_hint}: the vehicle gave no GPS_GLOBAL_ORIGIN (its EKF has no "
                        "global origin), so the rover's position cannot be put in its local frame")
    hints.set_origin(*origin)
    say(f"tagland fly: rover position hints on {cfg.target_hint}, EKF origin {origin[0]:.7f}, {origin[1]:.7f}, "
        f"{origin[2]:.1f} m")


def _salvage(tmp: Path, out: Path) -> None:
    try:
        publish(tmp, out)
    except OSError:
        pass



def elapsed(t0: float) -> float:
    return time.monotonic() - t0
