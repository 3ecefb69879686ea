"""`tagland bench sim [--seconds S] [--controller NAME] [--json]`: where a simulated second's CPU goes, per stage.

Flies the default scenario (`tagland sim`'s, seed 1; `--controller`: another pilot preset, as `tagland
sim --controller`) for up to S simulated seconds twice, without
and with the video, in this process on one OpenCV thread, and reports CPU ms per simulated second
for each stage (exclusive: a stage's calls into another stage count there):

- physics: the MuJoCo step and what the world does around it (rover, motors, rotor wrench, contacts);
  the steps run compiled several at a time (`SimWorld._run_compiled`) include the autopilot's rate loop;
- flight_controller: the autopilot's cascade (`FlightController.update`, and `holds` / `resume` around
  the compiled steps);
- render: the planar camera renderer;
- detect: the tracking AprilTag detector (with video also the overlay's detection of frames the pilot skips);
- observe: detections -> observation (board pose, deck estimate);
- pilot: `Pilot.step` and the setpoint handed to the autopilot;
- telemetry: the ground truth the telemetry rows and the outcome judge read, the rows, the judge;
- flight_log: flight.mcap (its messages each telemetry row, the JPEG of each frame it keeps, the file);
- setup: the MuJoCo model and world, the renderer (ground and board textures), the detectors;
- jit: numba making its compiled kernels callable (sim/kernels.py), once a process: its first call loads
  numba's own typing and lowering registries, then each kernel's machine code from the cache (or
  compiles it when the cache is cold: a new checkout). It falls in the first flight only;
- video: the Figure 4 overlay, the H.264 encoder (its own threads included: `helper_threads`);
- files: telemetry.csv and the figures, written once at the end;
- other: the rest (the runner's loop, the frame clock and camera poses, the world's effects, the
  autopilot state each 50 Hz history entry, and the imports `simulate` makes on its first flight).

It reports; it asserts nothing. Compare machines with `tagland bench vision`.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import typer

STAGES = {
    "tagland.sim.world:SimWorld._step": "physics",
    "tagland.sim.world:SimWorld._run_compiled": "physics",
    "tagland.sim.flight_controller:FlightController.holds": "flight_controller",
    "tagland.sim.flight_controller:FlightController.resume": "flight_controller",
    "tagland.sim.flight_controller:FlightController.update": "flight_controller",
    "tagland.sim.render:PlanarRenderer.render": "render",
    "tagland.vision.tracking:TrackingDetector.detect": "detect",
    "tagland.sim.flight_controller:FlightController.state": "flight_controller",
    "tagland.vision.observe:build_observation": "observe",
    "tagland.flight.core:FlightCore.step": "pilot",
    "tagland.control.pilot:Pilot.step": "pilot",
    "tagland.flight.autopilot:apply_setpoint": "pilot",
    "tagland.sim.world:SimWorld.truth": "telemetry",
    "tagland.flight.core:FlightCore.record": "telemetry",
    "tagland.sim.outcome:Judge.update": "telemetry",
    "tagland.flight.flight_log:FlightLog.record": "flight_log",
    "tagland.flight.flight_log:FlightLog.frame": "flight_log",
    "tagland.flight.flight_log:FlightLog.__init__": "flight_log",
    "tagland.flight.flight_log:FlightLog.close": "flight_log",
    "tagland.sim.world:SimWorld.__init__": "setup",
    "tagland.sim.world:SimWorld.build_renderer": "setup",
    "tagland.sim.runner:_make_detector": "setup",
    "tagland.vision.overlay:draw_overlay": "video",
    "tagland.sim.video:VideoWriter.write": "video",
    "tagland.sim.video:VideoWriter.close": "video",
    "tagland.flight.record:Telemetry.write_csv": "files",
    "tagland.flight.figures:write_figures": "files",
    "tagland.flight.summary:write_summary": "files",
    "numba.core.dispatcher:Dispatcher.compile": "jit",  # a kernel's first call: from the cache, or compiled
}
ORDER = ("physics", "flight_controller", "render", "detect", "observe", "pilot", "telemetry", "flight_log", "setup",
         "jit", "video", "files", "other")


def scenario(seconds: float, seed: int = 1, controller: str | None = None):
    """The default scenario at `seed`, up to `seconds`, flown by `controller` (None: the default pilot).
    An unknown preset is a one-line UserError, before anything flies."""
    from tagland.config.base import validate
    from tagland.config.pilot import pilot_config
    from tagland.config.scenario import ScenarioConfig

    data = {"seed": seed, "max_duration": seconds} | ({"controller": controller} if controller is not None else {})
    sc = validate(ScenarioConfig, data, "bench sim")
    pilot_config(sc.controller, sc.profile)
    return sc


def measure(seconds: float, video: bool, seed: int = 1, controller: str | None = None) -> dict:
    """One flight under a StageClock: CPU ms per simulated second per stage, and the totals."""
    from tagland.sim.runner import simulate
    from tagland.sim.stage_clock import StageClock

    sc = scenario(seconds, seed, controller)
    clock = StageClock()
    with tempfile.TemporaryDirectory(prefix="tagland-bench-sim-") as tmp, clock.patched(STAGES):
        summary = simulate(sc, Path(tmp) / "run", video=video)
    sim_s = max(summary["sim_time_s"], 1e-9)
    per = {stage: 0.0 for stage in ORDER}
    for stage, s in clock.seconds.items():
        per[stage] += s
    if video:
        per["video"] += clock.helper_threads_s
    per["other"] = max(0.0, clock.total_s - sum(per.values()))
    return {
        "video": video, "outcome": summary["outcome"], "sim_time_s": summary["sim_time_s"],
        "cpu_s": round(clock.total_s, 3), "cpu_ms_per_sim_s": round(clock.total_s * 1e3 / sim_s, 2),
        "stages_ms_per_sim_s": {k: round(v * 1e3 / sim_s, 2) for k, v in per.items()},
        "calls": dict(clock.calls), "helper_threads_s": round(clock.helper_threads_s, 3),
        "unmatched": clock.unmatched,  # STAGES entries this version of tagland does not have
    }


def sim(
    seconds: float = typer.Option(30.0, "--seconds", min=0.5, max=600.0,
                                  help="Simulated seconds to fly at most (the default run lands in ~28 s)."),
    seed: int = typer.Option(1, "--seed", min=0, help="Scenario seed."),
    controller: str | None = typer.Option(None, "--controller", metavar="NAME",
                                          help="Pilot preset: deck | tagland | paper | pursuit [default: deck]."),
    as_json: bool = typer.Option(False, "--json", help="Print the numbers as JSON."),
) -> None:
    """CPU ms per simulated second for each stage (physics, flight controller, render, detect,
    observe, pilot, telemetry, flight log, setup, jit, video, files, other), without and with the video."""
    import cv2

    from tagland import __version__

    sc = scenario(seconds, seed, controller)  # a bad preset stops here, in one line
    cv2.setNumThreads(1)
    runs = [measure(seconds, video=False, seed=seed, controller=controller),
            measure(seconds, video=True, seed=seed, controller=controller)]
    out = {"tagland": __version__, "seed": seed, "seconds": seconds, "controller": sc.controller, "opencv_threads": 1,
           "runs": runs}
    if as_json:
        typer.echo(json.dumps(out))
        return
    typer.echo(f"tagland bench sim: default scenario, pilot {sc.controller}, seed {seed}, up to {seconds:g} simulated s, "
               "CPU ms per simulated second (1 OpenCV thread)")
    typer.echo(f"  {'stage':<18} {'--no-video':>11} {'video':>11}")
    for stage in ORDER:
        a, b = (r["stages_ms_per_sim_s"][stage] for r in runs)
        typer.echo(f"  {stage:<18} {a:11.2f} {b:11.2f}")
    typer.echo(f"  {'total':<18} {runs[0]['cpu_ms_per_sim_s']:11.2f} {runs[1]['cpu_ms_per_sim_s']:11.2f}")
    if runs[0]["unmatched"]:
        typer.echo(f"  not timed (renamed or gone, counted in other): {', '.join(runs[0]['unmatched'])}")
    typer.echo(f"  flown: {runs[0]['sim_time_s']:g} s ({runs[0]['outcome']}), {runs[1]['sim_time_s']:g} s "
               f"({runs[1]['outcome']}); video: encoder threads {runs[1]['helper_threads_s']:.2f} s CPU")
