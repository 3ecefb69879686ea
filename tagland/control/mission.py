r"""The landing sequence (paper Figure 8) as a state machine; every transition carries its reason.

    init -> takeoff -> search -> track -> land (paper: PX4 LAND) ------------------> landed
                         ^  \      |  \-> final (track to touchdown) -> touchdown -> landed
                         |   \     v         | brief loss keeps descending; long loss -> lost
                         +---- lost <--------+
    search --(timeout)--> abort;  takeoff --(timeout)--> abort

- init: first step; already airborne at altitude -> search, otherwise take off.
- takeoff: TakeoffSetpoint until armed, airborne, within tolerance of the altitude and the
  autopilot holds (or has been there `takeoff_settle_s`).
- search: hold (PX4 HOLD) until a tag is seen; after a loss, first climb back to the search
  altitude on attitude + thrust (PX4 HOLD holds the altitude it is entered at, so it cannot climb).
- track: the matrix law + descent law; a target missing up to `track_hold_s` keeps the held command.
- lost: level, hold altitude for `lost_grace_s`, then search again.
- final / land: committed below the final-approach trigger. final tracks to touchdown: a target
  missing up to `final_lost_grace_s` keeps the descent going (the camera is too close to see the
  tags in the last decimetres); no longer descending although asked to, low enough by dead
  reckoning -> touchdown: level, minimum thrust, until the autopilot's land detector says landed.
- go_around (laws that judge the approach: the deck law): the deck outran the vehicle, turned away
  or became too uncertain: climb back to the re-approach height while following it, then track.
  A law may also decline a deck it cannot land on safely (track -> abort).
- abort: hold (or land) where it is, or fly home and land (abort_action 'home', deck law). landed: LandSetpoint while armed (the autopilot's land
  detector disarms), then idle.
From every airborne state, the vehicle reporting landed or disarmed ends the flight.
"""

from __future__ import annotations

from dataclasses import dataclass

from tagland.config.pilot import PilotConfig
from tagland.control.safety import CleanVehicle
from tagland.types import PilotState, Transition


State = PilotState  # defined in tagland.types so that PilotStatus.state is typed

S = State
LEGAL: dict[State, frozenset[State]] = {
    S.INIT: frozenset({S.TAKEOFF, S.SEARCH}),
    S.TAKEOFF: frozenset({S.SEARCH, S.ABORT}),
    S.SEARCH: frozenset({S.TRACK, S.ABORT, S.LANDED}),
    S.TRACK: frozenset({S.LOST, S.FINAL, S.LAND, S.LANDED, S.GO_AROUND, S.ABORT}),
    S.LOST: frozenset({S.TRACK, S.SEARCH, S.LANDED}),
    S.FINAL: frozenset({S.TOUCHDOWN, S.LOST, S.LANDED, S.GO_AROUND}),
    S.GO_AROUND: frozenset({S.TRACK, S.LOST, S.LANDED}),
    S.TOUCHDOWN: frozenset({S.LANDED}),
    S.LAND: frozenset({S.LANDED}),
    S.ABORT: frozenset({S.LANDED}),
    S.LANDED: frozenset(),
}
_AIRBORNE = {S.SEARCH, S.TRACK, S.LOST, S.FINAL, S.TOUCHDOWN, S.LAND, S.ABORT, S.GO_AROUND}
_MAX_LOG = 1000


@dataclass(frozen=True)
class Facts:
    """What the mission decides on at one step (already sanitised by the pilot)."""

    t: float
    vehicle: CleanVehicle
    target_age_s: float | None  # since the capture of the last frame with a usable target
    final_trigger: str | None  # reason if the descent law says 'final' at the last law update
    contact: str | None = None  # reason if the vehicle seems to be on the deck (FINAL only)
    go_around: str | None = None  # reason if the law asks to climb and re-approach (TRACK, FINAL)
    resume: str | None = None  # reason if the law ends a go-around
    decline: str | None = None  # reason if the law declines this deck (TRACK)
    dropped: str | None = None  # reason if the law dropped its target (a decoy): named when the target is lost


class Mission:
    def __init__(self, cfg: PilotConfig) -> None:
        self.cfg = cfg
        self.reset()

    def reset(self) -> None:
        self.state = S.INIT
        self.entered_t = 0.0
        self.transitions: list[Transition] = []  # the latest _MAX_LOG of them
        self.count = 0  # transitions so far
        self._at_alt_since: float | None = None

    def go(self, target: State, t: float, reason: str) -> None:
        if target not in LEGAL[self.state]:  # a bug, never user input
            raise AssertionError(f"illegal transition {self.state.value} -> {target.value}")
        self.transitions.append(Transition(t, self.state, target, reason))
        del self.transitions[:-_MAX_LOG]
        self.count += 1
        self.state, self.entered_t = target, t

    def decide(self, f: Facts) -> None:
        """Apply at most one transition for these facts."""
        m, v, s = self.cfg.mission, f.vehicle, self.state
        alt_ok = v.altitude_m is not None and v.altitude_m >= m.takeoff_altitude_m - m.altitude_tolerance_m
        airborne = v.armed and not v.landed
        seen = f.target_age_s is not None and f.target_age_s <= m.track_hold_s
        in_state = f.t - self.entered_t

        if s in _AIRBORNE and (v.landed or not v.armed):
            self.go(S.LANDED, f.t, "vehicle reports landed" if v.landed else "vehicle disarmed")
        elif s is S.INIT:
            if airborne and alt_ok:
                self.go(S.SEARCH, f.t, f"already airborne at {v.altitude_m:.1f} m")
            else:
                self.go(S.TAKEOFF, f.t, f"start: take off to {m.takeoff_altitude_m:g} m")
        elif s is S.TAKEOFF:
            self._at_alt_since = (self._at_alt_since if self._at_alt_since is not None else f.t) if (
                airborne and alt_ok) else None
            if self._at_alt_since is not None and v.mode == "hold":
                self.go(S.SEARCH, f.t, f"at {v.altitude_m:.1f} m and holding: search for the tag")
            elif self._at_alt_since is not None and f.t - self._at_alt_since >= m.takeoff_settle_s:
                self.go(S.SEARCH, f.t, f"at {v.altitude_m:.1f} m for {m.takeoff_settle_s:g} s: search for the tag")
            elif in_state >= m.takeoff_timeout_s:
                self.go(S.ABORT, f.t, f"take-off not complete after {m.takeoff_timeout_s:g} s")
        elif s is S.SEARCH:
            if seen:
                self.go(S.TRACK, f.t, "tag seen")
            elif in_state >= m.search_timeout_s:
                self.go(S.ABORT, f.t, f"no tag for {m.search_timeout_s:g} s of search")
        elif s is S.TRACK:
            if not seen:
                self.go(S.LOST, f.t, self._unseen(f, f"target not seen for {m.track_hold_s:g} s"))
            elif f.decline is not None:
                self.go(S.ABORT, f.t, f"{f.decline}: decline")
            elif f.go_around is not None:
                self.go(S.GO_AROUND, f.t, f"{f.go_around}: go around")
            elif f.final_trigger is not None:
                final = S.LAND if self.cfg.descent.final_action == "land" else S.FINAL
                self.go(final, f.t, f"{f.final_trigger}: " + ("land here" if final is S.LAND else
                                                               "final approach, track to touchdown"))
        elif s is S.LOST:
            if seen:
                self.go(S.TRACK, f.t, "target reacquired")
            elif in_state >= m.lost_grace_s:
                self.go(S.SEARCH, f.t, f"lost for {m.lost_grace_s:g} s: climb back to {m.takeoff_altitude_m:g} m")
        elif s is S.GO_AROUND:
            if not seen:
                self.go(S.LOST, f.t, self._unseen(f, f"target not seen for {m.track_hold_s:g} s in the go-around"))
            elif f.resume is not None:
                self.go(S.TRACK, f.t, f"{f.resume}: approach again")
        elif s is S.FINAL:
            if f.contact is not None:
                self.go(S.TOUCHDOWN, f.t, f"{f.contact}: contact, cut thrust")
            elif f.go_around is not None:
                self.go(S.GO_AROUND, f.t, f"{f.go_around}: go around")
            elif f.target_age_s is None or f.target_age_s > m.final_lost_grace_s:
                why = f"target not seen for {m.final_lost_grace_s:g} s in final approach"
                self.go(S.LOST, f.t, self._unseen(f, why))

    @staticmethod
    def _unseen(f: Facts, why: str) -> str:
        """The reason for LOST: the law's, when it dropped the target itself (a decoy), else `why`."""
        return f"{f.dropped}: target dropped" if f.dropped else why
