"""Camera sources: a video file plays at its frame rate; the MJPEG stream is read as a real one."""

from __future__ import annotations

import time

import numpy as np
import pytest

from tagland.errors import UserError
from tagland.companion.camera_source import CameraSource, classify
from tests.companion.fly_harness import SyntheticCamera


def test_classify():
    assert classify("0") == ("device", 0)
    assert classify("/dev/video2") == ("device", "/dev/video2")
    assert classify("http://127.0.0.1:8554/camera.mjpg")[0] == "url"
    with pytest.raises(UserError, match="unsupported URL scheme"):
        classify("gopher://x")


def test_file_plays_at_its_frame_rate(tmp_path):
    import cv2

    path = tmp_path / "clip.avi"
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 20.0, (64, 48))
    for i in range(12):
        w.write(np.full((48, 64, 3), 20 * i, np.uint8))
    w.release()
    src = CameraSource.open(str(path))
    t0 = time.monotonic()
    frames = []
    while (f := src.read(timeout_s=1.0)) is not None:
        frames.append(f)
    src.close()
    assert src.ended and frames[0].image.shape == (48, 64)
    # 12 frames at 20 fps take 0.55 s: paced, not as fast as it decodes (only a slower machine can
    # stretch it, so the upper bound is a hang guard, not a timing)
    assert 0.4 < time.monotonic() - t0 < 10.0


def test_mjpeg_stream_round_trip():
    with SyntheticCamera(size=(160, 120)) as cam:
        src = CameraSource.open(cam.url)
        f1 = src.read(timeout_s=2.0)
        f2 = src.read(timeout_s=2.0)
        src.close()
    assert f1.image.shape == (120, 160) and f2.index > f1.index
    assert abs(float(f1.image.mean()) - 100.0) < 5.0


def test_stream_that_comes_up_late_is_waited_for():
    import socket
    import threading

    from tagland.sim.mavlink.camera_stream import CameraStreamServer

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    holder = {}

    def late():
        time.sleep(1.0)
        holder["srv"] = srv = CameraStreamServer(f"http://127.0.0.1:{port}/camera.mjpg")
        for _ in range(60):
            srv.publish(np.full((48, 64), 128, np.uint8))
            time.sleep(1 / 30)

    th = threading.Thread(target=late, daemon=True)
    th.start()
    src = CameraSource.open(f"http://127.0.0.1:{port}/camera.mjpg", timeout_s=5.0)
    assert src.latest().image.shape == (48, 64)
    src.close()
    th.join()
    holder["srv"].close()


def test_low_latency_options_are_scoped_to_opening_a_stream(monkeypatch):
    """Left set, FFmpeg's live-stream options make later captures of video files drop frames."""
    import os

    from tagland.companion.camera_source import _low_latency_demuxing

    monkeypatch.delenv("OPENCV_FFMPEG_CAPTURE_OPTIONS", raising=False)
    with _low_latency_demuxing():
        assert "nobuffer" in os.environ["OPENCV_FFMPEG_CAPTURE_OPTIONS"]
    assert "OPENCV_FFMPEG_CAPTURE_OPTIONS" not in os.environ
    monkeypatch.setenv("OPENCV_FFMPEG_CAPTURE_OPTIONS", "user;choice")
    with _low_latency_demuxing():
        assert os.environ["OPENCV_FFMPEG_CAPTURE_OPTIONS"] == "user;choice"
    assert os.environ["OPENCV_FFMPEG_CAPTURE_OPTIONS"] == "user;choice"
