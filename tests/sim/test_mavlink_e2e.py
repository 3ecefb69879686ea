"""End to end on loopback, in real time: `tagland sim --mavlink` (the MuJoCo world behind the
MAVLink server, camera as MJPEG over HTTP, a GCS link) + `tagland fly` (the real pilot through the
real MAVSDK client), as two processes over real UDP/TCP."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tagland.config.fly import FlyConfig
from tagland.companion.fly import _pilot_for, fly
from tagland.companion.mavsdk_link import FlyError
from tagland.types import PilotState
from tests.companion.fake_vehicle import free_udp_port
from tests.companion.gcs_listener import GcsListener
from tests.companion.udp_proxy import UdpProxy

pytestmark = pytest.mark.slow
TAGLAND = [sys.executable, "-m", "tagland.cli.main"]
ROOT = Path(__file__).resolve().parents[2]


# The simulator serves frames in real time; on a machine loaded past its cores (load 6-9 on 2 here)
# it falls behind and frame gaps passed fly's default 1 s camera watchdog ("camera stalled"). The
# latency test is about the latency, not the watchdog (tests/companion/test_watchdog.py), so it
# gives the camera 3 s.
LOADED_MACHINE_CAMERA_LIMIT = ("--watchdog-camera-limit", "3")


def _free_tcp_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Sim:
    """`tagland sim --mavlink` as a subprocess (the vehicle sends to `port`, GCS on `gcs_port`)."""

    def __init__(self, tmp: Path, port: int, gcs_port: int, max_duration: float = 60.0, extra: tuple = ()) -> None:
        self.cam = f"http://127.0.0.1:{_free_tcp_port()}/camera.mjpg"
        self.out = tmp / "sim"
        self.log = open(tmp / "sim.log", "w")
        self.proc = subprocess.Popen(
            [*TAGLAND, "sim", "--mavlink", f"udp://127.0.0.1:{port}", "--gcs", f"udp://127.0.0.1:{gcs_port}",
             "--camera-url", self.cam, "--out", str(self.out), "--max-duration", str(max_duration), "--no-video",
             *extra],
            stdout=self.log, stderr=subprocess.STDOUT, cwd=ROOT, env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )

    def stop(self, timeout: float = 20.0) -> dict:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        self.proc.wait(timeout=timeout)
        self.log.close()
        return json.loads((self.out / "summary.json").read_text())


def _wait_camera(url: str, timeout: float = 20.0) -> None:
    host, port = url.split("//")[1].split("/")[0].split(":")
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        with socket.socket() as s:
            if s.connect_ex((host, int(port))) == 0:
                return
        time.sleep(0.1)
    raise AssertionError("the simulator's camera never came up")


def test_fly_lands_on_the_moving_deck(tmp_path):
    port, gcs_port = free_udp_port(), free_udp_port()
    with GcsListener(gcs_port) as gcs:
        # the vehicle's EKF initialised 30 m north, 20 m west and 1.5 m below where it takes off (PX4's
        # local frame is from the EKF origin): fly uses only relative geometry and the height above home
        sim = Sim(tmp_path, port, gcs_port, extra=("--ekf-origin", "30,-20,1.5"))
        try:
            _wait_camera(sim.cam)
            t0 = time.monotonic()
            flown = subprocess.run(
                [*TAGLAND, "fly", "--connect", f"udpin://127.0.0.1:{port}", "--camera", sim.cam,
                 "--out", str(tmp_path / "fly"), "--max-duration", "55", "--set-failsafe", "hold"],
                capture_output=True, text=True, timeout=90, cwd=ROOT,
            )
            wall = time.monotonic() - t0
            sim.proc.wait(timeout=30)
        finally:
            summary = sim.stop()
        modes = {m for _, m, _, _ in gcs.modes}
        autopilots = {a for _, _, _, a in gcs.modes}
        home = gcs.other["HOME_POSITION"][0]  # standing where it takes off (home follows a disarmed vehicle)
    fly_summary = json.loads((tmp_path / "fly" / "summary.json").read_text())
    print(f"\ne2e: sim {summary['outcome']}, offset {summary['touchdown_offset_m']}, touchdown at "
          f"{summary['touchdown_time_s']} s; fly {fly_summary['outcome']}, time to land "
          f"{fly_summary['time_to_land_s']} s, wall {wall:.1f} s")
    assert flown.returncode == 0, flown.stderr[-2000:]
    assert summary["outcome"] == "landed" and summary["landed_on_deck"]
    assert summary["touchdown_offset_m"] < 0.5
    assert fly_summary["outcome"] == "landed"
    assert {"takeoff", "hold", "offboard"} <= modes and autopilots == {12}  # the GCS saw a PX4 fly it
    assert summary["realtime"]["setpoints_received"] > 100
    assert (home.x, home.y, home.z) == pytest.approx((-30.0, 20.0, -1.5), abs=0.3)  # home is not the origin
    # PX4's own ending (MulticopterLandDetector + commander's auto-disarm): landed in OFFBOARD at the
    # vehicle's MPC_MANTHR_MIN, disarmed COM_DISARM_LAND later. With the old 0.1 touchdown thrust PX4
    # never lands in OFFBOARD, and fly's touchdown guard would have to hand over to LAND (or disarm).
    events = [(e["t"], e["event"]) for e in summary["autopilot_events"]]
    t_landed = next(t for t, e in events if e == "landed")
    t_disarmed = next(t for t, e in events if e == "disarmed" and t > t_landed)
    assert t_disarmed - t_landed == pytest.approx(2.0, abs=0.05)  # COM_DISARM_LAND
    assert not any(e.endswith("-> land") for t, e in events if t < t_landed)  # landed in OFFBOARD
    assert fly_summary["touchdown_guard"] == []
    assert fly_summary["realtime"]["hover_thrust_from_vehicle"] == pytest.approx(0.41, abs=0.03)  # ATTITUDE_TARGET, steady HOLD / TAKEOFF
    # the parameters fly changed (MAVSDK's take-off altitude, --set-failsafe) read as before
    assert summary["realtime"]["px4_parameters"]["MIS_TAKEOFF_ALT"] == 2.5 and summary["realtime"]["px4_parameters"]["COM_OBL_RC_ACT"] == 0
    _same_record_as_the_lockstep_simulator(tmp_path, summary, fly_summary)


def _same_record_as_the_lockstep_simulator(tmp_path, mavlink_summary, fly_summary):
    """The three paths write one telemetry schema and one summary schema: the same header in every
    telemetry.csv, and no key in the real-time paths' summaries that the simulator's lacks."""
    from tagland.config.scenario import ScenarioConfig
    from tagland.flight.record import HEADER
    from tagland.sim.runner import simulate

    lockstep = simulate(ScenarioConfig(max_duration=2.0), tmp_path / "lockstep", video=False)
    headers = {name: (tmp_path / name / "telemetry.csv").read_text().splitlines()[0].split(",")
               for name in ("lockstep", "sim", "fly")}
    assert all(h == list(HEADER) for h in headers.values()), headers
    assert set(fly_summary) <= set(lockstep), set(fly_summary) - set(lockstep)
    assert set(mavlink_summary) <= set(lockstep), set(mavlink_summary) - set(lockstep)
    from mcap.reader import make_reader

    for name in ("lockstep", "sim", "fly"):  # flight.mcap from the same record step on every path
        with open(tmp_path / name / "flight.mcap", "rb") as f:
            mcap = make_reader(f).get_summary()
        counts = {ch.topic: mcap.statistics.channel_message_counts.get(cid, 0) for cid, ch in mcap.channels.items()}
        rows = len((tmp_path / name / "telemetry.csv").read_text().splitlines()) - 1
        assert counts.get("/tf") == counts.get("/autopilot") == rows, (name, counts, rows)
        assert name == "lockstep" or counts.get("/camera/image", 0) > 0, (name, counts)  # 2 s: still climbing


def test_link_loss_the_simulated_vehicle_fails_safe_and_fly_exits(tmp_path):
    vport, cport, gcs_port = free_udp_port(), free_udp_port(), free_udp_port()
    with GcsListener(gcs_port) as gcs, UdpProxy(vport, cport) as proxy:
        sim = Sim(tmp_path, vport, gcs_port)
        try:
            _wait_camera(sim.cam)
            flyer = subprocess.Popen(
                [*TAGLAND, "fly", "--connect", f"udpin://127.0.0.1:{cport}", "--camera", sim.cam,
                 "--out", str(tmp_path / "fly"), "--max-duration", "55", "--set-failsafe", "hold"],
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
            )
            t_off = gcs.wait_mode("offboard", 40.0)
            assert t_off is not None, "never reached offboard"
            time.sleep(3.0)  # tracking the deck
            proxy.cut.set()
            t_cut = time.monotonic()
            t_hold = gcs.wait_mode("hold", 5.0, since=t_cut)
            _, err = flyer.communicate(timeout=20)  # (10.9 s at load 8: a wall-clock bound would flake)
            t_exit = time.monotonic()
        finally:
            summary = sim.stop()
        failsafe_texts = [t for t, text in gcs.texts if t > t_cut and "Failsafe" in text]
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("tagland fly: stopped")]
    print(f"\nlink loss: failsafe STATUSTEXT {failsafe_texts[0] - t_cut:.2f} s after the cut, HOLD in the heartbeat "
          f"after {t_hold - t_cut:.2f} s, fly exited after {t_exit - t_cut:.2f} s (rc {flyer.returncode}): {lines}")
    assert failsafe_texts and 0.8 < failsafe_texts[0] - t_cut < 1.5  # PX4's COM_OF_LOSS_T = 1 s
    assert t_hold is not None and t_hold - t_cut < 2.5  # (PX4 heartbeats at 1 Hz)
    assert summary["realtime"]["failsafes"] and summary["realtime"]["failsafes"][0]["action"] == "hold"
    assert flyer.returncode == 1 and len(lines) == 1 and "link lost" in lines[0]
    assert "Traceback" not in err  # fly's exit time is printed, not asserted: communicate(timeout=20) guards a hang


class StallingPilot:
    """The real pilot, whose step() hangs once (2 s) `after_s` into tracking."""

    def __init__(self, inner, after_s: float = 3.0) -> None:
        self.inner, self.after_s = inner, after_s
        self.track_since: float | None = None
        self.stall_started: float | None = None

    @property
    def status(self):
        return self.inner.status

    def step(self, obs, t):
        if self.inner.status.state is PilotState.TRACK and self.track_since is None:
            self.track_since = t
        if self.track_since is not None and self.stall_started is None and t - self.track_since >= self.after_s:
            self.stall_started = time.monotonic()
            time.sleep(2.0)
        return self.inner.step(obs, t)


def test_stalled_pilot_loop_the_watchdog_levels_the_vehicle(tmp_path):
    port, gcs_port = free_udp_port(), free_udp_port()
    holder = {}

    def factory(cfg, hover):
        holder["p"] = StallingPilot(_pilot_for(cfg, hover))
        return holder["p"]

    with GcsListener(gcs_port) as gcs:
        sim = Sim(tmp_path, port, gcs_port)
        try:
            _wait_camera(sim.cam)
            cfg = FlyConfig(connect=f"udpin://127.0.0.1:{port}", camera=sim.cam, out=str(tmp_path / "fly"),
                            max_duration_s=50.0, set_failsafe="hold")
            with pytest.raises(FlyError, match="watchdog: pilot loop stalled"):
                fly(cfg, pilot_factory=factory, say=lambda s: None)
            t_hold = gcs.wait_mode("hold", 3.0, since=holder["p"].stall_started)
        finally:
            sim.stop()
        att = list(gcs.attitude)
    stall = holder["p"].stall_started
    before = [max(abs(r), abs(p)) for t, r, p in att if stall - 1.0 < t < stall]
    # first ATTITUDE after the stall began with roll and pitch both within 2 deg of level
    level_at = next((t for t, r, p in att if t > stall and max(abs(math.degrees(r)), abs(math.degrees(p))) < 2.0),
                    None)
    fs = json.loads((tmp_path / "fly" / "summary.json").read_text())
    print(f"\nstall: tilt before {math.degrees(max(before)):.1f} deg; level command "
          f"{fs['realtime']['watchdog']['reaction_s']:.3f} s after the last step; level (<2 deg) "
          f"{level_at - stall:.3f} s after the stall began; HOLD {t_hold - stall:.2f} s")
    assert math.degrees(max(before)) > 3.0  # it was really tilted when the pilot hung
    assert level_at is not None and level_at - stall < 0.5
    assert t_hold is not None


def test_ctrl_c_leaves_offboard_into_hold(tmp_path):
    port, gcs_port = free_udp_port(), free_udp_port()
    with GcsListener(gcs_port) as gcs:
        sim = Sim(tmp_path, port, gcs_port)
        try:
            _wait_camera(sim.cam)
            flyer = subprocess.Popen(
                [*TAGLAND, "fly", "--connect", f"udpin://127.0.0.1:{port}", "--camera", sim.cam,
                 "--out", str(tmp_path / "fly"), "--set-failsafe", "hold"],
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
            )
            assert gcs.wait_mode("offboard", 40.0) is not None
            time.sleep(2.0)
            flyer.send_signal(signal.SIGINT)
            t_int = time.monotonic()
            _, err = flyer.communicate(timeout=20)  # (10.9 s at load 8: a wall-clock bound would flake)
            t_hold = gcs.wait_mode("hold", 3.0, since=t_int)
        finally:
            sim.stop()
    rows = (tmp_path / "sim" / "telemetry.csv").read_text().splitlines()
    header = rows[0].split(",")
    last = dict(zip(header, rows[-1].split(",")))
    print(f"\nCtrl-C: fly rc {flyer.returncode}, HOLD {t_hold - t_int:.2f} s later; {err.strip().splitlines()[-2:]}")
    assert flyer.returncode == 130
    assert "interrupted: levelled and left offboard into HOLD" in err and "Traceback" not in err
    assert t_hold is not None and t_hold - t_int < 2.5
    assert last["fc_mode"] == "hold" and abs(float(last["sp_roll_deg"])) < 1e-6  # no stale tilt left behind
    assert json.loads((tmp_path / "fly" / "summary.json").read_text())["outcome"] == "interrupted"


def test_deck_pilot_lands_through_camera_latency(tmp_path):
    """#11: 0.2 s on the camera stream (`latency = 0.2`, served that late by `sim --mavlink`): `fly
    --controller deck` stamps frames on arrival, estimates the latency and lands, ending as PX4 does."""
    port, gcs_port = free_udp_port(), free_udp_port()
    scenario = tmp_path / "slow_camera.toml"
    scenario.write_text("latency = 0.2\n")
    with GcsListener(gcs_port):
        sim = Sim(tmp_path, port, gcs_port, extra=("--scenario", str(scenario)))
        try:
            _wait_camera(sim.cam)
            flown = subprocess.run(
                [*TAGLAND, "fly", "--connect", f"udpin://127.0.0.1:{port}", "--camera", sim.cam, "--controller", "deck",
                 "--out", str(tmp_path / "fly"), "--max-duration", "55", "--set-failsafe", "hold",
                 *LOADED_MACHINE_CAMERA_LIMIT],
                capture_output=True, text=True, timeout=90, cwd=ROOT,
            )
            sim.proc.wait(timeout=30)
        finally:
            summary = sim.stop()
    fly_summary = json.loads((tmp_path / "fly" / "summary.json").read_text())
    print(f"\ne2e latency 0.2 s: sim {summary['outcome']}, offset {summary['touchdown_offset_m']}; fly "
          f"{fly_summary['outcome']}, latency estimate {fly_summary['latency_estimate_s']} s, time to land "
          f"{fly_summary['time_to_land_s']} s")
    assert flown.returncode == 0, flown.stderr[-2000:]
    assert summary["outcome"] == "landed" and summary["landed_on_deck"] and summary["touchdown_offset_m"] < 0.5
    assert fly_summary["outcome"] == "landed"
    assert fly_summary["latency_estimate_s"] == pytest.approx(0.2, abs=0.15)  # the stream's 0.2 s + transport
    events = [e["event"] for e in summary["autopilot_events"]]
    assert "landed" in events and events.index("landed") < len(events) - events[::-1].index("disarmed")


def test_deck_pilot_flies_to_a_rover_that_never_passes_overhead_on_its_gnss_reports(tmp_path):
    """#11 search with a hint, end to end: the rover circles 30 m north and 10 m west of the take-off
    point, out of the camera's view. `sim --mavlink --rover-gnss` sends its GNSS reports (the
    scenario's target_hint errors) as GLOBAL_POSITION_INT; `fly --controller deck --target-hint`
    hears them, puts them in the local frame through GPS_GLOBAL_ORIGIN (with the EKF origin away
    from the take-off point), flies there, finds the board and lands on it."""
    port, gcs_port, hint_port = free_udp_port(), free_udp_port(), free_udp_port()
    scenario = tmp_path / "far_rover.toml"
    scenario.write_text("rover_center_north = 30.0\nrover_center_east = -10.0\n[target_hint]\n")
    with GcsListener(gcs_port):
        sim = Sim(tmp_path, port, gcs_port, max_duration=85.0,
                  extra=("--scenario", str(scenario), "--rover-gnss", f"udp://127.0.0.1:{hint_port}",
                         "--ekf-origin", "-12,7,0.5"))
        try:
            _wait_camera(sim.cam)
            flown = subprocess.run(
                [*TAGLAND, "fly", "--connect", f"udpin://127.0.0.1:{port}", "--camera", sim.cam, "--controller", "deck",
                 "--target-hint", f"udpin://127.0.0.1:{hint_port}", "--out", str(tmp_path / "fly"),
                 "--max-duration", "80", "--set-failsafe", "hold"],
                capture_output=True, text=True, timeout=120, cwd=ROOT,
            )
            sim.proc.wait(timeout=30)
        finally:
            summary = sim.stop()
    fly_summary = json.loads((tmp_path / "fly" / "summary.json").read_text())
    hints = fly_summary["realtime"]["target_hint"]
    print(f"\ne2e rover GNSS: sim {summary['outcome']}, offset {summary['touchdown_offset_m']}, sent "
          f"{summary['realtime']['rover_gnss_sent']}; fly {fly_summary['outcome']}, hints {hints}, first detection "
          f"{fly_summary['first_detection_s']} s, time to land {fly_summary['time_to_land_s']} s")
    assert flown.returncode == 0, flown.stderr[-2000:]
    assert summary["outcome"] == "landed" and summary["landed_on_deck"] and summary["touchdown_offset_m"] < 0.5
    assert summary["target_hint"]["reports"] >= summary["realtime"]["rover_gnss_sent"] > 50  # 5 Hz for the flight
    assert hints["used"] > 50 and hints["dropped"] < hints["received"]  # the ones before the origin is known
    assert fly_summary["outcome"] == "landed"
