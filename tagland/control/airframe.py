"""What the airframe can touch down with: the tilt beyond which the body, not the skids, meets the deck.

Body FLU frame, metres (`AirframeConfig`: the Typhoon H480's skids and body box). Leaning by theta
towards the body direction u = (cos psi, sin psi) (psi = 0: nose down; psi = -pi/2: right side
down), a point p of the body sits at height p_z cos(theta) - (p . u) sin(theta) along the deck's
normal. The lowest skid point is the skids' bottom corner furthest along u, s = max over the
skids' ends (x front/rear, y +-skid_y) of p . u; the lowest body point the box's lower corner
furthest along u, b = max over (+-x, +-y) of p . u. They are level when
    (body_z - skid_bottom) cos(theta) = (b - s) sin(theta),
so tan(theta) = (skid depth below the body) / (how far the body sticks out past the skids along u).
Straight ahead or to the side the body sticks out 0.19 m (37 deg); towards a corner 0.27 m, so
there the body meets the deck from 28 deg. The limit is that angle less the configured margin.
"""

from __future__ import annotations

import math

from tagland.config.deck import AirframeConfig

_STEPS = 360  # the table's resolution: 1 deg of lean direction


def contact_tilt_deg(a: AirframeConfig, direction_rad: float) -> float:
    """The lean (deg) towards body direction `direction_rad` (FLU, 0 = nose down) at which the body meets the deck."""
    hx, hy, hz = a.body_half_m
    depth = -a.skid_bottom_z_m - hz  # how far the skids' bottom lies below the body's
    if depth <= 0.0:
        return 0.0
    c, s = math.cos(direction_rad), math.sin(direction_rad)
    skid = max(x * c + y * s for x in (a.skid_front_x_m, a.skid_rear_x_m) for y in (a.skid_y_m, -a.skid_y_m))
    body = max(x * c + y * s for x in (hx, -hx) for y in (hy, -hy))
    out = body - skid
    return 90.0 if out <= 0.0 else math.degrees(math.atan2(depth, out))


def contact_angles_deg(a: AirframeConfig) -> tuple[float, float]:
    """(roll, pitch) in degrees at which the body's lower edge reaches the skids' bottom plane, the smaller side."""
    roll = min(contact_tilt_deg(a, math.pi / 2), contact_tilt_deg(a, -math.pi / 2))
    pitch = min(contact_tilt_deg(a, 0.0), contact_tilt_deg(a, math.pi))
    return roll, pitch


class TouchdownTilt:
    """The touchdown tilt limit by lean direction: the contact tilt less the margin, from a 1-degree table."""

    def __init__(self, a: AirframeConfig) -> None:
        self._table = [max(contact_tilt_deg(a, 2.0 * math.pi * k / _STEPS) - a.tilt_margin_deg, 0.0)
                       for k in range(_STEPS)]
        self.worst_deg = min(self._table)

    def limit_deg(self, forward: float, right: float) -> float:
        """The limit for a lean towards the body-frame acceleration (forward, right); the worst one if it is ~0."""
        if not (math.isfinite(forward) and math.isfinite(right)) or math.hypot(forward, right) < 1e-9:
            return self.worst_deg
        k = round(math.atan2(-right, forward) / (2.0 * math.pi) * _STEPS) % _STEPS  # FRD right -> FLU left
        return self._table[k]


def touchdown_tilt_limit_deg(a: AirframeConfig) -> float:
    """The limit for the worst lean direction (towards a corner of the body)."""
    return TouchdownTilt(a).worst_deg
