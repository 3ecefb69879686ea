"""The push of the air on the vehicle now (world NED, m/s^2): a disturbance observer on its own history.

The vehicle is a point mass with linear drag (tagland.control.pursuit): dv/dt = g tan(tilt) - k v + d,
with d the wind's push (k x the wind) and anything else the model leaves out. Every pilot step gives
the attitude (hence g tan(tilt), tilt_accel_ned) and the velocity, so

    d = dv/dt - g tan(tilt) + k v

over the step, the tilt and the velocity taken at the step's middle (the velocity difference is the
mean acceleration over it), low-passed with `tau_s`. Given the vertical speed, g tan(tilt) is what the
lean really gives while descending (tagland.control.deck_descent.lean_push, with the step's mean descent
and its vertical acceleration, kept in `vz` and `a_down` for the law): the law asks for that loss itself,
and read as a push of the air it was fed forward twice. The drag and wind fit (DragFit) forgets over
20 s and holds the steady wind; this follows a gust (the simulator's correlate over ~2 s) within a
few tenths of a second, so the law can lean into it before the gust carries the vehicle off the
deck. Its sign: the law asks for a = ... - d, i.e. what it returns is the acceleration that cancels
the push (the same sign as DragFit.b, y = g tan(tilt) - dv/dt = k v + b). Pure; bounded.
"""

from __future__ import annotations

import math

from tagland.control.deck_descent import lean_push
from tagland.control.planar import tilt_accel_ned

_MAX_DT = 0.5  # longer gaps restart the observer
_MAX_SPEED = 50.0  # m/s
_MAX_ACCEL = 100.0  # m/s^2


class DisturbanceObserver:
    def __init__(self, tau_s: float, max_m_s2: float) -> None:
        self.tau = tau_s
        self.max = max_m_s2
        self.reset()

    def reset(self) -> None:
        self._last: tuple[float, ...] | None = None  # (t, vn, ve, tn, te, vd): tn, te the tilt map's push, NED
        self.value: tuple[float, float] | None = None  # the tilt acceleration that cancels the push, NED
        self.vz = 0.0  # the last step's mean descent, m/s (down positive)
        self.a_down = 0.0  # ... and its downward acceleration, m/s^2

    def update(self, t: float, vn: float, ve: float, roll: float, pitch: float, yaw: float, k: float,
               vd: float | None = None) -> None:
        vals = (t, vn, ve, roll, pitch, yaw, k)
        if not all(isinstance(x, (int, float)) and math.isfinite(x) for x in vals):
            return
        vd = min(max(vd, -_MAX_SPEED), _MAX_SPEED) if isinstance(vd, (int, float)) and math.isfinite(vd) else 0.0
        vn, ve = min(max(vn, -_MAX_SPEED), _MAX_SPEED), min(max(ve, -_MAX_SPEED), _MAX_SPEED)
        tn, te = tilt_accel_ned(roll, pitch, yaw)
        last, self._last = self._last, (t, vn, ve, tn, te, vd)
        if last is None or not (1e-3 < t - last[0] <= _MAX_DT):
            self.value, self.vz, self.a_down = None, 0.0, 0.0
            return
        dt = t - last[0]
        an = min(max((vn - last[1]) / dt, -_MAX_ACCEL), _MAX_ACCEL)
        ae = min(max((ve - last[2]) / dt, -_MAX_ACCEL), _MAX_ACCEL)
        self.vz = 0.5 * (vd + last[5])
        self.a_down = min(max((vd - last[5]) / dt, -_MAX_ACCEL), _MAX_ACCEL)
        pn, pe = lean_push(0.5 * (tn + last[3]), 0.5 * (te + last[4]), k, self.vz, self.a_down)
        rn = pn - k * 0.5 * (vn + last[1]) - an  # what the lean gives less the drag, less what the vehicle did
        re = pe - k * 0.5 * (ve + last[2]) - ae
        if self.value is None:
            dn, de = rn, re
        else:
            a = dt / (self.tau + dt)
            dn, de = self.value[0] + a * (rn - self.value[0]), self.value[1] + a * (re - self.value[1])
        n = math.hypot(dn, de)
        if n > self.max:
            dn, de = dn * self.max / n, de * self.max / n
        self.value = (dn, de)
