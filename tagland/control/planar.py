"""The pilot's point-mass model of the vehicle, shared by its laws: gravity, and tilt <-> acceleration.

A multirotor that holds its height accelerates horizontally by g tan(tilt) in the direction it
leans. Frames: the heading frame (f forward, r right, level, along the vehicle's yaw) for (af, ar);
world NED for (a_n, a_e). Pitch is body FRD (nose up positive), so leaning forward is negative pitch.
"""

from __future__ import annotations

import math

from tagland.frames import heading_to_ned

G = 9.81  # m/s^2: the pilot's gravity (the simulator's physics has its own, HexacopterParams.gravity)


def clamp(x: float, lim: float) -> float:
    return min(max(x, -lim), lim)


def clamp_norm(a: float, b: float, lim: float) -> tuple[float, float]:
    """(a, b) scaled down to length lim if longer."""
    n = math.hypot(a, b)
    return (a, b) if n <= lim or n == 0.0 else (a * lim / n, b * lim / n)


def accel_of_tilt_deg(tilt_deg: float) -> float:
    """The horizontal acceleration a lean of tilt_deg gives while the height is held, m/s^2."""
    return G * math.tan(math.radians(tilt_deg))


def tilt_deg_for_accel(a: float) -> float:
    """The lean, deg, whose push is a horizontal acceleration of magnitude `a` while the height is held."""
    return math.degrees(math.atan(a / G))


def bounded_accel(af: float, ar: float, max_tilt_deg: float) -> tuple[float, float]:
    """A heading-frame acceleration clamped to what max_tilt_deg gives; a non-finite one becomes none."""
    if not (math.isfinite(af) and math.isfinite(ar)):
        return 0.0, 0.0
    return clamp_norm(af, ar, accel_of_tilt_deg(max_tilt_deg))


def tilt_deg_of_accel(af: float, ar: float) -> tuple[float, float]:
    """Heading-frame acceleration -> (pitch_deg, roll_deg) that gives it (nose down accelerates forward)."""
    return -math.degrees(math.atan(af / G)), math.degrees(math.atan(ar / G))


def tilt_accel_ned(roll: float, pitch: float, yaw: float) -> tuple[float, float]:
    """Horizontal acceleration (NED) the thrust gives at this attitude (radians) when it holds the height."""
    cp = max(math.cos(pitch), 0.5)
    return heading_to_ned(-G * math.tan(clamp(pitch, 1.2)), G * math.tan(clamp(roll, 1.2)) / cp, yaw)
