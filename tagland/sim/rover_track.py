"""A rover track given as samples (world NED): smooth in between, for recorded and generated paths.

Position is a cubic Hermite curve through the samples with the samples' velocities, so position
and velocity are continuous; the deck's yaw is linear between samples (its rate is the slope).
Before the first sample the rover waits at it; after the last it carries on at the last velocity.

`waypoint_track` turns a recorded `t,north,east[,yaw_deg]` file into one: the velocity at an inner
row is the central difference of its neighbours (Catmull-Rom), zero at the first and the last
row (the rover starts from and comes to rest); without `yaw_deg` the deck faces where it drives.
"""

from __future__ import annotations

import bisect
import math
from typing import Sequence

from tagland.sim.rover import RoverState


class Track:
    def __init__(self, t: Sequence[float], north: Sequence[float], east: Sequence[float], v_north: Sequence[float],
                 v_east: Sequence[float], yaw: Sequence[float]):
        """yaw in rad, unwrapped (no 2 pi jumps between samples)."""
        self.t, self.n, self.e = list(map(float, t)), list(map(float, north)), list(map(float, east))
        self.vn, self.ve, self.yaw = list(map(float, v_north)), list(map(float, v_east)), list(map(float, yaw))

    def state(self, t: float) -> RoverState:
        ts = self.t
        if t <= ts[0]:
            return RoverState(self.n[0], self.e[0], _wrap(self.yaw[0]), self.vn[0], self.ve[0], 0.0)
        if t >= ts[-1]:
            dt = t - ts[-1]
            return RoverState(self.n[-1] + self.vn[-1] * dt, self.e[-1] + self.ve[-1] * dt, _wrap(self.yaw[-1]),
                              self.vn[-1], self.ve[-1], 0.0)
        i = bisect.bisect_right(ts, t) - 1
        h = ts[i + 1] - ts[i]
        s = (t - ts[i]) / h
        s2, s3 = s * s, s * s * s
        h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
        d00, d10, d01, d11 = 6 * s2 - 6 * s, 3 * s2 - 4 * s + 1, -6 * s2 + 6 * s, 3 * s2 - 2 * s
        n0, n1, e0, e1 = self.n[i], self.n[i + 1], self.e[i], self.e[i + 1]
        vn0, vn1, ve0, ve1 = self.vn[i], self.vn[i + 1], self.ve[i], self.ve[i + 1]
        n = h00 * n0 + h10 * h * vn0 + h01 * n1 + h11 * h * vn1
        e = h00 * e0 + h10 * h * ve0 + h01 * e1 + h11 * h * ve1
        vn = (d00 * n0 + d01 * n1) / h + d10 * vn0 + d11 * vn1
        ve = (d00 * e0 + d01 * e1) / h + d10 * ve0 + d11 * ve1
        y0, y1 = self.yaw[i], self.yaw[i + 1]
        return RoverState(n, e, _wrap(y0 + s * (y1 - y0)), vn, ve, (y1 - y0) / h)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def unwrap(angles: Sequence[float]) -> list[float]:
    out: list[float] = []
    for a in angles:
        out.append(a if not out else out[-1] + _wrap(a - out[-1]))
    return out


def waypoint_track(wp) -> Track:
    """Track through a `tagland.config.waypoints.Waypoints` recording."""
    t, n, e = wp.t, wp.north, wp.east
    m = len(t)
    vn, ve = [0.0] * m, [0.0] * m
    for i in range(1, m - 1):
        dt = t[i + 1] - t[i - 1]
        vn[i], ve[i] = (n[i + 1] - n[i - 1]) / dt, (e[i + 1] - e[i - 1]) / dt
    if wp.yaw_deg is not None:
        yaw = [math.radians(y) for y in wp.yaw_deg]
    else:
        yaw, last = [], 0.0
        for i in range(m):
            dn, de = vn[i], ve[i]
            if math.hypot(dn, de) < 1e-6:  # at rest: face along the chord to the next (or from the last) row
                j, k = (i, i + 1) if i + 1 < m else (i - 1, i)
                dn, de = n[k] - n[j], e[k] - e[j]
            last = math.atan2(de, dn) if math.hypot(dn, de) > 1e-6 else last
            yaw.append(last)
    return Track(t, n, e, vn, ve, unwrap(yaw))
