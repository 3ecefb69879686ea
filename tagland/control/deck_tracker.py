"""Observations -> the deck estimate: vehicle history, latency, board measurement, estimator, hint.

    tracker.observe(obs)  # every step: the vehicle's states; a new frame's board pose; a hint
    tracker.estimate(t)   # the deck predicted to t (world NED), or None

The frame's stamp (`Observation.capture_time`) is taken as its arrival time: the frame was captured
`latency_s` earlier, estimated online (tagland.control.latency) or fixed by the configuration. The
board pose is put into the world with the vehicle's state at that capture time, interpolated from
the history (tagland.control.deck_measurement); without a history the newest state stands in.
Pure: everything comes from the Observation.
"""

from __future__ import annotations

import dataclasses
import math

from tagland.config.deck import EstimatorConfig
from tagland.control.deck_estimator import DeckEstimate, DeckEstimator, DeckMeasurement
from tagland.control.deck_measurement import Pose, VehicleTrack, board_measurement
from tagland.control.latency import LatencyEstimator
from tagland.types import Observation, VehicleState


class DeckTracker:
    def __init__(self, cfg: EstimatorConfig) -> None:
        self.cfg = cfg
        self.track = VehicleTrack(cfg.history_s, cfg.position_smoothing_s, cfg.position_jump_m)
        self.filter = DeckEstimator(cfg)
        self.latency = LatencyEstimator(cfg)
        self.reset()

    def reset(self) -> None:
        self.track.reset()
        self.filter.reset()
        self.latency.reset()
        self.last_frame_t: float | None = None  # stamp (arrival) of the newest accepted frame
        self._hint_t: float | None = None

    @property
    def latency_s(self) -> float:
        if self.cfg.latency == "fixed":
            return self.cfg.latency_s
        est = self.latency.estimate_s
        return self.cfg.latency_s if est is None else est

    def vehicle_now(self, t: float) -> Pose | None:
        """The vehicle at t from its newest state (extrapolated briefly), or the newest state itself."""
        return self.track.at(t) or self.track.newest

    def observe_vehicle(self, obs: Observation, t: float) -> None:
        """The history and the current state; a state without a time is taken as of t (the pilot's clock)."""
        hist = getattr(obs, "vehicle_history", ()) or ()
        veh = getattr(obs, "vehicle", None)
        if isinstance(veh, VehicleState) and veh.time_s is None:
            veh = dataclasses.replace(veh, time_s=t)
        try:
            self.track.add(tuple(hist) + ((veh,) if veh is not None else ()))
        except TypeError:
            pass

    def observe_frame(self, obs: Observation, stamp: float) -> bool:
        """A new frame that carries a board pose: fuse it; True if the estimator accepted it."""
        bp = obs.board_pose
        if bp is None:
            return False
        if self.cfg.latency == "estimate":
            self.latency.add(stamp, bp.t, self.track.arrays())
        capture = stamp - self.latency_s
        pose = self.track.at(capture)
        if pose is None:
            pose = self.track.newest  # no history that far back: the newest state stands in
            if pose is None:
                return False
            pose = Pose(capture, pose.position_ned, pose.velocity_ned, pose.roll, pose.pitch, pose.yaw)
        m = board_measurement(bp, pose, self.cfg)
        if m is None:
            return False
        ok = self.filter.update(m)
        if ok:  # freshness counts from the stamp: a frame is as new as its arrival, whatever the latency
            self.last_frame_t = stamp if self.last_frame_t is None else max(self.last_frame_t, stamp)
        return ok

    def observe_hint(self, t: float, position_ne, velocity_ne, sigma_m: float, sigma_m_s: float) -> bool:
        """A rover's own position/velocity (GNSS over a link), world NED, at time t: fused when it is new."""
        try:
            t = float(t)
        except (TypeError, ValueError):
            return False
        if not math.isfinite(t) or (self._hint_t is not None and t <= self._hint_t):
            return False
        self._hint_t = t
        pos = None if position_ne is None else (position_ne[0], position_ne[1], math.nan)
        m = DeckMeasurement(t=t, position_ned=pos, position_sigma_m=(sigma_m, sigma_m, 1.0), velocity_ne=velocity_ne,
                            velocity_sigma_m_s=sigma_m_s, source="hint")
        return self.filter.update(m)

    def hint_age(self, t: float) -> float:
        """Seconds since the newest hint's time (inf: none yet)."""
        return math.inf if self._hint_t is None else t - self._hint_t

    def estimate(self, t: float) -> DeckEstimate | None:
        return self.filter.predict(t)
