"""`tagland fly --landing-target-only`: the board seen 1 m north, 0.5 m east of a vehicle 6 m above
it becomes LANDING_TARGET messages the vehicle receives; nothing is armed."""

from __future__ import annotations

import asyncio
import threading
import time

import numpy as np
import pytest

from tagland.config.fly import FlyConfig
from tagland.config.scenario import ScenarioConfig
from tagland.sim.mavlink.camera_stream import CameraStreamServer
from tagland.companion.fly import fly_async
from tests.companion.fake_vehicle import ServedFake, free_udp_port


@pytest.fixture(scope="module")
def board_frame():
    from tagland.sim.world import SimWorld

    world = SimWorld(ScenarioConfig())
    pos, R = world.camera_pose()
    deck_down = world.deck_pose()[2]
    cam = np.array([0.0, 0.0, deck_down - 6.0])  # 6 m above the deck surface, nadir
    return world.render_at(cam, R, (1.0, 0.5, deck_down, 0.0))


@pytest.mark.parametrize("frame", ["px4", "ardupilot"])
def test_landing_target_only(board_frame, frame):
    port = free_udp_port()
    server = CameraStreamServer("http://127.0.0.1:0/camera.mjpg")
    stop = threading.Event()

    def publish():
        while not stop.wait(1 / 30):
            server.publish(board_frame)

    th = threading.Thread(target=publish, daemon=True)
    th.start()
    cfg = FlyConfig(connect=f"udpin://127.0.0.1:{port}", camera=server.url, landing_target_only=True,
                    landing_target_frame=frame, connect_timeout_s=5.0)
    try:
        with ServedFake(port) as vehicle:
            async def run():
                task = asyncio.ensure_future(fly_async(cfg, say=lambda s: None))
                t0 = time.monotonic()
                while len(vehicle.server.landing_targets) < 10 and time.monotonic() - t0 < 20:
                    await asyncio.sleep(0.05)
                task.cancel()
                return await task

            summary = asyncio.run(run())
            got = [m for _, m in vehicle.server.landing_targets]
            calls = list(vehicle.ap.calls)
            sync, ages = vehicle.server.timesync, list(vehicle.server.landing_target_ages)
            fresh = [vehicle.server.landing_target_fresh(a) for a in ages]
    finally:
        stop.set()
        th.join(timeout=1)
        server.close()
    assert summary["realtime"]["landing_targets_sent"] >= 10 and len(got) >= 10
    assert calls == [] and not vehicle.ap.armed  # never armed, never commanded a mode
    # PX4 judges time_usec through its timesync (src/lib/timesync/Timesync.cpp `sync_stamp`): until
    # its offset to this link has converged it stamps on arrival; once it has, time_usec must be on the
    # clock the companion's TIMESYNC replies carry. fly stamps with time.monotonic(): either nothing
    # answers the vehicle's TIMESYNC (MAVSDK 4.1 answers only after System.enable_timesync(), which
    # fly does not call), or the answers must carry that same clock.
    assert sync.samples == 0 or sync.last_sample_s == pytest.approx(vehicle.t0, abs=0.005)
    assert ages and all(fresh)  # precland (navigator/precland.cpp) keeps every target
    m = got[-1]
    if frame == "px4":
        assert m["frame"] == 1 and m["position_valid"] == 1
        assert m["x"] == pytest.approx(1.0, abs=0.1) and m["y"] == pytest.approx(0.5, abs=0.1)
        assert m["z"] == pytest.approx(6.0, abs=0.2)  # below a vehicle the fake reports at z = 0
    else:
        assert m["frame"] == 12
        assert m["angle_y"] == pytest.approx(np.arctan2(-1.0, 6.0), abs=0.02)  # ahead = up the image
        assert m["angle_x"] == pytest.approx(np.arctan2(0.5, 6.0), abs=0.02)  # right
        assert m["distance"] == pytest.approx(np.sqrt(1 + 0.25 + 36), abs=0.2)
