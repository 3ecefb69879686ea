"""The push of the air on the vehicle now (world NED, m/s^2): a disturbance observer on its own history.

The vehicle is a point mass with linear drag (tagland.control.pursuit): dv/dt = g tan(tilt) - k v + d,
with d the wind's push (k x the wind) and anything else the model leaves out. Every pilot step gives
the attitude (hence g tan(tilt), tilt_accel_ned) and the velocity, so

    d = dv/dt - g tan(tilt) + k v

over the step, the tilt and the velocity taken at the step's middle (the velocity difference is the
mean acceleration over it), low-passed with `tau_s`. The drag and wind fit (DragFit) forgets over
20 s and holds the steady wind; this follows a gust (the simulator's correlate over ~2 s) within a
few tenths of a second, so the law can lean into it before the gust carries the vehicle off the
deck. Its sign: the law asks for a = ... - d, i.e. what it returns is the acceleration that cancels
the push (the same sign as DragFit.b, y = g tan(tilt) - dv/dt = k v + b). Pure; bounded.
"""

from __future__ import annotations

import math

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
        self._last: tuple[float, float, float, float, float] | None = None  # (t, vn, ve, un, ue)
        self.value: tuple[float, float] | None = None  # the tilt acceleration that cancels the push, NED

    def update(self, t: float, vn: float, ve: float, roll: float, pitch: float, yaw: float, k: float) -> None:
        vals = (t, vn, ve, roll, pitch, yaw, k)
        if not all(isinstance(x, (int, float)) and math.isfinite(x) for x in vals):
            return
        vn, ve = min(max(vn, -_MAX_SPEED), _MAX_SPEED), min(max(ve, -_MAX_SPEED), _MAX_SPEED)
        tn, te = tilt_accel_ned(roll, pitch, yaw)
        un, ue = tn - k * vn, te - k * ve  # what the tilt gives less the drag, per NED axis
        last, self._last = self._last, (t, vn, ve, un, ue)
        if last is None or not (1e-3 < t - last[0] <= _MAX_DT):
            self.value = None
            return
        dt = t - last[0]
        an = min(max((vn - last[1]) / dt, -_MAX_ACCEL), _MAX_ACCEL)
        ae = min(max((ve - last[2]) / dt, -_MAX_ACCEL), _MAX_ACCEL)
        rn, re = 0.5 * (un + last[3]) - an, 0.5 * (ue + last[4]) - ae
        if self.value is None:
            dn, de = rn, re
        else:
            a = dt / (self.tau + dt)
            dn, de = self.value[0] + a * (rn - self.value[0]), self.value[1] + a * (re - self.value[1])
        n = math.hypot(dn, de)
        if n > self.max:
            dn, de = dn * self.max / n, de * self.max / n
        self.value = (dn, de)
