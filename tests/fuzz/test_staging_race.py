"""A stop that lands between a staging directory's creation and its caller holding its name.

Seen under load: a SIGTERM just after `mkdtemp` returned left `.run.partial-*` behind (the
caller's `finally` had no name to remove). Here the stop is made to land exactly there, for each
command that stages its outputs; nothing may be left beside `--out` (nor `--out`'s write probe).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest

from tagland import output_dir
from tagland.config.scenario import ScenarioConfig
from tests.companion.fake_vehicle import free_udp_port


@pytest.fixture
def stop_after_staging(monkeypatch):
    real = tempfile.mkdtemp

    def mkdtemp(*args, **kwargs):
        made = real(*args, **kwargs)
        if ".partial-" in str(kwargs.get("prefix", "")):
            raise KeyboardInterrupt  # the directory exists; the caller never sees its name
        return made

    monkeypatch.setattr(output_dir.tempfile, "mkdtemp", mkdtemp)


def _left(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir())


def test_sim_leaves_nothing_when_stopped_as_it_stages(tmp_path, stop_after_staging):
    from tagland.sim.runner import simulate

    with pytest.raises(KeyboardInterrupt):
        simulate(ScenarioConfig(max_duration=1.0), tmp_path / "run", video=False)
    assert _left(tmp_path) == []


def test_served_vehicle_leaves_nothing_when_stopped_as_it_stages(tmp_path, stop_after_staging):
    from tagland.sim.mavlink.vehicle import serve

    port = free_udp_port()
    with pytest.raises(KeyboardInterrupt):
        serve(ScenarioConfig(max_duration=1.0), f"udpin://127.0.0.1:{port}", None, None, tmp_path / "run",
              progress=lambda s: None)
    assert _left(tmp_path) == []
    from pymavlink import mavutil  # and the vehicle's link was closed: its port can be bound again

    mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}").close()


def test_a_published_run_is_not_discarded(tmp_path):
    staging = output_dir.make_staging_dir(tmp_path / "run")
    (staging / "summary.json").write_text("{}\n")
    output_dir.publish(staging, tmp_path / "run")
    output_dir.discard_staged(tmp_path / "run")
    assert _left(tmp_path) == ["run"] and (tmp_path / "run" / "summary.json").exists()


def test_only_this_process_staging_is_discarded(tmp_path):
    other = tmp_path / ".run.partial-1-abcdef"  # another process's (pid 1 is never ours)
    other.mkdir()
    mine = output_dir.make_staging_dir(tmp_path / "run")
    output_dir.discard_staged(tmp_path / "run")
    assert not mine.exists() and other.exists()


def test_fly_leaves_nothing_when_stopped_as_it_stages(tmp_path, stop_after_staging):
    import asyncio
    import threading

    import numpy as np

    from tagland.companion.fly import fly_async
    from tagland.config.fly import FlyConfig
    from tagland.sim.mavlink.camera_stream import CameraStreamServer
    from tests.companion.fake_vehicle import ServedFake

    port, server, stop = free_udp_port(), CameraStreamServer("http://127.0.0.1:0/camera.mjpg"), threading.Event()
    grey = np.full((480, 640), 128, np.uint8)
    th = threading.Thread(target=lambda: [server.publish(grey) for _ in iter(lambda: stop.wait(1 / 30), True)],
                          daemon=True)
    th.start()
    cfg = FlyConfig(connect=f"udpin://127.0.0.1:{port}", camera=server.url, landing_target_only=True,
                    connect_timeout_s=5.0, out=str(tmp_path / "run"))
    try:
        with ServedFake(port), pytest.raises(KeyboardInterrupt):
            asyncio.run(fly_async(cfg, say=lambda s: None))
    finally:
        stop.set()
        th.join(timeout=1)
        server.close()
    assert _left(tmp_path) == []


@pytest.mark.parametrize("to", ["main thread", "another thread"])
def test_a_stop_during_the_write_probe_leaves_no_probe(tmp_path, monkeypatch, to):
    """A signal sent to the process reaches any of its threads (a served vehicle's, MAVSDK's), and CPython
    runs the handler in the main thread all the same: holding it by the main thread's mask did not hold it."""
    import os
    import signal
    import threading
    import time

    done = threading.Event()
    other = threading.Thread(target=done.wait, daemon=True)
    other.start()
    real = tempfile.mkdtemp

    def mkdtemp(*args, **kwargs):
        made = real(*args, **kwargs)  # Ctrl-C right after the probe directory exists
        signal.pthread_kill(other.ident, signal.SIGINT) if to == "another thread" else os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)  # time for the other thread to take it; the main thread's next check then runs the handler
        return made

    monkeypatch.setattr(output_dir.tempfile, "mkdtemp", mkdtemp)
    try:
        with pytest.raises(KeyboardInterrupt):  # held, then raised once the probe is gone
            output_dir.check_out_dir(tmp_path / "run")
    finally:
        done.set()
    assert _left(tmp_path) == []
