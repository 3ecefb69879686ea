"""`tagland sim`: fly the paper's scenario (or yours) in the embedded simulator.

    tagland sim                                  # the paper's scenario, outputs in runs/<timestamp>
    tagland sim --rover-speed 2 --seed 3 --no-video --out runs/fast
    tagland sim --scenario my.toml --controller paper
    tagland sim --scenario ship                  # a shipped preset: realistic, ship, highway, city, faults
    tagland sim --mavlink udp://127.0.0.1:14540  # real time, as a PX4 vehicle for `tagland fly`

Flags override the keys of --scenario FILE.toml (the same keys as the flags, snake_case).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Optional

import typer


DEFAULT_GCS_URL = "udp://127.0.0.1:14550"  # where PX4 SITL sends its GCS link (QGroundControl listens there)


def register(app: typer.Typer) -> None:
    app.command("sim")(sim)


def load_scenario(scenario_file: Optional[Path], flags: dict[str, Any]):
    """File keys, then flags on top, validated together (unknown keys / bad values -> UserError)."""
    from tagland.config import validate
    from tagland.config.scenario import ScenarioConfig
    from tagland.config.scenario_presets import scenario_source

    data, label = scenario_source(scenario_file) if scenario_file else ({}, "flags")
    if scenario_file:
        validate(ScenarioConfig, data, label)  # errors in the file name the file
    data.update({k: v for k, v in flags.items() if v is not None})
    return validate(ScenarioConfig, data, "flags" if not scenario_file else f"{label} + flags")


def sim(
    rover_path: Optional[str] = typer.Option(None, "--rover-path", help="circle | line | figure8 | random | waypoints [default: circle]."),
    rover_speed: Optional[str] = typer.Option(None, "--rover-speed", metavar="M_S", help="Rover speed, m/s [default: 1]."),
    rover_radius: Optional[str] = typer.Option(None, "--rover-radius", metavar="M", help="Path radius, m [default: 5]."),
    start_altitude: Optional[str] = typer.Option(None, "--start-altitude", metavar="M", help="Take-off / search altitude, m [default: 8]."),
    wind: Optional[str] = typer.Option(None, "--wind", metavar="M_S", help="Steady wind, m/s [default: 0]."),
    seed: Optional[str] = typer.Option(None, "--seed", metavar="N", help="Seed of every random thing [default: 0]."),
    profile: Optional[str] = typer.Option(None, "--profile", help="Matrix law: linear | table [default: linear]."),
    controller: Optional[str] = typer.Option(None, "--controller", metavar="NAME", help="Pilot preset: deck | tagland | paper | pursuit [default: deck]."),
    max_duration: Optional[str] = typer.Option(None, "--max-duration", metavar="S", help="Simulated-time limit, s [default: 150]."),
    no_video: bool = typer.Option(False, "--no-video", help="Skip onboard.mp4 (faster)."),
    out: Optional[Path] = typer.Option(None, "--out", metavar="DIR", help="Output directory [default: runs/<timestamp>]."),
    scenario: Optional[Path] = typer.Option(None, "--scenario", metavar="FILE.toml|NAME", help="Scenario file with the same keys, or a preset: realistic, ship, highway, city, faults."),
    mavlink: Optional[str] = typer.Option(None, "--mavlink", metavar="URL", help="Serve the simulator in real time as a PX4 MAVLink vehicle at URL."),
    gcs: Optional[str] = typer.Option(None, "--gcs", metavar="URL", help="With --mavlink: the ground-station link, or none [default: udp://127.0.0.1:14550, as PX4 SITL]."),
    foxglove: bool = typer.Option(False, "--foxglove", help="Also serve the flight live to Foxglove (ws://127.0.0.1:8765)."),
    camera_url: Optional[str] = typer.Option(None, "--camera-url", metavar="URL", help="With --mavlink: stream the onboard camera at URL (MJPEG over HTTP)."),
    px4_param: Optional[list[str]] = typer.Option(None, "--px4-param", metavar="NAME=VALUE", help="With --mavlink: set a PX4 parameter of the vehicle (repeatable; PX4's defaults otherwise)."),
    refuse_arming: Optional[str] = typer.Option(None, "--refuse-arming", metavar="TEXT", help="With --mavlink: refuse arming as a failed PX4 preflight check, with TEXT as its STATUSTEXT."),
    rover_gnss: Optional[str] = typer.Option(None, "--rover-gnss", metavar="URL", help="With --mavlink: send the rover's GNSS reports (the scenario's target_hint, its defaults if unset) as GLOBAL_POSITION_INT to URL, for `tagland fly --target-hint`."),
    ekf_origin: Optional[str] = typer.Option(None, "--ekf-origin", metavar="N,E,D", help="With --mavlink: where the vehicle's EKF initialised (the origin of LOCAL_POSITION_NED), metres NED from where it stands at the start [default: 0,0,0]."),
) -> int:
    """Fly the paper's scenario end to end: take off, find the board on the moving rover, land on it.

    Writes summary.json, telemetry.csv, fig9_plan.png, fig10_height.png, fig11_attitude.png and
    onboard.mp4 into --out.
    """
    from tagland.errors import UserError

    flags = {
        "rover_path": rover_path, "rover_speed": rover_speed, "rover_radius": rover_radius,
        "start_altitude": start_altitude, "wind": wind, "seed": seed, "profile": profile,
        "controller": controller, "max_duration": max_duration,
    }
    sc = load_scenario(scenario, flags)
    from tagland.config.pilot import pilot_config

    pilot_config(sc.controller, sc.profile)  # unknown preset -> one line, before anything runs
    if (gcs or camera_url or px4_param or refuse_arming or ekf_origin or rover_gnss) and not mavlink:
        raise UserError("--gcs/--camera-url/--px4-param/--refuse-arming/--ekf-origin/--rover-gnss: only with --mavlink URL")
    if mavlink:
        from tagland.sim.mavlink.vehicle import parse_ekf_origin, parse_px4_params, serve

        gcs = DEFAULT_GCS_URL if gcs is None else (None if gcs.strip().lower() == "none" else gcs)
        summary = serve(sc, mavlink_url=mavlink, gcs_url=gcs, camera_url=camera_url, out_dir=out,
                        px4_params=parse_px4_params(px4_param or []), arm_refusal=refuse_arming,
                        ekf_origin_offset_ned=parse_ekf_origin(ekf_origin), rover_gnss_url=rover_gnss)
        typer.echo(f"tagland sim --mavlink: {summary.get('outcome', 'done')}", err=True)
        return 0

    from tagland.output_dir import check_out_dir

    if out is None:
        out = Path("runs") / time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    check_out_dir(out)
    try:
        summary = _run_with_progress(sc, out, not no_video, foxglove)
    except OSError as exc:  # a full disk: the staged outputs are already removed
        raise UserError(f"--out {out}: cannot write the outputs ({exc.strerror or exc})") from None
    typer.echo(result_paragraph(summary, out))
    return 0


def _run_with_progress(sc, out: Path, video: bool, foxglove: bool = False) -> dict:
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from tagland.sim.runner import simulate

    with Progress(
        TextColumn("[bold]tagland sim[/bold]"), BarColumn(), TextColumn("{task.fields[simt]:>6.1f} / {task.total:.0f} s sim"),
        TimeElapsedColumn(), transient=True, console=Console(stderr=True),
    ) as bar:
        task = bar.add_task("sim", total=sc.max_duration, simt=0.0)

        def progress(fraction: float) -> None:
            bar.update(task, completed=fraction * sc.max_duration, simt=fraction * sc.max_duration)

        return simulate(sc, out, video=video, progress=progress, foxglove=foxglove)


def result_paragraph(s: dict, out: Path) -> str:
    sc = s["scenario"]
    pilot = s["pilot"]
    matrix = pilot["law"] != "deck" and not pilot["pursuit"]["enabled"]  # only the matrix law reads the profile
    profile = f" ({sc['profile']} profile)" if matrix else ""
    head = (f"{s['outcome'].upper()}: the {pilot['name']} pilot{profile} "
            f"{'landed on the deck' if s['landed_on_deck'] else 'did not land on the deck'} "
            f"of a rover driving a {sc['rover_path']} (radius {sc['rover_radius']:g} m) at {sc['rover_speed']:g} m/s")
    parts = [head + f" ({s['outcome_reason']})."]
    if s["touchdown_offset_m"] is not None:
        parts.append(f"Touchdown {s['touchdown_offset_m']:.2f} m from the board centre"
                     + (f", {s['time_to_land_s']:.1f} s after the tag was first seen at {s['first_detection_s']:.1f} s" if s["time_to_land_s"] is not None else "")
                     + ".")
    elif s["first_detection_s"] is not None:
        parts.append(f"The tag was first seen at {s['first_detection_s']:.1f} s.")
    parts.append(f"Max tilt {s['max_tilt_deg']:.1f} deg; {s['sim_time_s']:.1f} s simulated in {s['wall_time_s']:.1f} s "
                 f"({s['real_time_factor']:.1f}x real time), seed {s['seed']}.")
    parts.append(f"Outputs in {out}/: summary.json, telemetry.csv, flight.mcap, fig9_plan.png, fig10_height.png, fig11_attitude.png"
                 + (", onboard.mp4" if "onboard.mp4" in s.get("files", []) else "") + ".")
    return " ".join(parts)
