"""Input hygiene and output limits: whatever comes in, what goes out is finite and bounded.

In: a detection is usable only if its numbers are finite, its centre lies in the frame, its width
is positive and (optionally) its id is the board's; a frame is usable only if its capture time is
finite, not older than `max_observation_age_s`, not from the future (beyond a tolerance), and newer
than the last frame used (out-of-order frames are ignored; the same frame again brings nothing new).
Out: attitude setpoints are clamped to +-max tilt, yaw wrapped to [-pi, pi], thrust to its limits;
anything non-finite becomes level / hover.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tagland.config.pilot import PilotConfig
from tagland.types import AttitudeSetpoint, Detection, Observation, Setpoint, TakeoffSetpoint, VehicleState


@dataclass(frozen=True)
class CleanVehicle:
    """VehicleState with every number checked: None = unknown."""

    roll: float
    pitch: float
    yaw: float | None
    vz: float | None  # downward speed, m/s (NED)
    vn: float | None
    ve: float | None
    altitude_m: float | None
    armed: bool
    landed: bool
    mode: str


def _finite(x) -> float | None:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def clean_vehicle(vs: VehicleState | None) -> CleanVehicle:
    if vs is None:
        return CleanVehicle(0.0, 0.0, None, None, None, None, None, False, True, "unknown")
    try:
        vn, ve, vd = (_finite(v) for v in vs.velocity_ned)
    except (TypeError, ValueError):
        vn = ve = vd = None
    mode = getattr(vs.mode, "value", vs.mode)
    return CleanVehicle(
        roll=_finite(vs.roll) or 0.0,
        pitch=_finite(vs.pitch) or 0.0,
        yaw=_finite(vs.yaw),
        vz=vd, vn=vn, ve=ve,
        altitude_m=_finite(vs.altitude_m),
        armed=bool(vs.armed),
        landed=bool(vs.landed),
        mode=str(mode),
    )


def image_size(obs: Observation) -> tuple[int, int] | None:
    try:
        w, h = (int(v) for v in obs.image_size)
    except (TypeError, ValueError, OverflowError):
        return None
    return (w, h) if 1 <= w <= 100_000 and 1 <= h <= 100_000 else None


def usable_detection(det: Detection, size: tuple[int, int], cfg: PilotConfig) -> bool:
    ids = cfg.safety.accept_tag_ids
    if ids is not None and det.tag_id not in ids:
        return False
    try:
        x, y = (float(v) for v in det.center)
        pw = float(det.pixel_width)
    except (TypeError, ValueError):
        return False
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(pw)) or pw <= 0.0:
        return False
    w, h = size
    return -0.5 <= x <= w - 0.5 and -0.5 <= y <= h - 0.5


def fresh_frame(obs: Observation, t: float, last_capture: float | None, cfg: PilotConfig) -> bool:
    """True if `obs` is a new, usable frame at pilot time t."""
    ct = _finite(obs.capture_time)
    if ct is None:
        return False
    if t - ct > cfg.safety.max_observation_age_s or ct - t > cfg.safety.future_tolerance_s:
        return False
    return last_capture is None or ct > last_capture


def wrap_pi(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def bound(sp: Setpoint, cfg: PilotConfig) -> Setpoint:
    """The last gate before a setpoint leaves the pilot."""
    if isinstance(sp, AttitudeSetpoint):
        lim = math.radians(cfg.grid.max_tilt_deg)
        th = cfg.thrust

        def ang(a: float) -> float:
            return min(max(a, -lim), lim) if math.isfinite(a) else 0.0

        thrust = sp.thrust if math.isfinite(sp.thrust) else th.hover_thrust
        yaw = wrap_pi(sp.yaw) if math.isfinite(sp.yaw) else 0.0
        return AttitudeSetpoint(ang(sp.roll), ang(sp.pitch), yaw, min(max(thrust, th.min_thrust), th.max_thrust))
    if isinstance(sp, TakeoffSetpoint) and not math.isfinite(sp.altitude_m):
        return TakeoffSetpoint(cfg.mission.takeoff_altitude_m)
    return sp
