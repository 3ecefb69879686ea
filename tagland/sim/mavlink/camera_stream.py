"""The simulated onboard camera as a real network stream: MJPEG over HTTP.

`CameraStreamServer("http://127.0.0.1:8554/camera.mjpg")` serves `multipart/x-mixed-replace`
JPEG frames (the format of most IP cameras and of `mjpg-streamer`), so `tagland fly --camera URL`
and `cv2.VideoCapture(URL)` (FFmpeg's mpjpeg demuxer) read it as they would a real camera.
Why MJPEG rather than H.264/MPEG-TS: every frame stands alone (no key-frame wait at start, no
GOP latency, no decoder state after a lost packet) and TCP keeps frames whole; 640x480 grey at
quality 90 is ~40 kB a frame, ~10 Mbit/s at 30 fps, nothing on loopback.

Latency policy: each client is always sent the newest frame; a client that reads slower than
the camera skips frames instead of falling behind.
"""

from __future__ import annotations

import re
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import numpy as np

from tagland.errors import UserError

BOUNDARY = "taglandframe"
_URL = re.compile(r"^http://([A-Za-z0-9_.\-]+):(\d{1,5})(/[^\s?#]*)?$")


def parse_camera_url(url: str, what: str = "--camera-url") -> tuple[str, int, str]:
    """`http://HOST:PORT[/PATH]` -> (host, port, path); anything else is a one-line UserError."""
    m = _URL.match(url.strip())
    if not m or not 0 <= int(m.group(2)) < 65536:  # 0 = any free port
        raise UserError(f"{what} {url!r}: expected http://HOST:PORT/PATH (an MJPEG stream this simulator serves)")
    return m.group(1), int(m.group(2)), m.group(3) or "/"


class _Frames:
    """The newest encoded frame and a condition that wakes the client threads."""

    def __init__(self) -> None:
        self.cond = threading.Condition()
        self.jpeg: bytes | None = None
        self.seq = 0
        self.closed = False


class CameraStreamServer:
    def __init__(self, url: str, quality: int = 90) -> None:
        host, port, path = parse_camera_url(url)
        self.quality = int(quality)
        self.frames = _Frames()
        self.path = path
        frames = self.frames

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args) -> None:  # no per-request noise on stderr
                pass

            def do_GET(self) -> None:  # noqa: N802 (http.server's naming)
                if self.path.split("?")[0] != path:
                    self.send_error(404, "no such stream")
                    return
                self.send_response(200)
                self.send_header("Content-Type", f"multipart/x-mixed-replace; boundary={BOUNDARY}")
                self.send_header("Cache-Control", "no-cache")
                self.end_headers()
                seen = 0
                try:
                    while True:
                        with frames.cond:
                            frames.cond.wait_for(lambda: frames.seq != seen or frames.closed, timeout=1.0)
                            if frames.closed:
                                return
                            if frames.seq == seen:
                                continue
                            jpeg, seen = frames.jpeg, frames.seq
                        head = (
                            f"--{BOUNDARY}\r\nContent-Type: image/jpeg\r\nContent-Length: {len(jpeg)}\r\n\r\n"
                        ).encode()
                        self.wfile.write(head + jpeg + b"\r\n")
                        self.wfile.flush()
                except (BrokenPipeError, ConnectionResetError, TimeoutError):
                    return

        try:
            self.httpd = ThreadingHTTPServer((host, port), Handler)
        except OSError as exc:
            raise UserError(f"--camera-url {url}: cannot listen ({exc.strerror or exc})") from None
        self.httpd.daemon_threads = True
        self.port = self.httpd.server_address[1]
        self.url = f"http://{host}:{self.port}{path}"
        self._thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.1}, daemon=True)
        self._thread.start()
        self.published = 0
        self.encode_s = 0.0

    def publish(self, frame: np.ndarray) -> None:
        """Encode one frame (grey or BGR uint8) and hand it to every connected client."""
        import cv2

        t0 = time.perf_counter()
        ok, buf = cv2.imencode(".jpg", frame, [cv2.IMWRITE_JPEG_QUALITY, self.quality])
        self.encode_s += time.perf_counter() - t0
        if not ok:
            return
        with self.frames.cond:
            self.frames.jpeg = buf.tobytes()
            self.frames.seq += 1
            self.frames.cond.notify_all()
        self.published += 1

    def close(self) -> None:
        with self.frames.cond:
            self.frames.closed = True
            self.frames.cond.notify_all()
        self.httpd.shutdown()
        self.httpd.server_close()
