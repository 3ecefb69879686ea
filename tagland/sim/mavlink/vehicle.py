"""`tagland sim --mavlink URL`: the simulator in real time, served as a PX4 vehicle.

One thread, one loop: physics is advanced to the wall clock (sim time = wall time since start),
the MAVLink server handles what arrived and sends what is due, the onboard camera is rendered
at 30 Hz and published as an MJPEG stream (`--camera-url`), the truth is logged at 10 Hz.
The world's effects are the lockstep simulator's (`tagland.sim.world_effects`, the same code):
each frame is published when the vision link delivers it (`latency` + `latency_jitter`, in
order), a lost frame (`dropout`, `dropout_burst_s`) is not published, `camera_blackout` publishes
nothing and `camera_freeze` the last frame again; during a `link_loss` the served vehicle drops
the SET_ATTITUDE_TARGETs it receives (so PX4's offboard-loss failsafe acts); a `gps_glitch`
shifts the autopilot's estimate and the position the vehicle reports. `pilot_stall` has nothing
to act on here (the pilot runs in the companion).
Nothing of the pilot runs here: a companion (`tagland fly`) flies it over MAVLink.

The run ends when the vehicle has flown and is disarmed on the ground or the deck (outcome
`landed` / `missed`), when the body hits something hard (`crashed`), after the scenario's
`max_duration` (`timeout`), or on Ctrl-C / SIGTERM (`interrupted`). Outputs (`--out DIR`):
`summary.json` and `telemetry.csv`, written to a hidden temp dir and renamed into place.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from tagland.errors import UserError
from tagland.flight.flight_log import FlightLog
from tagland.flight.record import StepRecord, Telemetry
from tagland.flight.summary import FlightSummary, Outcome, write_summary
from tagland.types import AttitudeSetpoint, FlightMode, VehicleState
from tagland.output_dir import check_out_dir, discard_staged, make_staging_dir, publish
from tagland.sim.mavlink.link import parse_link_url

CAMERA_HZ = 30.0
LOG_HZ = 10.0
LOOP_SLEEP_S = 0.002
LINGER_S = 3.0  # keep serving after the verdict: the companion sees the disarm (1 Hz heartbeat), restores parameters
def kinematics_of(world) -> VehicleState:
    """The pose the served vehicle has: the truth (world NED), with its body rates, shifted by an
    active gps_glitch (the autopilot's position estimate jumps); the server puts it in PX4's local
    frame (from the EKF origin)."""
    tr = world.truth()
    glitch = getattr(world.autopilot, "position_glitch_ned", None)
    n, e, d = (tr.pos_ned + (glitch if glitch is not None else 0.0)).tolist()
    r, p, y = tr.euler
    return VehicleState(roll=r, pitch=p, yaw=y, velocity_ned=tuple(float(v) for v in tr.vel_ned), position_ned=(n, e, d),
                        body_rates_frd=tuple(float(v) for v in tr.omega_frd))


def serve(
    scenario,
    mavlink_url: str,
    gcs_url: str | None = None,
    camera_url: str | None = None,
    out_dir: str | Path | None = None,
    progress: Callable[[str], None] | None = None,
    world_factory: Callable | None = None,
    px4_params: dict[str, float] | None = None,
    arm_refusal: str | None = None,
    ekf_origin_offset_ned: tuple[float, float, float] = (0.0, 0.0, 0.0),
    rover_gnss_url: str | None = None,
) -> dict:
    """Run the scenario in real time as a MAVLink vehicle until it ends; return the summary.

    Every URL and the output directory are checked before the world is built (bad input ->
    UserError, nothing written).
    """
    from tagland import __version__
    from tagland.sim.mavlink.camera_stream import CameraStreamServer
    from tagland.sim.mavlink.rover_gnss import RoverGnssSender, parse_rover_gnss_url
    from tagland.sim.mavlink.server import MavlinkServer
    from tagland.sim.outcome import Judge, Verdict
    from tagland.sim.world_effects import WorldEffects

    link = parse_link_url(mavlink_url, "--mavlink")
    gcs = parse_link_url(gcs_url, "--gcs") if gcs_url else None
    rover_url = parse_rover_gnss_url(rover_gnss_url) if rover_gnss_url is not None else None
    if rover_url is not None:
        if scenario.target_hint is None:  # the reports need an error model: the documented defaults
            from tagland.config.target_hint import TargetHintConfig

            scenario = scenario.model_copy(update={"target_hint": TargetHintConfig()})
    out = check_out_dir(out_dir) if out_dir is not None else None
    say = progress or (lambda s: print(s, file=sys.stderr, flush=True))

    if world_factory is None:
        from tagland.sim.world import SimWorld as world_factory  # noqa: N813
    world = world_factory(scenario)
    ap = world.autopilot
    if hasattr(ap, "px4"):  # the simulator's flight controller (a test's world may have another)
        for name, value in (px4_params or {}).items():  # checked by parse_px4_params
            ap.px4.set(name, value)
        ap.arm_refusal = arm_refusal
    server = MavlinkServer(ap, lambda: kinematics_of(world), link, gcs, ekf_origin_offset_ned=ekf_origin_offset_ned)
    camera = rover = tmp = None
    rng = np.random.default_rng(scenario.seed)
    try:
        camera = CameraStreamServer(camera_url) if camera_url else None
        rover = RoverGnssSender(rover_url, server.frame) if rover_url else None
        if out is not None:  # every input checked: now a hidden temp dir next to the output
            tmp = make_staging_dir(out)
        say(
            f"tagland sim: serving a PX4 vehicle on {link}" + (f", GCS on {gcs}" if gcs else "")
            + (f", camera at {camera.url}" if camera else "") + (f", rover GNSS to {rover.url}" if rover else "")
            + "; waiting for a companion (Ctrl-C to stop)"
        )
        if camera is not None:
            world.render_camera(rng)  # builds the renderer (ground texture: ~1 s) before the clock starts
        flight_log = FlightLog.for_sim_world(world, tmp / "flight.mcap") if tmp is not None else None
        telem = Telemetry(also=[flight_log] if flight_log is not None else ())
    except BaseException:  # a bad URL, or a stop before the clock started: nothing left open, nothing written
        for part in (server, camera, rover):
            if part is not None:
                part.close()
        if out is not None:
            discard_staged(out)
        raise
    judge = Judge()
    verdict, ended_at, offboard_t = None, None, None
    t_wall0 = time.monotonic()
    next_frame, next_log, frame_k = 0.0, 0.0, 0
    effects = WorldEffects(scenario, 1.0 / CAMERA_HZ, world.path.state if rover is not None else None)
    images: dict[int, np.ndarray] = {}  # rendered frames the vision link may still deliver
    max_gap, last_wall, stalls = 0.0, t_wall0, []
    try:
        while True:
            wall_now = time.monotonic()
            if wall_now - last_wall > 0.2 and len(stalls) < 20:  # this process was starved: say when
                stalls.append((round(world.time, 2), round(wall_now - last_wall, 3)))
            max_gap, last_wall = max(max_gap, wall_now - last_wall), wall_now
            world.advance(wall_now - t_wall0)
            t = world.time
            if camera is not None and t >= next_frame:  # capture first: with no latency it is served at once
                f = effects.on_capture(frame_k, t)
                if f.arrives and f.content == frame_k:  # a frozen or blacked-out camera renders nothing new
                    images[frame_k] = world.render_camera(rng)
                    if flight_log is not None:
                        flight_log.frame(t, images[frame_k])  # stamped with its capture time
                frame_k += 1
                next_frame = max(next_frame + 1.0 / CAMERA_HZ, t)
            arrived = effects.step(t, ap)  # faults on / off (the glitch moves the estimate), frames delivered
            if camera is not None:
                _publish(camera, arrived, images)
                _prune(images, effects.oldest_content_needed())
            server.drop_setpoints = not effects.setpoints_reach_autopilot
            server.step(t)
            if rover is not None:
                rover.step(t, effects.target_hint(t))
            vs = ap.state()
            tr = world.truth()
            if vs.mode is FlightMode.OFFBOARD and offboard_t is None:
                offboard_t = t
            had_touchdown = judge.touchdown is not None
            if verdict is None:
                verdict = judge.update(tr, vs.armed, None, False)
                if verdict is not None:
                    ended_at = t
                    say(f"tagland sim: {verdict.outcome} ({verdict.reason}) at t={t:.1f} s")
            if judge.touchdown is not None and not had_touchdown:
                td = judge.touchdown
                say(f"tagland sim: touchdown at t={td['t']:.1f} s on the {'deck' if td['on_deck'] else 'ground'}, "
                    f"offset {td['offset']:.2f} m from the board centre")
            if t >= next_log:
                telem.record(StepRecord(t, vs, _received_target(ap), truth=tr, world=effects.row()))
                next_log += 1.0 / LOG_HZ
            if ended_at is not None and t - ended_at > LINGER_S:  # let the companion see the end
                break
            if t >= scenario.max_duration:
                verdict = verdict or judge.at_time_limit(None, False)
                break
            time.sleep(LOOP_SLEEP_S)
    except KeyboardInterrupt:  # Ctrl-C, or SIGTERM / SIGHUP through tagland.stop_signals: outputs still written
        verdict = verdict or Verdict(Outcome.INTERRUPTED, "stopped by Ctrl-C / SIGTERM")
    except BaseException:
        if out is not None:  # a failure of ours: leave nothing half-written
            discard_staged(out)
        raise
    finally:
        server.close()
        if camera is not None:
            camera.close()
        if rover is not None:
            rover.close()
        if flight_log is not None:
            flight_log.close()
    try:
        wall = time.monotonic() - t_wall0
        td = judge.touchdown
        judge.verdict = judge.verdict or verdict  # an interruption is the verdict
        summary = FlightSummary(
            **judge.summary_fields(world.time),
            first_detection_s=None,  # the pilot (and its camera) run in the companion
            time_to_land_s=None,
            sim_time_s=round(world.time, 3),
            seed=scenario.seed,
            scenario=scenario.model_dump(),
            autopilot_events=[{"t": round(t, 3), "event": e} for t, e in getattr(ap, "events", [])],
            version=__version__,
            **effects.summary(),
            wall_time_s=round(wall, 3),
            real_time_factor=round(world.time / wall, 2) if wall > 0 else None,
            realtime={
                "offboard_to_touchdown_s": round(td["t"] - offboard_t, 3) if td and offboard_t is not None else None,
                "max_loop_gap_s": round(max_gap, 4),  # longest wall time between two turns of the real-time loop
                "loop_stalls": stalls,  # (sim time, gap s) of turns more than 0.2 s apart
                "failsafes": [{"t": f.t, "reason": f.reason, "action": f.action.value} for f in server.failsafes],
                "setpoints_received": server.attitude_targets,
                "setpoints_dropped": server.setpoints_dropped,  # received during a link_loss fault
                **server.input_report(),
                "px4_parameters": {n: v for n, (v, _) in server.param_table().items()},  # as the run left them
                "mavlink_url": str(link),
                "gcs_url": str(gcs) if gcs else None,
                "camera_url": camera.url if camera else None,
                "rover_gnss_url": str(rover.url) if rover else None,
                "rover_gnss_sent": rover.sent if rover else 0,
            },
        ).to_dict()
        if tmp is not None:
            telem.write_csv(tmp / "telemetry.csv")
            write_summary(tmp, summary)
            publish(tmp, out)
    finally:
        if out is not None:
            discard_staged(out)  # nothing once published; a second stop while writing leaves nothing either
    return summary


def parse_px4_params(items: list[str]) -> dict[str, float]:
    """`--px4-param NAME=VALUE` (repeatable) -> {NAME: VALUE}; one-line UserError for a bad one."""
    from tagland.sim.px4_params import PX4Params

    out: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            out[name.strip()] = float(value)
            PX4Params({name.strip(): float(value)})
        except ValueError:
            known = ", ".join(PX4Params().names())
            raise UserError(f"--px4-param {item!r}: not NAME=VALUE with a known name and a finite value "
                            f"(known: {known})") from None
        if not sep:
            raise UserError(f"--px4-param {item!r}: not NAME=VALUE")
    return out


def parse_ekf_origin(text: str | None) -> tuple[float, float, float]:
    """`--ekf-origin N,E,D` (metres, each within 10 km) -> the offset; one-line UserError otherwise."""
    if text is None:
        return (0.0, 0.0, 0.0)
    try:
        vals = tuple(float(v) for v in text.split(","))
    except ValueError:
        vals = ()
    if len(vals) != 3 or not all(abs(v) <= 10_000.0 for v in vals):  # NaN fails the bound too
        raise UserError(f"--ekf-origin {text!r}: expected N,E,D in metres (three finite numbers within 10 km)")
    return vals


def _publish(camera, arrived, images: dict) -> None:
    """Serve the frames the vision link delivered, in order; a lost frame is not served."""
    for f in arrived:
        if not f.lost and f.content in images:
            camera.publish(images[f.content])


def _prune(images: dict, oldest: int | None) -> None:
    for k in [k for k in images if oldest is None or k < oldest]:
        del images[k]


def _received_target(ap) -> AttitudeSetpoint | None:
    """The attitude target the vehicle last received over MAVLink (its telemetry's setpoint)."""
    tgt = getattr(ap, "_target", None)
    return AttitudeSetpoint(*tgt) if tgt is not None else None
