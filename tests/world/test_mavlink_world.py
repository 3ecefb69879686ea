"""The vision link and the faults on the `sim --mavlink` path (the lockstep simulator's code, served).

One real-time run of 5 s with a pymavlink client on loopback: the camera stream carries each
frame when the link delivers it (latency), none that is lost (dropout) or blacked out, the same
frame again during a freeze; SET_ATTITUDE_TARGETs are dropped during a link_loss; LOCAL_POSITION_NED
jumps during a gps_glitch. Every check is on simulated time, not on the wall clock.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.sim.mavlink import camera_stream
from tagland.sim.mavlink.vehicle import serve
from tagland.sim.world import SimWorld
from tests.companion.fake_vehicle import free_udp_port

FREEZE, BLACKOUT, LINK_LOSS, GLITCH = (0.8, 1.0), (2.3, 0.8), (1.5, 2.0), (3.5, 1.0)
LATENCY = 0.1


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    from pymavlink import mavutil

    faults = [{"kind": "camera_freeze", "at_s": FREEZE[0], "duration_s": FREEZE[1]},
              {"kind": "camera_blackout", "at_s": BLACKOUT[0], "duration_s": BLACKOUT[1]},
              {"kind": "link_loss", "at_s": LINK_LOSS[0], "duration_s": LINK_LOSS[1]},
              {"kind": "gps_glitch", "at_s": GLITCH[0], "duration_s": GLITCH[1], "magnitude_m": 4.0, "direction_deg": 90}]
    sc = ScenarioConfig(max_duration=5.0, latency=LATENCY, latency_jitter=0.01, dropout=0.2, dropout_burst_s=0.1,
                        image_noise=3.0, seed=5, faults=faults)
    worlds, published = [], []
    real_publish = camera_stream.CameraStreamServer.publish

    def publish(self, frame):
        published.append((worlds[0].time, frame.tobytes()))
        real_publish(self, frame)

    port = free_udp_port()
    client = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255, source_component=190)
    out: dict = {}
    mp = pytest.MonkeyPatch()
    mp.setattr(camera_stream.CameraStreamServer, "publish", publish)

    def world_factory(s):
        worlds.append(SimWorld(s))
        return worlds[0]

    th = threading.Thread(target=lambda: out.update(summary=serve(
        sc, f"udpout://127.0.0.1:{port}", None, "http://127.0.0.1:0/camera.mjpg",
        tmp_path_factory.mktemp("served") / "run", progress=lambda s: None, world_factory=world_factory)))
    th.start()
    positions = []
    end = time.monotonic() + 120.0
    try:
        while th.is_alive() and time.monotonic() < end:
            while (m := client.recv_match(type="LOCAL_POSITION_NED", blocking=False)) is not None:
                positions.append((m.time_boot_ms / 1000.0, m.x, m.y))
            if positions:  # the vehicle's address is known: send setpoints all the time (thrust 0, disarmed)
                client.mav.set_attitude_target_send(0, 1, 1, 0, [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0, 0.0)
            time.sleep(0.02)
        th.join(timeout=30.0)
    finally:
        mp.undo()
        client.close()
    return out["summary"], published, positions


@pytest.mark.slow
def test_frames_are_served_late_never_when_lost_or_blacked_out_and_repeat_during_a_freeze(served):
    summary, published, _ = served
    link = summary["vision_link"]
    times = np.array([t for t, _ in published])
    assert times[0] >= LATENCY - 0.04  # the frame captured at 0 arrives `latency` (jitter 0.01) later
    assert link["frames_lost"] > 0 and link["frames_blacked_out"] > 0 and link["frames_frozen"] > 0
    # every delivered frame that is not lost is served, and nothing else (the last may still be on its way)
    assert link["frames_delivered"] - link["frames_lost"] - 3 <= len(published) <= link["frames_delivered"] - link["frames_lost"]
    b0, b1 = BLACKOUT[0] + LATENCY + 0.06, BLACKOUT[0] + BLACKOUT[1]
    assert not np.any((times > b0) & (times < b1))  # blackout: frames captured then never arrive
    f0, f1 = FREEZE[0] + LATENCY + 0.06, FREEZE[0] + FREEZE[1]
    frozen = {img for t, img in published if f0 < t < f1}
    after = [img for t, img in published if t > f1 + LATENCY + 0.06]
    assert len([t for t, _ in published if f0 < t < f1]) >= 2 and len(frozen) == 1  # the same frame again and again
    assert len(set(after)) == len(after) > 5  # noise: every fresh frame differs
    assert [f["fired"] for f in summary["faults"]] == [True] * 4


@pytest.mark.slow
def test_setpoints_are_dropped_during_a_link_loss(served):
    rt = served[0]["realtime"]
    dropped, got = rt["setpoints_dropped"], rt["setpoints_received"]
    assert dropped > 0 and got > 0
    # the link was down for 2 s of the ~5 s during which setpoints were sent
    assert 0.2 < dropped / (dropped + got) < 0.65


@pytest.mark.slow
def test_the_served_position_jumps_during_a_gps_glitch(served):
    positions = np.array(served[2])
    inside = positions[(positions[:, 0] > GLITCH[0] + 0.05) & (positions[:, 0] < GLITCH[0] + GLITCH[1] - 0.05)]
    outside = positions[(positions[:, 0] < GLITCH[0] - 0.05) | (positions[:, 0] > GLITCH[0] + GLITCH[1] + 0.05)]
    assert len(inside) > 3 and len(outside) > 3
    assert np.allclose(inside[:, 2], 4.0, atol=0.05) and np.allclose(inside[:, 1], 0.0, atol=0.05)  # 4 m east
    assert np.allclose(outside[:, 1:], 0.0, atol=0.05)
