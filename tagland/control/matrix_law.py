"""The matrix law (paper eq. 8-10, Figures 4-5): the aim point's cell -> pitch and roll commands.

Signs (body FRD in world NED, positive pitch = nose up, positive roll = right wing down; the
gimbal camera looks down with image up = body forward, image right = body right):

- a target ABOVE the image centre (row j < centre) is ahead of the vehicle -> fly forward ->
  nose down -> pitch NEGATIVE; below the centre -> pitch positive;
- a target RIGHT of the centre (column i > centre) -> roll POSITIVE (accelerates right).

So pitch follows the row j and roll the column i (the paper writes i in both equations; its own
sign is its own: Figure 4 prints +0.6 for the top row, our pitch there is -max).

Scaling of the two profiles -- both are "level x scale", with the level a function of the cell's
offset from the centre:

- ``linear`` (eq. 9-10): level = offset / (N-1), i.e. 0, .1, .2, .3, .4, .5 for N = 11, times eq. 8's
  60 deg -> 0..30 deg;
- ``table`` (Figure 4): levels 0, .1, .2, .3, .4, .6 from the centre out.

Taken literally (x 60 deg) the table asks 36 deg at the edge, more than the 30 deg the paper says
is its maximum (section 5, Figure 11); clamping it to 30 deg would make it identical to eq. 9 in
every cell, i.e. erase the profile. So each profile is normalised to its own edge level and scaled
to `max_tilt_deg`: command = level / edge_level x max_tilt. At the default 30 deg the linear profile
is exactly eq. 9-10 (6 deg per cell) and the table gives 0, 5, 10, 15, 20, 30 deg: the same edge
command, a softer centre and a jump at the edge -- the shape of Figure 4. Both profiles mean the
same thing by --max-tilt (the edge command), so they compare like for like.

For N other than 11 the table is read on the relative offset (offset / half-span), linearly
interpolated between Figure 4's points; even N needs the 'between' centre rule (no cell is the
centre, every offset is a half-integer).
"""

from __future__ import annotations

import math

import numpy as np

# Figure 4's levels at relative offsets 0, 0.2, ..., 1.0 from the centre (N = 11: one per cell).
TABLE_LEVELS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.6)
_TABLE_X = tuple(k / (len(TABLE_LEVELS) - 1) for k in range(len(TABLE_LEVELS)))
PROFILES = ("linear", "table")
CENTER_RULES = ("odd", "between")


def _check(size: int, profile: str, max_tilt_deg: float, center_rule: str) -> None:
    if not isinstance(size, int) or size < 1:
        raise ValueError(f"size: must be an integer >= 1, got {size!r}")
    if profile not in PROFILES:
        raise ValueError(f"profile: must be one of {PROFILES}, got {profile!r}")
    if center_rule not in CENTER_RULES:
        raise ValueError(f"center_rule: must be one of {CENTER_RULES}, got {center_rule!r}")
    if size % 2 == 0 and center_rule == "odd":
        raise ValueError(f"size: even N ({size}) has no centre cell; use center_rule='between'")
    if not (math.isfinite(max_tilt_deg) and 0.0 < max_tilt_deg < 90.0):
        raise ValueError(f"max_tilt_deg: must be in (0, 90), got {max_tilt_deg!r}")


def axis_command(k: int, *, size: int = 11, profile: str = "linear", max_tilt_deg: float = 30.0,
                 center_rule: str = "odd") -> float:
    """Signed command (deg) for index k along one axis: negative left of / above the centre."""
    _check(size, profile, max_tilt_deg, center_rule)
    if size == 1:
        return 0.0
    k = min(max(int(k), 0), size - 1)  # out-of-range cells saturate at the edge
    half = (size - 1) / 2.0
    rel = (k - half) / half  # -1 at the first cell, +1 at the last
    if profile == "linear":
        level = abs(rel)
    else:
        level = float(np.interp(abs(rel), _TABLE_X, TABLE_LEVELS)) / TABLE_LEVELS[-1]
    return math.copysign(level * max_tilt_deg, rel) if level else 0.0


def command_for_cell(i: int, j: int, *, size: int = 11, profile: str = "linear", max_tilt_deg: float = 30.0,
                     center_rule: str = "odd") -> tuple[float, float]:
    """(pitch_deg, roll_deg) for the aim point in cell (i column, j row). See the module doc for signs."""
    kw = dict(size=size, profile=profile, max_tilt_deg=max_tilt_deg, center_rule=center_rule)
    pitch = axis_command(j, **kw)  # target below centre (j large) = behind: nose up, positive
    roll = axis_command(i, **kw)  # target right of centre (i large): right wing down, positive
    return pitch, roll


def command_table(*, size: int = 11, profile: str = "linear", max_tilt_deg: float = 30.0,
                  center_rule: str = "odd") -> list[dict]:
    """Every cell's command, rows j outer, columns i inner: [{"i", "j", "pitch_deg", "roll_deg"}]."""
    kw = dict(size=size, profile=profile, max_tilt_deg=max_tilt_deg, center_rule=center_rule)
    pitch = [axis_command(j, **kw) for j in range(size)]
    roll = [axis_command(i, **kw) for i in range(size)]
    return [{"i": i, "j": j, "pitch_deg": pitch[j], "roll_deg": roll[i]} for j in range(size) for i in range(size)]
