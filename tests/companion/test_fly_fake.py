"""`tagland fly`'s machinery (MAVSDK link, watchdog, link loss, Ctrl-C) against the fake vehicle,
over the real MAVSDK client and real loopback UDP. The pilot is scripted here (take off, then a
constant 20 deg roll in offboard) so that no vision is needed; the real pilot flies the
simulator in test_fly_sim.py."""

from __future__ import annotations

import asyncio
import json
import math
import threading
import time

import pytest

from tagland.config.fly import FlyConfig
from tagland.types import FlightMode
from tagland.companion.fly import fly, fly_async
from tagland.companion.mavsdk_link import FlyError
from tests.companion.fake_vehicle import ServedFake, free_udp_port
from tests.companion.fly_harness import LOADED_MACHINE_WATCHDOG, ScriptedPilot, SyntheticCamera
from tests.companion.udp_proxy import UdpProxy

pytestmark = pytest.mark.slow  # real time: each flight takes a few seconds


def _cfg(port: int, camera: str, out, **kw) -> FlyConfig:
    return FlyConfig(connect=f"udpin://127.0.0.1:{port}", camera=camera, out=str(out), connect_timeout_s=5.0,
                     **{"max_duration_s": 30.0, **kw})


def _when(pred, timeout: float) -> float | None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if pred():
            return time.monotonic()
        time.sleep(0.005)
    return None


def _first_level_after(history, t_start: float, tol_deg: float = 2.0) -> float | None:
    """monotonic time after t_start from which |roll| and |pitch| stay below tol."""
    level_since = None
    for t, r, p, _ in history:
        if t < t_start:
            continue
        if abs(math.degrees(r)) < tol_deg and abs(math.degrees(p)) < tol_deg:
            level_since = t if level_since is None else level_since
        else:
            level_since = None
    return level_since


def test_stalled_pilot_loop_is_levelled_then_held(tmp_path):
    port = free_udp_port()
    pilot = ScriptedPilot(stall_after_s=1.0, stall_s=2.0)
    with ServedFake(port) as vehicle, SyntheticCamera() as cam:
        with pytest.raises(FlyError, match="watchdog: pilot loop stalled"):
            fly(_cfg(port, cam.url, tmp_path / "fly"), pilot_factory=lambda cfg, hover: pilot, say=lambda s: None)
        history = list(vehicle.history)
        mode = vehicle.ap.mode
    summary = json.loads((tmp_path / "fly" / "summary.json").read_text())
    assert summary["outcome"] == "watchdog"
    assert summary["realtime"]["watchdog"]["action"] == "hold"
    assert mode == FlightMode.HOLD
    stall = pilot.stall_started
    before = [r for t, r, p, m in history if t < stall and m == "offboard"]
    assert before and math.degrees(before[-1]) > 15.0  # it was really flying the 20 deg roll
    level_at = _first_level_after(history, stall)
    print(f"\nwatchdog: level commanded {summary['realtime']['watchdog']['reaction_s']:.3f} s after the last pilot step; "
          f"vehicle level (<2 deg) {level_at - stall:.3f} s after the stall began")
    # the stall lasts 2 s: levelled well inside it is the watchdog's doing (0.25 s limit; ~0.3 s idle),
    # the bounds leave room for a loaded machine
    assert level_at is not None and level_at - stall < 1.0, f"levelled {level_at - stall:.3f} s after the stall"
    assert 0.0 < summary["realtime"]["watchdog"]["reaction_s"] < 0.9
    assert (tmp_path / "fly" / "telemetry.csv").read_text().count("\n") > 10
    assert (tmp_path / "fly" / "fig11_attitude.png").stat().st_size > 1000


def test_camera_stall_is_levelled_then_held(tmp_path):
    port = free_udp_port()
    pilot = ScriptedPilot()
    with ServedFake(port) as vehicle, SyntheticCamera() as cam:
        def freeze():
            if _when(lambda: vehicle.ap.mode == FlightMode.OFFBOARD, 15.0):
                time.sleep(1.0)
                cam.freeze.set()
        threading.Thread(target=freeze, daemon=True).start()
        with pytest.raises(FlyError, match="watchdog: camera stalled"):
            fly(_cfg(port, cam.url, tmp_path / "fly"), pilot_factory=lambda cfg, hover: pilot, say=lambda s: None)
        assert vehicle.ap.mode == FlightMode.HOLD
        assert abs(vehicle.ap.target[0]) < 1e-6  # the last attitude it was sent is level


def test_link_loss_vehicle_fails_safe_and_fly_exits_cleanly(tmp_path, monkeypatch):
    vport, cport = free_udp_port(), free_udp_port()
    pilot = ScriptedPilot()
    marks = {}
    # The flight loop's end is when fly starts drawing its figures: timing fly's return instead would
    # add the figures' CPU time, seconds on a loaded machine, to what the bound is about.
    import tagland.flight.figures as figures
    draw = figures.write_figures

    def timed_draw(*args, **kwargs):
        marks.setdefault("loop_ended", time.monotonic())
        return draw(*args, **kwargs)

    monkeypatch.setattr(figures, "write_figures", timed_draw)
    with UdpProxy(vport, cport) as proxy, ServedFake(vport) as vehicle, SyntheticCamera() as cam:

        def cut():
            if _when(lambda: vehicle.ap.mode == FlightMode.OFFBOARD, 15.0):
                time.sleep(1.0)
                proxy.cut.set()
                marks["cut"] = time.monotonic()
                marks["hold"] = _when(lambda: vehicle.ap.mode == FlightMode.HOLD, 5.0)
        th = threading.Thread(target=cut, daemon=True)
        th.start()
        t0 = time.monotonic()
        with pytest.raises(FlyError, match="link lost") as err:
            fly(_cfg(cport, cam.url, tmp_path / "fly", watchdog=LOADED_MACHINE_WATCHDOG),
                pilot_factory=lambda cfg, hover: pilot, say=lambda s: None)
        ended = time.monotonic()
        th.join(timeout=6)
    assert "\n" not in str(err.value)
    assert marks.get("hold") is not None, "the vehicle did not fail safe"
    print(f"\nlink cut: vehicle in HOLD after {marks['hold'] - marks['cut']:.2f} s, fly's loop ended after "
          f"{marks['loop_ended'] - marks['cut']:.2f} s, fly returned after {ended - marks['cut']:.2f} s: {err.value}")
    assert 0.8 < marks["hold"] - marks["cut"] < 1.6  # PX4's COM_OF_LOSS_T = 1 s
    assert vehicle.server.failsafes and vehicle.server.failsafes[0].action == FlightMode.HOLD
    assert marks["loop_ended"] - marks["cut"] < 8.0  # MAVSDK's heartbeat timeout, then fly's loop ends
    summary = json.loads((tmp_path / "fly" / "summary.json").read_text())
    assert summary["outcome"] == "link_lost" and marks["loop_ended"] - t0 < 30


def test_ctrl_c_levels_and_leaves_offboard_into_hold(tmp_path):
    port = free_udp_port()
    pilot = ScriptedPilot()

    async def run(vehicle):
        # a watchdog trip under load would end the flight before the Ctrl-C this test is about (CI, once)
        cfg = _cfg(port, cam.url, tmp_path / "fly", watchdog=LOADED_MACHINE_WATCHDOG)
        task = asyncio.ensure_future(fly_async(cfg, lambda cfg, hover: pilot, lambda s: None))
        t0 = time.monotonic()
        while vehicle.ap.mode != FlightMode.OFFBOARD and time.monotonic() - t0 < 15:
            await asyncio.sleep(0.02)
        await asyncio.sleep(1.0)
        task.cancel()  # what asyncio.run does on SIGINT
        return await task

    with ServedFake(port) as vehicle, SyntheticCamera() as cam:
        summary = asyncio.run(run(vehicle))
        assert vehicle.ap.mode == FlightMode.HOLD
        assert abs(vehicle.ap.target[0]) < 1e-6 and abs(vehicle.ap.target[1]) < 1e-6
    assert summary["outcome"] == "interrupted"
    assert "HOLD" in summary["outcome_reason"]


def test_offboard_refused_ends_in_hold_with_one_line(tmp_path):
    port = free_udp_port()
    with ServedFake(port) as vehicle, SyntheticCamera() as cam:
        vehicle.ap.start_offboard = lambda: False  # PX4 says COMMAND_DENIED
        with pytest.raises(FlyError, match="refused offboard") as err:
            fly(_cfg(port, cam.url, tmp_path / "fly"), pilot_factory=lambda cfg, hover: ScriptedPilot(),
                say=lambda s: None)
        assert vehicle.ap.mode == FlightMode.HOLD and vehicle.ap.armed
    assert "\n" not in str(err.value)
    assert json.loads((tmp_path / "fly" / "summary.json").read_text())["outcome"] == "refused"


def test_takeoff_denied_is_reported(tmp_path):
    port = free_udp_port()
    with ServedFake(port) as vehicle, SyntheticCamera() as cam:
        vehicle.ap.takeoff = lambda alt: False
        with pytest.raises(FlyError, match="PX4 refused takeoff: COMMAND_DENIED"):
            fly(_cfg(port, cam.url, tmp_path / "fly"), pilot_factory=lambda cfg, hover: ScriptedPilot(),
                say=lambda s: None)


def test_a_takeoff_whose_answer_is_lost_is_sent_again(tmp_path):
    """No COMMAND_ACK for the first 2 s (the fake raises, the server answers nothing): MAVSDK's
    own resends end in TIMEOUT, fly sends the takeoff again and flies on into offboard."""
    port = free_udp_port()
    with ServedFake(port) as vehicle, SyntheticCamera() as cam:
        takeoff, first = vehicle.ap.takeoff, []

        def deaf_at_first(alt):
            first.append(first[0] if first else time.monotonic())
            if time.monotonic() - first[0] < 2.0:
                raise RuntimeError("no answer")
            return takeoff(alt)
        vehicle.ap.takeoff = deaf_at_first
        with pytest.raises(FlyError, match="no landing after"):
            fly(_cfg(port, cam.url, tmp_path / "fly", max_duration_s=10.0),
                pilot_factory=lambda cfg, hover: ScriptedPilot(), say=lambda s: None)
        modes = {m for _, _, _, m in vehicle.history}
    summary = json.loads((tmp_path / "fly" / "summary.json").read_text())
    events = [e["event"] for e in summary["autopilot_events"]]
    assert any(e.startswith("takeoff: TIMEOUT, sent again") for e in events), events
    assert "offboard" in modes and summary["outcome"] == "timeout"
