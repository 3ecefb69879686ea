"""Lockstep runner: one flight of a scenario, far faster than real time, deterministic for a seed.

    simulate(scenario, out_dir=None, *, video=True, progress=None) -> summary dict

Built on `tagland.sim.world.SimWorld` (the same simulator `tagland sim --mavlink` serves):
- physics at `PHYSICS_HZ` (250 Hz, PX4's Gazebo Classic step): rover, autopilot cascade, motors,
  rigid body, contacts;
- camera frames at 30 Hz: the gimbal camera's pose is captured at each frame time;
- the pilot at 10 Hz (every 0.1 s, the paper's loop): it processes the newest frame the vision
  link has delivered (rendered, detected by the tracking detector, turned into an Observation;
  the same frame again gives the same detections), steps the real Pilot, and the setpoint goes
  to the autopilot with `apply_setpoint`. Frames between pilot steps are rendered only for the
  video; a separate overlay detector annotates them, so the flight is identical with and without video.
- the world's effects (`tagland.sim.world_effects`): each frame arrives after `latency` +
  `latency_jitter` (in order) and `Observation.capture_time` is that arrival stamp, as a camera
  driver gives it (the true capture time and the latency go to telemetry only); `dropout` /
  `dropout_burst_s` lose a frame's detections; faults freeze or black out the camera, cut the
  setpoints' link (the autopilot's offboard-loss failsafe acts), shift the autopilot's position
  estimate, or stall the pilot (the last setpoint keeps being sent, as MAVSDK does).
As in the paper's Figure 8, detection starts once the climb is over (the pilot has left take-off);
`first_detection_s` is the stamp of the first frame with the board, `time_to_land_s`
runs from there to touchdown.
Randomness (image noise, dropouts, gusts, estimator bias, which of 16 ground textures) comes
from the seed.

With `out_dir`, everything is written into a temporary directory beside it and renamed into
place at the end: summary.json, telemetry.csv, fig9_plan.png, fig10_height.png,
fig11_attitude.png, onboard.mp4 (if video).
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Callable

import numpy as np

from tagland import __version__, stop_signals
from tagland.flight.core import FlightCore
from tagland.flight.flight_log import FlightLog
from tagland.flight.touchdown_guard import GuardLimits, TouchdownGuard
from tagland.flight.record import Telemetry
from tagland.flight.summary import FlightSummary, latency_of, transitions_of, write_summary
from tagland.output_dir import check_out_dir, discard_staged, make_staging_dir, publish
from tagland.sim.gimbal_camera import FRAME_RATE_HZ
from tagland.sim.outcome import Judge
from tagland.sim.world import SimWorld
from tagland.sim.world_effects import WorldEffects
from tagland.types import PilotState

# PX4 SITL's Gazebo Classic worlds step at <max_step_size>0.004</max_step_size>, 250 Hz
# (PX4/PX4-SITL_gazebo-classic worlds/empty.world), and its rate loop runs on every step's IMU sample.
PHYSICS_HZ = 250.0
PILOT_PERIOD_S = 0.1
TELEMETRY_HZ = 50.0
JUDGE_HZ = 50.0  # outcome checks while nothing touches (every contact step is judged)
HISTORY_HZ = 50.0  # autopilot states the core keeps for the pilot to place late frames (Observation.vehicle_history)


def _make_detector(board, acquire_every: int = 1):
    from tagland.vision.tracking import TrackingDetector

    return TrackingDetector(board, acquire_every=acquire_every).detect


class _Frames:
    """30 Hz frame clock: poses captured at frame times, rendered on demand (once each).

    whole=False (a batch trial: no flight log, no video): the detector's frames are rendered only as
    far as its region search reads them (a top-left part, the whole frame's bytes; see render.py)."""

    def __init__(self, world: SimWorld, seed: int, keep: int = 64, whole: bool = True):
        self.world, self.seed, self.keep, self.whole = world, seed, keep, whole
        self.period = 1.0 / FRAME_RATE_HZ
        self.next_index = 0
        self.poses: dict[int, tuple] = {}
        self.images: dict[int, np.ndarray] = {}
        self.parts: dict[int, np.ndarray] = {}  # top-left parts of frames not rendered whole
        self.in_use: int | None = None  # the frame the pilot sees (kept however old: a frozen camera repeats it)

    def capture_due(self, t: float, still_needed: Callable[[], int | None] = lambda: None) -> int | None:
        """Capture frame k if due; forget poses older than `keep` frames, except the one in use and
        any from `still_needed()` on (the oldest content the vision link may still deliver: a camera
        frozen since before the pilot's first look repeats a frame nobody has used yet; asked only
        when a frame is captured)."""
        if self.is_due(t):
            k, still_needed = self.next_index, still_needed()
            self.poses[k] = (t, *self.world.camera_pose(), self.world.deck_pose())
            self.next_index += 1
            keep_from = k - self.keep if still_needed is None else min(k - self.keep, still_needed)
            for old in [i for i in self.poses if i < keep_from and i != self.in_use]:
                self.poses.pop(old, None)
                self.images.pop(old, None)
                self.parts.pop(old, None)
            return k
        return None

    def is_due(self, t: float) -> bool:
        """Whether the next frame is captured at (or before) t."""
        return t + 1e-9 >= self.next_index * self.period

    def image(self, k: int) -> np.ndarray:
        if k not in self.images:
            self.images[k] = self._render(k)
        return self.images[k]

    def for_detector(self, k: int):
        """Frame k as the tracking detector takes it: the image, or a `_FrameOnDemand` (whole=False)."""
        return self.image(k) if self.whole or k in self.images else _FrameOnDemand(self, k)

    def top_left(self, k: int, x1: int, y1: int) -> np.ndarray:
        img = self.images.get(k, self.parts.get(k))
        if img is None or img.shape[0] < y1 or img.shape[1] < x1:
            img = self.parts[k] = self._render(k, (x1, y1))
        return img

    def _render(self, k: int, extent: tuple[int, int] | None = None) -> np.ndarray:
        _, pos, R, deck = self.poses[k]
        rng = np.random.default_rng([self.seed, 1, k])  # same noise whether or not a video is made
        return self.world.render_at(pos, R, deck, rng=rng, extent=extent)


class _FrameOnDemand:
    """`tagland.vision.tracking.FrameOnDemand` of one captured frame."""

    def __init__(self, frames: _Frames, k: int):
        self.frames, self.k = frames, k
        self.shape = (frames.world.camera.height, frames.world.camera.width)

    def top_left(self, x1: int, y1: int) -> np.ndarray:
        return self.frames.top_left(self.k, x1, y1)

    def full(self) -> np.ndarray:
        return self.frames.image(self.k)


def simulate(scenario, out_dir: Path | None = None, *, video: bool = True,
             progress: Callable[[float], None] | None = None, foxglove: bool = False) -> dict:
    from tagland.config.pilot import pilot_config
    from tagland.control.pilot import Pilot
    from tagland.flight.autopilot import apply_setpoint
    from tagland.vision.observe import build_observation

    wall0, cpu0 = time.perf_counter(), time.process_time()
    sc = scenario
    pcfg = pilot_config(sc.controller, sc.profile, {"mission": {"takeoff_altitude_m": sc.start_altitude}}, "scenario")
    out_dir = Path(out_dir) if out_dir is not None else None
    tmp = None
    try:
        tmp = make_staging_dir(check_out_dir(out_dir)) if out_dir is not None else None
        summary, telem = _fly(sc, pcfg, Pilot, apply_setpoint, build_observation, tmp if video else None,
                              progress, keep_telemetry=tmp is not None,
                              mcap_path=tmp / "flight.mcap" if tmp is not None else None, live=foxglove)
        summary["wall_time_s"] = round(time.perf_counter() - wall0, 3)
        summary["real_time_factor"] = round(summary["sim_time_s"] / max(summary["wall_time_s"], 1e-9), 2)
        summary["cpu_time_s"] = round(time.process_time() - cpu0, 3)  # this process's CPU, all threads
        if tmp is not None:
            from tagland.flight.figures import write_figures

            telem.write_csv(tmp / "telemetry.csv")
            write_figures(telem, tmp, summary)
            write_summary(tmp, summary)
            stop_signals.check()  # a stop dropped anywhere in the run: nothing is published
            publish(tmp, out_dir)
        return summary
    finally:
        if out_dir is not None:
            discard_staged(out_dir)  # a failed or stopped run's staging directory; none once published


def _fly(sc, pcfg, Pilot, apply_setpoint, build_observation, video_dir: Path | None, progress,
         keep_telemetry: bool = True, mcap_path: Path | None = None, live: bool = False):
    world = SimWorld(sc, physics_hz=PHYSICS_HZ)
    world.build_renderer()  # camera, board
    pilot = Pilot(pcfg)
    detect = _make_detector(world.board)
    frames = _Frames(world, sc.seed, whole=video_dir is not None or mcap_path is not None or live)
    log = FlightLog.for_sim_world(world, mcap_path, live) if mcap_path is not None or live else None
    # nothing writes a batch trial's rows: none are built
    telem = Telemetry(also=[log] if log is not None else ()) if keep_telemetry or log is not None else None
    try:
        return _run(sc, pcfg, world, pilot, detect, frames, telem, log, apply_setpoint, build_observation,
                    video_dir, progress)
    finally:
        if log is not None:
            log.close()


def _run(sc, pcfg, world, pilot, detect, frames, telem, log, apply_setpoint, build_observation, video_dir, progress):
    fc = world.autopilot
    camera, board = world.camera, world.board
    judge = Judge()
    effects = WorldEffects(sc, 1.0 / FRAME_RATE_HZ, world.path.state)
    used = {"k": None, "dets": []}  # the newest delivered frame already detected, and its detections
    writer = overlay = None
    if video_dir is not None:
        from tagland.sim.video import VideoWriter

        writer = VideoWriter(video_dir / "onboard.mp4", camera.width, camera.height, FRAME_RATE_HZ)
        overlay = _Overlay(board, camera)

    dt = world.dt
    pilot_every = round(PILOT_PERIOD_S / dt)
    telem_every = round(1.0 / (TELEMETRY_HZ * dt))
    prog_every = round(0.5 / dt)
    judge_every = round(1.0 / (JUDGE_HZ * dt))
    n_max = math.ceil(sc.max_duration / dt)
    limits = GuardLimits.from_px4(lambda name, default: fc.px4[name] if name in fc.px4 else default)
    core = FlightCore(pilot, telem, record_each_step=False, guard=TouchdownGuard(limits))
    pilot_dets: dict[int, list] = {}
    history_every = round(1.0 / (HISTORY_HZ * dt))
    not_yet = (PilotState.INIT, PilotState.TAKEOFF)  # Figure 8: detect once at altitude
    fresh: list = []  # the frame the pilot's last step detected for the first time (the log's image)

    def observe(vehicle, history):
        lf = effects.latest
        dets, cap = [], None
        if lf is not None and core.status.state not in not_yet:
            cap = lf.stamp  # the driver's stamp, not the true capture time
            if lf.k != used["k"]:
                frames.in_use = lf.content
                used["k"], used["dets"] = lf.k, [] if lf.lost else detect(frames.for_detector(lf.content), cap)
                pilot_dets[lf.k] = used["dets"]
                if not lf.lost:
                    fresh[:] = [lf]
            dets = used["dets"]
        obs = build_observation(dets, vehicle, cap, camera, board, vehicle_history=history)
        hint = effects.target_hint(world.time)
        return obs if hint is None else dataclasses.replace(obs, target_hint=hint)

    def apply(sp):
        if effects.setpoints_reach_autopilot:  # a link_loss: nothing reaches the autopilot
            apply_setpoint(fc, sp, world.time)
            if core.disarm_request is not None:  # the touchdown guard's (flight/core.py)
                fc.disarm(force=core.disarm_request.kind == "force_disarm")

    every = [history_every, pilot_every, telem_every, judge_every] + ([prog_every] if progress is not None else [])

    def next_step_due(n: int) -> int:
        """The next step after n at which this loop has something to do; the steps before it only step the
        physics. Without faults, `effects.step` only delivers the vision link's arrivals, which are read
        at the steps this loop acts on: they are delivered there (up to the step before, then the step's own)."""
        if world.in_contact or effects.faults:
            return n + 1
        m = min(min(n_max, (n // e + 1) * e) for e in every)
        return next((j for j in range(n + 1, m) if frames.is_due(j * dt)), m)

    verdict, n = None, 0
    while True:
        t = world.time
        k = frames.capture_due(t, effects.oldest_content_needed)
        if k is not None:
            effects.on_capture(k, t)
        effects.step(t, fc)
        if n % history_every == 0:
            core.remember(fc.state())
        if n % pilot_every == 0:
            stop_signals.check()  # a stop the numba compiler's callback dropped
            fresh.clear()
            if effects.pilot_runs:
                core.step(t, fc.state(), observe, apply)
            elif core.setpoint is not None:
                apply(core.setpoint)  # a stalled pilot: the last setpoint keeps being sent (MAVSDK does)
            if log is not None and writer is None and fresh:  # no video: the log gets the pilot's new frames
                lf = fresh[0]
                log.frame(frames.poses[lf.k][0], frames.image(lf.content), pilot_dets[lf.k], core.status.cell)
        status = core.status
        if writer is not None and k is not None:
            dets = pilot_dets.get(k)
            if dets is None:
                dets = overlay.detect(frames.image(k), k / FRAME_RATE_HZ)
            writer.write(overlay.frame(frames.image(k), dets, k / FRAME_RATE_HZ, status, fc))
            if log is not None:
                log.frame(k / FRAME_RATE_HZ, frames.image(k), dets, status.cell)
        if n % telem_every == 0 or world.in_contact or n % judge_every == 0:
            tr = world.truth()  # judged every contact step (touchdown is exact) and at JUDGE_HZ
            if telem is not None and n % telem_every == 0:
                core.record(tr.t, fc.state(), tr, effects.row())
            verdict = judge.update(tr, fc.armed, status.state, core.first_detection_s is not None)
            if verdict is not None:
                if telem is not None:
                    core.record(tr.t, fc.state(), tr, effects.row())
                break
        if progress is not None and n % prog_every == 0:
            progress(min(1.0, t / sc.max_duration))
        if n >= n_max:
            break
        ran = world.step_physics(next_step_due(n) - n, until_contact=True)
        n += ran
        if ran > 1:  # the arrivals by the step before, as the frame capture of this step sees them
            effects.step((n - 1) * dt, fc)
    if verdict is None:
        verdict = judge.at_time_limit(core.status.state, core.first_detection_s is not None)
    if writer is not None:
        writer.close()
    if progress is not None:
        progress(1.0)
    summary = _summary(sc, pcfg, world, judge, core, pilot, fc, effects)
    return summary, telem


def _summary(sc, pcfg, world, judge, core, pilot, fc, effects) -> dict:
    first_detection = core.first_detection_s
    td_t = judge.touchdown["t"] if judge.touchdown else None
    return FlightSummary(
        **judge.summary_fields(world.time),
        first_detection_s=round(first_detection, 3) if first_detection is not None else None,
        time_to_land_s=round(td_t - first_detection, 3) if td_t is not None and first_detection is not None else None,
        sim_time_s=round(world.time, 3),
        seed=sc.seed,
        scenario=sc.model_dump(),
        pilot=pcfg.model_dump(),
        pilot_transitions=transitions_of(pilot.status),
        latency_estimate_s=latency_of(pilot.status),
        touchdown_guard=core.guard_actions(),
        autopilot_events=[{"t": t, "event": e} for t, e in fc.events],
        physics_hz=PHYSICS_HZ,
        camera_hz=FRAME_RATE_HZ,
        pilot_hz=1.0 / PILOT_PERIOD_S,
        version=__version__,
        realtime=None,  # the lockstep simulator has no real-time loop
        **effects.summary(),
        decoys=[{"id": d.tag_id, "size_m": d.size_m, "north": round(d.north, 3), "east": round(d.east, 3)}
                for d in world.decoys],
    ).to_dict()


class _Overlay:
    """Figure 4 overlay on every video frame; frames the pilot did not use get their own detection."""

    def __init__(self, board, camera):
        self.detect = _make_detector(board, acquire_every=3)  # reacquires at the pilot's 10 Hz

    def frame(self, gray, dets, t, status, fc):
        import cv2

        if dets is None:
            dets = self.detect(gray, t)
        hud = _hud(t, status, fc)
        try:
            from tagland.vision.overlay import draw_overlay
        except ImportError:
            bgr = cv2.cvtColor(gray, cv2.COLOR_GRAY2BGR)
            cv2.putText(bgr, hud, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 255, 255), 1, cv2.LINE_AA)
            return bgr
        return draw_overlay(gray, dets, grid_n=11, cell=status.cell, hud=hud)  # it makes the BGR copy


def _hud(t, status, fc) -> str:
    parts = [f"t {t:5.1f}s", status.state, fc.mode.value]
    if status.cell is not None:
        parts.append(f"cell {status.cell[0]},{status.cell[1]}")
    if status.command_pitch_deg is not None:
        parts.append(f"p {status.command_pitch_deg:+.0f} r {status.command_roll_deg:+.0f}")
    if status.pixel_width is not None:
        parts.append(f"Pw {status.pixel_width:.0f}px")
    if status.height_estimate_m is not None:
        parts.append(f"h {status.height_estimate_m:.1f}m")
    return "  ".join(parts)
