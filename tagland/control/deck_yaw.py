"""The deck law's yaw setpoint: towards the deck's heading (skids along the deck), in bounded steps.

The autopilot tilts in the frame of the yaw it is sent: a setpoint far from the vehicle's yaw (150
deg at an acquisition) would carry the tilt round with the turn, off towards nowhere, so the
setpoint leads the vehicle's yaw by at most `yaw_step_max_deg`. An uncertain heading holds the yaw.

With `yaw_lean_axis_deg`, while keeping pace asks for a steep lean (wind), the goal turns from the
deck's heading by up to 45 deg so that the lean falls on a body axis: the airframe touches down
with 37 deg straight ahead or aside but 28 towards a corner (tagland.control.airframe). The axis is
kept until the lean is 15 deg past halfway to the next (the yaw up to 60 deg off the heading), so
the yaw does not flip between two.
`g` is the deck law's geometry of the step (DeckLaw._geometry). Pure.
"""

from __future__ import annotations

import math

from tagland.config.deck import DeckLawConfig
from tagland.control.safety import wrap_pi as _wrap

_QUARTER = math.pi / 2
_KEEP = math.radians(60.0)  # the axis is kept until the lean is this far from it (45 + 15 deg)


class DeckYaw:
    def __init__(self, cfg: DeckLawConfig) -> None:
        self.cfg = cfg
        self.reset()

    def reset(self) -> None:
        self._quarter: int | None = None  # quarters of a turn from the deck's heading to the lean's axis

    def setpoint(self, g: dict) -> float:
        yaw = g["pose"].yaw
        d = self.cfg
        if not d.yaw_align or g["est"].covariance[4, 4] > 0.2 ** 2:
            return yaw
        goal = g["est"].heading_rad
        if d.yaw_lean_axis_deg is not None and g["need"] > d.yaw_lean_axis_deg:
            goal = self._axis_goal(goal, math.atan2(g["need_ne"][1], g["need_ne"][0]))
        else:
            self._quarter = None
        step = math.radians(d.yaw_step_max_deg)
        return yaw + min(max(_wrap(goal - yaw), -step), step)

    def _axis_goal(self, heading: float, lean: float) -> float:
        """The yaw nearest `heading` that puts the world lean direction `lean` (rad from north) on a body axis."""
        off = _wrap(lean - heading)
        quarter = round(off / _QUARTER)
        if self._quarter is not None and abs(_wrap(off - self._quarter * _QUARTER)) < _KEEP:
            quarter = self._quarter
        self._quarter = quarter
        return lean - quarter * _QUARTER
