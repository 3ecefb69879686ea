"""The deck law's verdicts (tagland.control.deck_law): decline, go around, commit, balk, resume, from its geometry.

    verdict = DeckVerdicts(cfg)
    verdict.judge(g, t, state, veh, commit, waiting) -> Verdicts   # each step; `commit(g, veh)` -> why, or None
    verdict.climb_to                                                # the height the last go-around climbs to

`g` is the deck law's geometry of this step (DeckLaw._geometry); `commit` the law's commit test
(tagland.control.deck_commit.commit_reason with its wind and gust, and the board confirmed); `waiting`: an
intercept is waited for (tagland.control.deck_intercept), so a deck asking for too much tilt is not declined.
What each verdict means is in deck_law's docstring. Pure: time comes with each call.
"""

from __future__ import annotations

import math

from tagland.config.pilot import PilotConfig
from tagland.control.deck_commit import final_off_reason
from tagland.control.deck_contact import contact_reason
from tagland.control.laws import Verdicts
from tagland.control.mission import State


class DeckVerdicts:
    def __init__(self, cfg: PilotConfig) -> None:
        self.config = cfg
        # the camera's height above the deck when the skids meet it, level
        self.contact_h = -cfg.airframe.skid_bottom_z_m - cfg.estimator.camera_offset_frd_m[2]
        self.reset()

    def reset(self) -> None:
        self.low_since: float | None = None  # below the final height, not committed
        self.steep_since: float | None = None  # the deck asks for more than the touchdown tilt
        self.climb_to = self.config.deck.reapproach_height_m  # the height the go-around asked for climbs to

    def judge(self, g: dict, t: float, state, veh, commit, waiting: bool) -> Verdicts:
        d, desc = self.config.deck, self.config.descent
        age = g["age"] if math.isfinite(g["age"]) else None
        steep = g["need"] > g["limit"] and not waiting  # not while a landable leg is waited for
        self.steep_since = (self.steep_since if self.steep_since is not None else t) if steep else None
        low = g["h"] < desc.final_height_m
        self.low_since = (self.low_since if self.low_since is not None else t) if (
            low and state is State.TRACK) else None
        out = dict(target_age_s=age)
        if state is State.TRACK:
            if self.steep_since is not None and t - self.steep_since >= d.decline_after_s:
                out["decline"] = (f"keeping pace with the deck needs {g['need']:.0f} deg of tilt, the airframe "
                                  f"touches down with {g['limit']:.0f} deg")
            elif (ga := self.go_around_reason(g, t)) is not None:
                out["go_around"], self.climb_to = ga
            elif g["h"] < desc.final_height_m + d.commit_above_m and (why := commit(g, veh)) is not None:
                out["final_trigger"] = why
        elif state is State.FINAL and g["h"] > d.go_around_final_min_m and (ga := self.go_around_reason(g, t)):
            out["go_around"], self.climb_to = ga
        elif state is State.FINAL and g["h"] > d.contact_check_min_m and (why := self.final_off_reason(g)):
            out["go_around"], self.climb_to = why, d.balk_height_m  # the deck is still under the vehicle: a balk
        elif state is State.GO_AROUND and g["h"] >= self.climb_to - 0.3 and g["dist"] < g["r_ok"]:
            out["resume"] = f"at {g['h']:.1f} m, {g['dist']:.2f} m from the deck centre"
        return Verdicts(**out)

    def go_around_reason(self, g: dict, t: float) -> tuple[str, float] | None:
        """(why, the height to climb to): the deck outran the vehicle or grew uncertain, or no commit came in time."""
        d = self.config.deck
        if g["h"] >= d.go_around_below_m or g["age"] > d.coast_s:
            return None
        rel = math.hypot(*g["v_rel"])
        if g["dist"] > d.go_around_offset_factor * g["r_ok"]:
            return f"the deck is {g['dist']:.2f} m away at {g['h']:.1f} m", d.reapproach_height_m
        if rel > d.go_around_rel_speed_m_s:
            return f"the deck moves {rel:.1f} m/s relative to the vehicle", d.reapproach_height_m
        if g["sigma"] > d.go_around_sigma_m:
            return f"the deck's position is uncertain ({g['sigma']:.2f} m)", d.reapproach_height_m
        if self.low_since is not None and t - self.low_since >= d.commit_wait_s:
            return f"no safe touchdown predicted for {d.commit_wait_s:g} s", d.balk_height_m  # the deck is right there
        return None

    def final_off_reason(self, g: dict) -> str | None:
        """Committed: why the approach must balk (a tipping contact, the touchdown drifting off), or None."""
        d = self.config.deck
        if g.get("tip", 0.0) > d.tip_share_max:
            return f"the skids would meet the deck with {g['tip']:.1f} x the energy that tips the vehicle over a skid"
        if g["h"] > d.go_around_final_min_m:
            return final_off_reason(g, d)
        return contact_reason(g, d, self.contact_h)  # below, only how the skids would meet the deck
