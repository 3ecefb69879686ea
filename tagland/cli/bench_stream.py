"""`tagland bench stream [--frames N]`: the simulator's MJPEG camera stream, publish -> decoded frame.

Serves 640x480 grey frames at 30 fps on a free loopback port, each carrying its frame number
as a 16-bit code of black/white blocks in the top row; reads them back through
`tagland.companion.camera_source.CameraSource` (cv2.VideoCapture, FFmpeg) and reports
publish -> decoded-frame latency (median, p95, max) and the fraction of frames received.
"""

from __future__ import annotations

import statistics
import threading
import time

import numpy as np

BITS = 16
BLOCK = 32  # px per bit: survives JPEG


def encode(n: int, rng: np.random.Generator) -> np.ndarray:
    img = rng.integers(60, 200, size=(480, 640), dtype=np.uint8)
    for b in range(BITS):
        img[0:BLOCK, b * BLOCK:(b + 1) * BLOCK] = 255 if (n >> b) & 1 else 0
    return img


def decode(img: np.ndarray) -> int:
    g = img if img.ndim == 2 else img[:, :, 0]
    return sum(1 << b for b in range(BITS) if g[8:BLOCK - 8, b * BLOCK + 8:(b + 1) * BLOCK - 8].mean() > 128)


def stream(frames: int = 300) -> None:
    """Serve 640x480 frames at 30 fps over MJPEG/HTTP on loopback, read them back, print the latency."""
    from tagland.sim.mavlink.camera_stream import CameraStreamServer
    from tagland.companion.camera_source import CameraSource

    server = CameraStreamServer("http://127.0.0.1:0/camera.mjpg")
    sent: dict[int, float] = {}
    stop = threading.Event()
    rng = np.random.default_rng(0)

    def produce() -> None:
        n = 0
        t0 = time.monotonic()
        while not stop.is_set() and n < frames + 60:
            img = encode(n, rng)
            sent[n] = time.monotonic()
            server.publish(img)
            n += 1
            time.sleep(max(0.0, t0 + n / 30.0 - time.monotonic()))

    prod = threading.Thread(target=produce, daemon=True)
    prod.start()
    src = CameraSource.open(server.url, timeout_s=10.0)
    lat, got = [], set()
    try:
        while len(got) < frames and prod.is_alive():
            frame = src.read(timeout_s=2.0)
            if frame is None:
                break
            n = decode(frame.image)
            if n in sent and n not in got:
                got.add(n)
                lat.append((frame.received_mono - sent[n]) * 1000.0)
    finally:
        stop.set()
        src.close()
        server.close()
    lat.sort()
    if not lat:
        print("no frames received")
        return
    p95 = lat[int(0.95 * (len(lat) - 1))]
    span = max(got) - min(got) + 1
    print(
        f"camera stream MJPEG/HTTP 640x480 @30fps: {len(lat)} frames, latency median {statistics.median(lat):.1f} ms, "
        f"p95 {p95:.1f} ms, max {lat[-1]:.1f} ms; received {len(got)}/{span} of the frames in that span; "
        f"JPEG encode {1000 * server.encode_s / max(server.published, 1):.2f} ms/frame"
    )

