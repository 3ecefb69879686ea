"""The deck law's vertical rate outside the final approach (tagland.control.deck_law): TRACK's descent, and on a
stale estimate (TRACK and LOST) the hold or the climb.

    rate = DeckRate(cfg)
    rate.track(g)   -> m/s down (negative: climb), for TRACK
    rate.stale(g)   -> the same on an estimate older than `fresh_s` (LOST always)

`g` is the deck law's geometry of this step (DeckLaw._geometry). Holds one flag: climbing back on a stale estimate.
"""

from __future__ import annotations

from tagland.config.pilot import PilotConfig


class DeckRate:
    def __init__(self, cfg: PilotConfig) -> None:
        self.config = cfg
        self.reset()

    def reset(self) -> None:
        self.stale_climb = False  # low over a deck no frame shows: climbing back to the balk height

    def track(self, g: dict) -> float:
        d, desc = self.config.deck, self.config.descent
        if g["age"] > d.fresh_s:
            return self.stale(g)  # the deck is only predicted: hold the height (or climb, low)
        self.stale_climb = False
        r = g["r_ok"]
        off = g["dist"] + d.gate_sigmas * g["sigma"]
        gate = min(max((2.0 * r - off) / r, 0.0), 1.0)
        rate = (d.fast_rate_m_s if g["h"] <= desc.fast_height_m else d.slow_rate_m_s) * gate
        if g["need"] > g["limit"] and g["h"] <= d.decline_hold_m:
            return 0.0  # the deck asks for more tilt than a touchdown allows: stay up
        # slow down into the final height and wait there for a commit: stopping 1 m/s at once overshot 0.4 m,
        # to 0.6 m above the deck; sunk below it (a downdraught), climb back
        return min(rate, max(d.settle_per_s * (g["h"] - desc.final_height_m + d.settle_below_m), -d.settle_climb_m_s))

    def stale(self, g: dict) -> float:
        """The vertical rate on a stale estimate: hold the height, but once below the final height climb back to the
        balk height at `settle_climb_m_s`: held at rate 0 at a 27-29 deg lean, the vehicle sank 0.53 -> 0.18 m in
        2 s and the body met the deck (city tuning trial 13); higher up, the camera's footprint finds the board again."""
        d = self.config.deck
        if g["h"] < self.config.descent.final_height_m:
            self.stale_climb = True
        if self.stale_climb and g["h"] < d.balk_height_m:
            return -d.settle_climb_m_s
        self.stale_climb = False
        return 0.0
