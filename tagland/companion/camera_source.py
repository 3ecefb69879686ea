"""Where `tagland fly` gets its frames: a camera device, a video file, or a network stream URL.

`CameraSource.open(spec)` checks that the source opens and yields a first frame within a
timeout (a bad source is a one-line UserError, raised before anything is armed), then a reader
thread keeps only the newest frame: a consumer slower than the camera skips frames instead of
working on ever older ones (latency stays one frame). Video files play at their own frame rate,
as a camera would deliver them. Frames are grey uint8 (the detector's input), stamped with the
`time.monotonic()` at which they arrived. A stream URL that refuses connections is retried until
the timeout (its server may still be starting).
"""

from __future__ import annotations

import contextlib
import os
import re
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tagland.errors import UserError

_URL = re.compile(r"^(https?|rtsp|rtmp|udp|tcp|rtp|srt)://\S+$")


@contextlib.contextmanager
def _low_latency_demuxing():
    """FFmpeg's low-latency options for a live stream, only while its capture is created.

    OpenCV reads OPENCV_FFMPEG_CAPTURE_OPTIONS when a capture opens; left set, it would make later
    captures of ordinary video files in the same process drop frames.
    """
    key = "OPENCV_FFMPEG_CAPTURE_OPTIONS"
    saved = os.environ.get(key)
    os.environ[key] = saved or "fflags;nobuffer|flags;low_delay"
    try:
        yield
    finally:
        if saved is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = saved


@dataclass(frozen=True)
class Frame:
    image: np.ndarray  # grey uint8, HxW
    index: int  # frames read from the source so far (gaps = frames skipped by the consumer)
    received_mono: float  # time.monotonic() when the reader got it


def classify(spec: str) -> tuple[str, object]:
    """('device', int | path) | ('file', path) | ('url', url); UserError for anything else."""
    s = spec.strip()
    if re.fullmatch(r"\d{1,3}", s):
        return "device", int(s)
    if re.fullmatch(r"/dev/video\d+", s):
        return "device", s
    if _URL.match(s):
        return "url", s
    if "://" in s:
        raise UserError(f"--camera {spec!r}: unsupported URL scheme (use http, rtsp, udp, tcp, rtp or srt)")
    p = Path(s)
    if not p.exists():
        raise UserError(f"--camera {spec}: no such camera device, file or URL")
    if p.is_dir():
        raise UserError(f"--camera {spec}: is a directory, not a video")
    return "file", str(p)


class CameraSource:
    def __init__(self, spec: str, cap, kind: str, first: np.ndarray) -> None:
        import cv2

        self.spec = spec
        self.kind = kind
        self._cap = cap
        self._cond = threading.Condition()
        self._frame: Frame | None = None
        self._returned = -1
        self.ended = False
        self.frames_read = 0
        fps = cap.get(cv2.CAP_PROP_FPS) if kind == "file" else 0.0
        self._period = 1.0 / fps if fps and 1.0 <= fps <= 240.0 else (1.0 / 30.0 if kind == "file" else 0.0)
        self._stop = threading.Event()
        self._push(first)
        self._thread = threading.Thread(target=self._run, name="camera-reader", daemon=True)
        self._thread.start()

    @classmethod
    def open(cls, spec: str, timeout_s: float = 5.0) -> "CameraSource":
        kind, target = classify(spec)
        # FFmpeg's own log lines ("Connection refused", "Stream ends prematurely") would break the
        # one-line error contract; our messages say what went wrong.
        os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "0")
        result: dict = {}

        deadline = time.monotonic() + timeout_s

        def opener() -> None:
            import cv2

            # OpenCV's own log ("Camera index out of range" from a probed backend) likewise; it is
            # process-wide, so it is lowered only while opening
            level = cv2.utils.logging.getLogLevel()
            cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)
            try:
                _open(cv2)
            finally:
                cv2.utils.logging.setLogLevel(level)

        def _open(cv2) -> None:
            while True:
                try:
                    if kind == "url":
                        with _low_latency_demuxing():
                            cap = cv2.VideoCapture(target)
                    else:
                        cap = cv2.VideoCapture(target) if kind != "device" else cv2.VideoCapture(target, cv2.CAP_ANY)
                    ok = cap.isOpened()
                    first = cap.read()[1] if ok else None
                    result["cap"], result["ok"], result["first"] = cap, ok, first
                except cv2.error as exc:  # pragma: no cover (backend-specific)
                    result["error"] = str(exc).splitlines()[0]
                    return
                # a stream whose server is still starting (a simulator building its world): try again
                if ok or kind != "url" or time.monotonic() + 0.25 >= deadline:
                    return
                cap.release()
                time.sleep(0.25)

        th = threading.Thread(target=opener, name="camera-open", daemon=True)
        th.start()
        th.join(timeout_s)
        if th.is_alive():
            raise UserError(f"--camera {spec}: no frame within {timeout_s:g} s")
        if "error" in result:
            raise UserError(f"--camera {spec}: cannot open ({result['error']})")
        if not result.get("ok"):
            what = {"url": f"stream (nothing serving it for {timeout_s:g} s?)", "device": "camera device",
                    "file": "video"}[kind]
            raise UserError(f"--camera {spec}: cannot open as a {what}")
        if result.get("first") is None:
            result["cap"].release()
            raise UserError(f"--camera {spec}: opened but gave no frame (not a video, or an empty one)")
        return cls(spec, result["cap"], kind, result["first"])

    # ---- reader thread ----------------------------------------------------------------------

    def _push(self, img: np.ndarray) -> None:
        import cv2

        grey = img if img.ndim == 2 else cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
        with self._cond:
            self.frames_read += 1
            self._frame = Frame(np.ascontiguousarray(grey), self.frames_read, time.monotonic())
            self._cond.notify_all()

    def _run(self) -> None:
        next_t = time.monotonic() + self._period
        while not self._stop.is_set():
            ok, img = self._cap.read()
            if not ok or img is None:
                with self._cond:
                    self.ended = True
                    self._cond.notify_all()
                return
            if self._period > 0.0:  # a file: deliver at its frame rate
                delay = next_t - time.monotonic()
                if delay > 0:
                    self._stop.wait(delay)
                next_t = max(next_t + self._period, time.monotonic() - self._period)
            self._push(img)

    # ---- consumer side ----------------------------------------------------------------------

    def latest(self) -> Frame | None:
        with self._cond:
            return self._frame

    def read(self, timeout_s: float = 1.0) -> Frame | None:
        """The newest frame not returned before; None if none arrives within the timeout or the source ended."""
        with self._cond:
            self._cond.wait_for(
                lambda: (self._frame is not None and self._frame.index != self._returned) or self.ended, timeout_s
            )
            if self._frame is None or self._frame.index == self._returned:
                return None
            self._returned = self._frame.index
            return self._frame

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        if not self._thread.is_alive():
            self._cap.release()
