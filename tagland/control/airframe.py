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


def tip_share(a: AirframeConfig, roll: float, pitch: float, v_forward: float, v_right: float, v_down: float,
              gravity: float = 9.81) -> float:
    """The share of the energy that tips the vehicle over a skid that a contact now would give it (>= 1: it tips).

    Leaning `roll`/`pitch` (rad, body FRD), the low skid (or the skids' low ends) meets the deck first and grips;
    the body turns about that edge with the angular momentum the vehicle brings (its velocity over the deck in
    the heading frame, m/s: the slide and the descent `v_down`, about the edge). Falling to level and on, it
    tips over the far edge (or straight on over the near one) once that rotation's energy lifts the centre of
    mass over an edge: 1/2 (R^2 + k^2) w^2 >= g R (1 - cos(alpha - lean)), R the centre of mass's distance from
    the edge, alpha its angle from the vertical when level. Every turn taken whole (no loss at the far skid's
    impact), per axis (roll across the skids, pitch along them); the larger share. A lean past alpha: inf."""
    vals = (roll, pitch, v_forward, v_right, v_down)
    if not all(math.isfinite(x) for x in vals):
        return math.inf
    cx, cz = a.com_flu_m
    h = cz - a.skid_bottom_z_m  # the centre of mass above the skids' bottom
    k2 = a.gyration_m ** 2
    # across: right side down (roll > 0) meets on the right skid, a slide left (towards the far skid) turns it on
    right_low = roll > 0.0 or (roll == 0.0 and v_right >= 0.0)
    axes = ((a.skid_y_m, abs(roll), -v_right if right_low else v_right),)
    # along: nose down (pitch < 0) meets on the skids' front ends, a slide backwards turns it on
    front_low = pitch < 0.0 or (pitch == 0.0 and v_forward >= 0.0)
    axes += ((a.skid_front_x_m - cx, abs(pitch), -v_forward) if front_low else
             (cx - a.skid_rear_x_m, abs(pitch), v_forward),)
    worst = 0.0
    for base, lean, v_in in axes:
        if base <= 0.0 or h <= 0.0:
            return math.inf
        r, beta = math.hypot(base, h), math.atan2(base, h) - lean
        if beta <= 0.0:
            return math.inf
        spin = (r * math.cos(beta) * v_in + r * math.sin(beta) * max(v_down, 0.0)) / (r * r + k2)  # rad/s
        need = gravity * r * (1.0 - math.cos(beta))
        worst = max(worst, 0.5 * (r * r + k2) * spin * spin / need)
    return worst
