"""The onboard video: H.264 (libx264, yuv420p, +faststart) through PyAV, one frame per camera frame.

Encoding is most of what a run with video costs, so the encoder is set for it: x264's `ultrafast`
preset at CRF 23 (the same quality target; per 640x480 frame about half the CPU of `superfast`
and a quarter of `veryfast`, files about 1.75x those of `superfast`: ~7 MB for a 30 s flight),
and frames converted to yuv420p (BT.601, limited range, as swscale would) by OpenCV before they
reach PyAV.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import numpy as np

PRESET = "ultrafast"
CRF = 23


class VideoWriter:
    def __init__(self, path: Path, width: int, height: int, fps: float = 30.0, crf: int = CRF, preset: str = PRESET):
        import av

        self._av = av
        self.container = av.open(str(path), mode="w", options={"movflags": "+faststart"})
        self.stream = self.container.add_stream("libx264", rate=Fraction(round(fps * 1000), 1000))
        self.stream.width, self.stream.height = width, height
        self.stream.pix_fmt = "yuv420p"
        self.stream.options = {"crf": str(crf), "preset": preset}
        self.frames = 0

    def write(self, bgr: np.ndarray) -> None:
        """One BGR (H, W, 3) or grey (H, W) uint8 frame."""
        import cv2

        if bgr.ndim == 2:
            bgr = cv2.cvtColor(bgr, cv2.COLOR_GRAY2BGR)
        yuv = cv2.cvtColor(np.ascontiguousarray(bgr), cv2.COLOR_BGR2YUV_I420)
        for packet in self.stream.encode(self._av.VideoFrame.from_ndarray(yuv, format="yuv420p")):
            self.container.mux(packet)
        self.frames += 1

    def close(self) -> None:
        for packet in self.stream.encode():
            self.container.mux(packet)
        self.container.close()
