"""What the airframe can touch down with: the tilt beyond which the body, not the skids, meets the deck.

Body FLU frame, metres (`AirframeConfig`: the Typhoon H480's skids and body box). Rolled by phi, a
point (y, z) of the body sits at height z cos(phi) - |y| sin(phi) along the deck's normal on the
side that goes down; the low skid's bottom edge is (skid_y, skid_bottom_z), the body box's lower
edge (body_half_y, -body_half_z). They are level when
    (body_z - skid_bottom) cos(phi) = (body_y - skid_y) sin(phi),
so tan(phi) = (skid depth below the body) / (how far the body sticks out past the skid). Pitched,
the same with the skids' ends and the box's front and rear faces. The limit is the smaller of the
two, less the configured margin.
"""

from __future__ import annotations

import math

from tagland.config.deck import AirframeConfig


def contact_angles_deg(a: AirframeConfig) -> tuple[float, float]:
    """(roll, pitch) in degrees at which the body's lower edge reaches the skids' bottom plane."""
    hx, hy, hz = a.body_half_m
    depth = -a.skid_bottom_z_m - hz  # how far the skids' bottom lies below the body's
    if depth <= 0.0:
        return 0.0, 0.0
    out_y = hy - a.skid_y_m
    out_x = min(hx - a.skid_front_x_m, hx + a.skid_rear_x_m)
    roll = 90.0 if out_y <= 0.0 else math.degrees(math.atan2(depth, out_y))
    pitch = 90.0 if out_x <= 0.0 else math.degrees(math.atan2(depth, out_x))
    return roll, pitch


def touchdown_tilt_limit_deg(a: AirframeConfig) -> float:
    return max(min(contact_angles_deg(a)) - a.tilt_margin_deg, 0.0)
