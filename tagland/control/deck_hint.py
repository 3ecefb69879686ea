"""Vetting the deck track against the rover's GNSS hints: restarts that must agree, and decoys the hints disowned.

    vet = HintVetting(reinit_after_s)
    vet.note(m)                        # every measurement: keeps the newest hint
    vet.near_decoy(p)                  # a frame at p (world NED) lies on a known decoy: drop it
    vet.agrees(m)                      # a restart on frame m agrees with a recent hint (or there is none)
    vet.hints_disown(ok, m, track)     # hints rejected for reinit_after_s: True, restart the track from m

A rover's hint wanders (an error correlated over ~30 s), so it cannot gate frames itself; it can only
say that a track is the wrong thing. A still track that moving hints kept rejecting was a decoy (a
copy of the board's tag on the ground, `city`): its place is remembered and its frames are dropped
for the rest of the flight. Pure: time comes with each measurement. Frames: world NED, m, m/s.
"""

from __future__ import annotations

import math

CHI2_999_2D = 13.816  # chi-square 99.9 % quantile, 2 degrees of freedom
HINT_RECENT_S = 5.0  # a hint this recent vets a restart on a frame
DECOY_RADIUS_M = 1.5  # frames this close to a known decoy are dropped
STILL_M_S, MOVING_M_S = 0.5, 1.0  # a track this slow, against hints this fast: a decoy


def _ok(x) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


class HintVetting:
    def __init__(self, reinit_after_s: float) -> None:
        self.reinit_after_s = reinit_after_s
        self.hint = None  # the newest hint (a DeckMeasurement with source "hint")
        self.decoys: list[tuple[float, float]] = []  # (n, e) of still things the hints disowned
        self.rejected_since: float | None = None  # hints rejected without a break since

    def reset(self) -> None:
        self.hint, self.decoys, self.rejected_since = None, [], None

    def restarted(self) -> None:
        """A new track: the newest hint and the known decoys are kept, the hints' rejections are not."""
        self.rejected_since = None

    def note(self, m) -> None:
        if m.source == "hint" and (self.hint is None or m.t > self.hint.t):
            self.hint = m

    def near_decoy(self, p) -> bool:
        return any(math.hypot(p[0] - n, p[1] - e) < DECOY_RADIUS_M for n, e in self.decoys)

    def agrees(self, m) -> bool:
        """No hint within HINT_RECENT_S of m, or m's position within the hint's gate (on the hint's sigma)."""
        h = self.hint
        if h is None or m.source == "hint" or abs(m.t - h.t) > HINT_RECENT_S or h.position_ned is None:
            return True
        dt = m.t - h.t
        v = h.velocity_ne if h.velocity_ne is not None and all(_ok(u) for u in h.velocity_ne) else (0.0, 0.0)
        dn, de = m.position_ned[0] - (h.position_ned[0] + v[0] * dt), m.position_ned[1] - (h.position_ned[1] + v[1] * dt)
        var = h.position_sigma_m[0] ** 2 + m.position_sigma_m[0] ** 2
        return _ok(dn) and _ok(de) and (dn * dn + de * de) / var <= CHI2_999_2D

    def hints_disown(self, ok: bool, m, track: tuple[float, float, float] | None) -> bool:
        """Hint m was fused (ok) or rejected against the track (n, e, speed): True when the track should restart from m.

        Hints rejected for `reinit_after_s`, whatever the frames say, disown the track; a still one (slower than
        STILL_M_S) against hints moving faster than MOVING_M_S is remembered as a decoy."""
        if ok:
            self.rejected_since = None
            return False
        since = self.rejected_since = m.t if self.rejected_since is None else self.rejected_since
        if m.position_ned is None or m.t - since < self.reinit_after_s:
            return False
        v = m.velocity_ne
        if track is not None and abs(track[2]) < STILL_M_S and v is not None and math.hypot(*v) > MOVING_M_S:
            self.decoys.append((float(track[0]), float(track[1])))
        return True
