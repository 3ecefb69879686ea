"""The lean's push while the vehicle descends: one model for the deck law and its gust observer.

Holding its height, a lean of tilt theta pushes the vehicle by G tan(theta) (tagland.control.planar). Descending,
two effects of the descent take part of that away:
- accelerating down at a_down, the collective is a_down / G below hover, and the lean's push with it;
- descending at vz, the air comes up through the tilted rotor discs; its part in the disc, vz sin(theta), meets
  the rotor drag (k per m/s: the drag fit's) and pushes up the lean's slope, k vz sin(theta) cos(theta) back
  horizontally.
`lean_push` is that forward model (what a lean gives), `descent_accel` its inverse (the lean to ask for so that
it gives a push). The gust observer (tagland.control.disturbance) reads the air's push against `lean_push` and
the law asks `descent_accel` for its whole demand, so each effect is counted once. They were counted twice:
the law gave the descent's loss back while the observer, which took the lean's push as G tan(theta), saw the
same loss as a push of the air within ~0.3 s and fed it forward as well; the final approach then over-leaned
(tuning seed 5, r = 5 m at 2 m/s: touchdowns 0.12 m ahead of the deck centre where they had been 0.04 m).
Frames: world NE vectors (any horizontal frame: the model is along the lean). Pure.
"""

from __future__ import annotations

import math

from tagland.control.planar import G

_MIN_LIFT = 0.5  # the collective's share of hover the descent is taken to leave at least (never divide by ~0)
_MAX_DRAG_SHARE = 0.25  # k vz is taken at most this x G x the lift: the inverse's iteration then contracts by 4
_ITERATIONS = 6  # of the inverse: the error shrinks 4x each (< 1e-3 of the push)


def _terms(k: float, vz: float, a_down: float) -> tuple[float, float]:
    """(lift share of hover, the descent's drag coefficient k vz), both bounded."""
    lift = max(1.0 - max(a_down, 0.0) / G, _MIN_LIFT)
    return lift, min(max(k, 0.0) * max(vz, 0.0), _MAX_DRAG_SHARE * G * lift)


def _valid(*xs: float) -> bool:
    return all(math.isfinite(x) for x in xs)


def _drag_share(x: float) -> float:
    """sin(theta) cos(theta) of the lean whose tilt map gives x (= G tan theta)."""
    return G * x / (G * G + x * x)


def lean_push(t_n: float, t_e: float, k: float, vz: float, a_down: float) -> tuple[float, float]:
    """The push (world NE, m/s^2) a lean whose tilt map gives (t_n, t_e) = G tan(theta) really gives while
    descending at `vz` m/s (down positive) and accelerating down at `a_down` m/s^2."""
    x = math.hypot(t_n, t_e)
    if not _valid(x, k, vz, a_down) or x == 0.0:
        return t_n, t_e
    lift, c = _terms(k, vz, a_down)
    p = x * lift - c * _drag_share(x)
    return t_n * p / x, t_e * p / x


def descent_accel(a_n: float, a_e: float, k: float, vz: float, a_down: float) -> tuple[float, float]:
    """The acceleration (world NE) to ask the tilt map for (G tan(tilt), at hover thrust) so that the lean
    gives (a_n, a_e) while descending at `vz` m/s and accelerating down at `a_down` m/s^2: lean_push's inverse."""
    a = math.hypot(a_n, a_e)
    if not _valid(a, k, vz, a_down) or a == 0.0:
        return a_n, a_e
    lift, c = _terms(k, vz, a_down)
    x = a / lift
    for _ in range(_ITERATIONS):  # x = (a + c s(x)) / lift, with |d/dx| <= c / (G lift) <= 1/4
        x = (a + c * _drag_share(x)) / lift
    return a_n * x / a, a_e * x / a
