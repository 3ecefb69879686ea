"""How a simulated flight ended, judged from ground truth (never from the pilot's own opinion).

Outcomes:
- `landed`: the vehicle came to rest with its gear on the deck (`landed_on_deck` true);
- `missed`: it came to rest on the ground, or it had the tag and lost it for good (at the time
  limit it was searching or had lost the target);
- `aborted`: the pilot gave up (its state reached `abort`) and the vehicle is not on the deck;
- `crashed`: the body (not the gear) hit something, it tipped past 70 deg, or the gear hit at
  more than 3 m/s;
- `timeout`: none of the above by `max_duration`.

Touchdown is the first gear contact after the vehicle has been airborne; `touchdown_offset_m`
is the horizontal distance of the vehicle from the board centre at that instant, in the deck's
frame (x forward, y right). The flight is over once the vehicle is at rest: the autopilot has
disarmed, or the gear has touched continuously for `rest_s` with no disarm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tagland.flight.summary import Outcome
from tagland.sim.world import Truth
from tagland.types import PilotState

AIRBORNE_M = 1.0  # above this height over the ground the vehicle counts as airborne
TIP_OVER_DEG = 70.0
CRASH_SPEED_M_S = 3.0  # touching down faster than this is a crash (a 1.5 m drop onto rigid skids)


@dataclass
class Verdict:
    outcome: Outcome
    reason: str


class Judge:
    def __init__(self, rest_s: float = 6.0, abort_wait_s: float = 5.0):
        self.rest_s = rest_s
        self.abort_wait_s = abort_wait_s
        self.airborne = False
        self.takeoff_t: float | None = None
        self.touchdown: dict | None = None
        self.contact_since: float | None = None
        self.max_tilt = 0.0
        self.abort_t: float | None = None
        self.verdict: Verdict | None = None
        self.rest: dict | None = None

    def update(self, tr: Truth, armed: bool, pilot_state: PilotState | None, seen_tag: bool) -> Verdict | None:
        if self.verdict is not None:
            return self.verdict
        height = -tr.pos_ned[2]
        contact = tr.gear_on_deck or tr.gear_on_ground
        if self.takeoff_t is None and armed:
            self.takeoff_t = tr.t
        if height > AIRBORNE_M:
            self.airborne = True
        if self.airborne:
            self.max_tilt = max(self.max_tilt, tr.tilt_deg)
        if tr.diverged is not None or not all(math.isfinite(float(x)) for x in (*tr.pos_ned, *tr.vel_ned)):
            return self._end(Outcome.CRASHED, tr.diverged or "state became non-finite")
        if tr.tilt_deg > TIP_OVER_DEG:
            return self._end(Outcome.CRASHED, f"tipped over ({tr.tilt_deg:.0f} deg)")
        if self.airborne and tr.body_contact:
            return self._end(Outcome.CRASHED, "the body hit the " + ("deck" if tr.gear_on_deck or not tr.gear_on_ground else "ground"))
        if pilot_state is PilotState.ABORT and self.abort_t is None:
            self.abort_t = tr.t
        if self.airborne and contact and self.touchdown is None:
            x, y = tr.offset_in_deck_frame()
            self.touchdown = {
                "t": tr.t, "on_deck": tr.gear_on_deck, "offset_xy": (x, y), "offset": math.hypot(x, y),
                "vertical_speed": tr.approach_vel_down,  # before the contact step's impulse
            }
            if tr.approach_vel_down > CRASH_SPEED_M_S:
                where = "deck" if tr.gear_on_deck else "ground"
                return self._end(Outcome.CRASHED, f"hit the {where} at {tr.approach_vel_down:.1f} m/s")
        if self.airborne:
            self.contact_since = (self.contact_since if self.contact_since is not None else tr.t) if contact else None
            at_rest = contact and (not armed or tr.t - self.contact_since >= self.rest_s)
            if at_rest:
                x, y = tr.offset_in_deck_frame()
                self.rest = {"t": tr.t, "on_deck": tr.gear_on_deck and not tr.gear_on_ground, "offset": math.hypot(x, y)}
                if self.rest["on_deck"]:
                    return self._end(Outcome.LANDED, "at rest on the deck")
                if self.abort_t is not None:
                    return self._end(Outcome.ABORTED, "pilot aborted; at rest on the ground")
                return self._end(Outcome.MISSED, "at rest on the ground beside the deck")
        if self.abort_t is not None and tr.t - self.abort_t >= self.abort_wait_s and not contact:
            return self._end(Outcome.ABORTED, "pilot aborted")
        return None

    def at_time_limit(self, pilot_state: PilotState | None, seen_tag: bool) -> Verdict:
        if self.verdict is not None:
            return self.verdict
        if self.abort_t is not None or pilot_state is PilotState.ABORT:
            return self._end(Outcome.ABORTED, "pilot aborted")
        if seen_tag and pilot_state in (PilotState.SEARCH, PilotState.LOST):
            return self._end(Outcome.MISSED, f"target lost ({pilot_state}) at the time limit")
        return self._end(Outcome.TIMEOUT, f"time limit reached in state {pilot_state or 'unknown'}")

    def summary_fields(self, end_t: float) -> dict:
        """The summary's facts from the truth (`tagland.flight.summary.FlightSummary` keys), once judged."""
        v, td, rest = self.verdict, self.touchdown, self.rest
        td_t = td["t"] if td else None
        return dict(
            outcome=v.outcome,
            outcome_reason=v.reason,
            landed_on_deck=v.outcome is Outcome.LANDED,
            touchdown_offset_m=round(td["offset"], 4) if td else None,
            touchdown_offset_deck_xy_m=[round(x, 4) for x in td["offset_xy"]] if td else None,
            touchdown_on_deck=td["on_deck"] if td else None,
            touchdown_vertical_speed_m_s=round(td["vertical_speed"], 3) if td else None,
            rest_offset_m=round(rest["offset"], 4) if rest else None,
            touchdown_time_s=round(td_t, 3) if td_t is not None else None,
            flight_time_s=round((td_t if td_t is not None else end_t) - (self.takeoff_t or 0.0), 3),
            max_tilt_deg=round(self.max_tilt, 2),
        )

    def _end(self, outcome: Outcome, reason: str) -> Verdict:
        self.verdict = Verdict(outcome, reason)
        return self.verdict
