"""The vision link between the camera and the pilot: latency, jitter, lost frames, camera faults.

Frame k is captured at true time c_k (30 Hz). The link decides, per frame, from the seed:
- its arrival stamp a_k = max(c_k + L_k, a_{k-1}), L_k = max(0, latency + latency_jitter * N(0, 1)):
  the camera driver delivers frames in order, so a late frame holds back the next one (with a
  jitter near the frame period, 33 ms, the delivered latencies' mean rises by up to a quarter of
  the jitter and their spread falls by up to 15 %; measured in tests/world/test_vision_link.py).
  `Observation.capture_time` is this stamp (what a driver reports); the true capture time and the
  latency a_k - c_k (of the content, so it grows during a freeze) go to telemetry only;
- whether its detections are lost (`dropout`, the long-run fraction): independently per frame,
  or with `dropout_burst_s` > 0 in bursts (a two-state Gilbert chain whose lost runs last
  `dropout_burst_s` on average);
- camera faults at capture time: `camera_blackout` frames never arrive; during `camera_freeze`
  every frame carries the content of the last frame captured before the freeze (fresh stamps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LinkFrame:
    k: int  # frame index (capture order)
    capture_t: float  # true capture time of the content (the frozen frame's during a freeze)
    stamp: float  # arrival stamp: what the pilot sees as the capture time
    content: int  # which frame's image is delivered (k, or the frozen one)
    lost: bool  # its detections are lost (dropout)
    arrives: bool  # False during a blackout

    @property
    def latency(self) -> float:
        return self.stamp - self.capture_t


class VisionLink:
    def __init__(self, sc, frame_period: float, faults=None):
        self.sc, self.period, self.faults = sc, frame_period, faults
        self._lat_rng = np.random.default_rng([sc.seed, 3])
        self._drop_rng = np.random.default_rng([sc.seed, 2])
        self._last_stamp = -math.inf
        self._bad = False
        self._frozen: LinkFrame | None = None
        self._last: LinkFrame | None = None
        self.frames = self.lost = self.blacked_out = self.frozen = 0
        self._lat_sum = self._lat_sq = 0.0
        self.latency_max = 0.0
        if sc.dropout_burst_s > 0.0 and sc.dropout > 0.0:
            self._p_recover = min(1.0, frame_period / sc.dropout_burst_s)
            self._p_fail = min(1.0, sc.dropout * self._p_recover / (1.0 - sc.dropout))

    def frame(self, k: int, capture_t: float) -> LinkFrame:
        """Decide frame k's fate (call once per frame, in order)."""
        sc = self.sc
        lat = sc.latency
        if sc.latency_jitter > 0.0:
            lat = max(0.0, lat + sc.latency_jitter * float(self._lat_rng.standard_normal()))
        stamp = max(capture_t + lat, self._last_stamp)
        self._last_stamp = stamp
        lost = self._lost()
        kinds = self.faults.kinds_at(capture_t) if self.faults is not None else ()
        if "camera_freeze" in kinds and self._last is not None:
            src = self._frozen or self._last
            self._frozen = src
            f = LinkFrame(k, src.capture_t, stamp, src.content, lost, "camera_blackout" not in kinds)
            self.frozen += 1
        else:
            self._frozen = None
            f = LinkFrame(k, capture_t, stamp, k, lost, "camera_blackout" not in kinds)
        if f.arrives:
            self._last = f
            self.frames += 1
            self.lost += f.lost
            self._lat_sum += f.latency
            self._lat_sq += f.latency * f.latency
            self.latency_max = max(self.latency_max, f.latency)
        else:
            self.blacked_out += 1
        return f

    def _lost(self) -> bool:
        sc = self.sc
        if sc.dropout <= 0.0:
            return False
        if sc.dropout_burst_s <= 0.0:
            return bool(self._drop_rng.random() < sc.dropout)
        u = self._drop_rng.random()
        self._bad = (u >= self._p_recover) if self._bad else (u < self._p_fail)
        return self._bad

    def summary(self) -> dict:
        n = max(self.frames, 1)
        mean = self._lat_sum / n
        return {
            "frames_delivered": self.frames, "frames_lost": self.lost, "frames_blacked_out": self.blacked_out,
            "frames_frozen": self.frozen, "latency_mean_s": round(mean, 4),
            "latency_std_s": round(math.sqrt(max(self._lat_sq / n - mean * mean, 0.0)), 4),
            "latency_max_s": round(self.latency_max, 4),
        }
