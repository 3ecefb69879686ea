"""The deck law: steer on the deck estimate, not on the last image (the 'deck' preset).

Each step the deck is predicted to now (tagland.control.deck_tracker: frames fused at their capture
time, the latency estimated online) and the vehicle asks for the acceleration (world NED)

    a = k_hat v_deck(t + lead) + b_hat + a_deck + Kp(h) e + Kd v_rel

with e and v_rel the deck's position and velocity relative to the vehicle, a_deck its predicted
acceleration (the turn's centripetal part and the speed change), k_hat the drag of the pursuit law's
fit (tagland.control.pursuit.DragFit) and b_hat the air's push now: the gust observer's
(tagland.control.disturbance, from the vehicle's own tilt and acceleration; the fit's 20 s wind
otherwise). Tilt: pitch = -atan(a_f / g), roll = atan(a_r / g) in the heading frame, for the demand
with the descent's loss added (the vehicle's measured descent and its acceleration; tagland.control.
deck_descent, the model the gust observer reads the push with). The yaw follows the deck's heading (skids
along the deck; tagland.control.deck_yaw).

Descent (tagland.control.deck_rate), on a fresh estimate only, at the full rate while the offset plus
`gate_sigmas` position sigmas lies within r = gate_radius + gate_radius_per_m x h, none beyond 2 r. Verdicts:
- commit (final) near the final height (on the way down when calm; else the descent slows into it and waits
  there) once the deck
  centre lies inside the deck with `commit_margin_m` and within `commit_radius_m`, now and at the
  touchdown predicted from the relative velocity; the vehicle moves slowly relative to the deck,
  leans little beyond what keeping pace needs, no gust blows beyond the steady wind, and the tilt
  needed to keep pace (at the push now and at the steady wind's: a lull ends) is one the airframe can touch
  down with (tagland.control.airframe);
- go around from the final approach (above `go_around_final_min_m`) when the predicted touchdown
  drifts off or the deck slides under the vehicle faster than `final_abort_rel_speed_m_s`; below it,
  down to `contact_check_min_m`, balk when the skids would meet the deck, or slide on to rest, too
  far across it, and from the commit down balk (or never commit) when a contact would bring the energy that
  tips the vehicle over a skid (tagland.control.deck_contact, tagland.control.airframe.tip_share);
- go around below `go_around_below_m` when the deck outruns the vehicle (offset beyond
  `go_around_offset_factor` gate radii, or relative speed beyond `go_around_rel_speed_m_s`), or its
  estimate grows too uncertain: the go-around climbs to `reapproach_height_m` while following (leaning
  at most `go_around_extra_tilt_deg` beyond what keeping pace needs), then approaches again; when the
  deck is still under the vehicle (no commit within `commit_wait_s`, a final approach that drifted or
  slid) it balks instead, climbing only to `balk_height_m`;
- decline when keeping pace asks for more than the touchdown tilt for `decline_after_s` (meanwhile
  it holds at least `decline_hold_m` up) and no intercept waits: an abort, never a crash.
When the deck's predicted path cannot be followed through a landing (into the wind), wait where it will be
(tagland.control.deck_intercept), in every state but the final approach.
Search without a target: chase the deck's prediction for `chase_s` (a rover that drove out of view), bounded by
what the estimate was sure of (tagland.control.deck_chase), then an expanding square from where the chase ended
whose legs are the camera footprint apart (tagland.control.search). Pure: only the Observation is used.
"""

from __future__ import annotations

import math
from dataclasses import replace

from tagland.config.pilot import PilotConfig
from tagland.control.airframe import TouchdownTilt
from tagland.control.deck_chase import DeckChase
from tagland.control.deck_commit import commit_reason
from tagland.control.deck_confirm import BoardConfirm
from tagland.control.deck_contact import contact_tip_share
from tagland.control.deck_descent import descent_accel
from tagland.control.deck_intercept import DeckIntercept, keep_pace_accel
from tagland.control.deck_rate import DeckRate
from tagland.control.deck_tracker import DeckTracker
from tagland.control.deck_verdicts import DeckVerdicts
from tagland.control.deck_yaw import DeckYaw
from tagland.control.disturbance import DisturbanceObserver
from tagland.control.laws import LawStatus, Steer, Verdicts
from tagland.control.mission import State
from tagland.control.planar import bounded_accel, clamp_norm, tilt_deg_for_accel, tilt_deg_of_accel
from tagland.control.pursuit import DragFit, gain_schedule
from tagland.frames import heading_to_ned, ned_to_heading
from tagland.control.search import SearchPattern, steer_to
from tagland.types import LandSetpoint, TargetHint


class DeckLaw:
    def __init__(self, cfg: PilotConfig) -> None:
        self.config = cfg
        self.tracker = DeckTracker(cfg.estimator)
        self.drag = DragFit(cfg.pursuit)
        self.gust = DisturbanceObserver(cfg.deck.gust_tau_s, cfg.pursuit.wind_max_m_s2)
        self.search_pattern = SearchPattern(cfg)
        self.chase = DeckChase(cfg.deck.chase_speed_sigma_m_s)
        self.yaw = DeckYaw(cfg.deck)
        self.touchdown_tilt = TouchdownTilt(cfg.airframe)
        self.intercept = DeckIntercept(cfg, self.touchdown_tilt)
        self.verdict = DeckVerdicts(cfg)
        self.rate = DeckRate(cfg)
        self.confirm = BoardConfirm(cfg.deck.board, cfg.deck.confirm_min_px, cfg.deck.confirm_misses)
        self.reset()

    def reset(self) -> None:
        self.tracker.reset()
        self.drag.reset()
        self.gust.reset()
        self.search_pattern.reset()
        self.chase.reset()
        self.yaw.reset()
        self.intercept.reset()
        self.verdict.reset()
        self.rate.reset()
        self.confirm.new_track()
        self._track_no = 0  # the estimator's track the confirmation counts for
        self._t = 0.0
        self._g: dict | None = None  # the geometry of this step (see _geometry)
        self._pw: float | None = None
        self._tag: int | None = None
        self._home = None
        self._size = (640, 480)
        self._focal: float | None = None
        self._integral = (0.0, 0.0)  # m s, along and across the deck's heading
        self._int_t: float | None = None
        self._chasing = False  # searching along the deck's prediction
        self._commit: tuple[float, float] | None = None  # (t, downward speed) at the commit
        self._dropped: str | None = None  # why the last track was dropped (a decoy), until a new one starts

    # ---- inputs ----------------------------------------------------------------------------

    def observe(self, obs, t: float, veh, dets, size) -> None:
        self._t = t
        if veh.vn is not None and veh.ve is not None and veh.yaw is not None:
            self.drag.update(t, veh.vn, veh.ve, veh.roll, veh.pitch, veh.yaw)
            self.gust.update(t, veh.vn, veh.ve, veh.roll, veh.pitch, veh.yaw, self.drag.k, getattr(veh, "vz", None))
        self.tracker.observe_vehicle(obs, t)
        hint = getattr(obs, "target_hint", None)
        if isinstance(hint, TargetHint):
            d = self.config.deck
            self.tracker.observe_hint(hint.time_s, hint.position_ne, hint.velocity_ne,
                                      max(hint.sigma_m, d.hint_sigma_m), max(hint.sigma_m_s, d.hint_sigma_m_s))
        if self._home is None and self.tracker.track.newest is not None:
            self._home = self.tracker.track.newest.position_ned.copy()
        if size is not None:
            self._size = size
            f = getattr(obs, "focal_px", None)
            self._focal = float(f) if isinstance(f, (int, float)) and math.isfinite(f) and f > 0 else self._focal
        if dets:
            if self.tracker.observe_frame(obs, float(obs.capture_time)):
                best = max(dets, key=lambda d: float(d.pixel_width))
                self._pw, self._tag = float(best.pixel_width), best.tag_id
                self._confirm(dets)
        self._g = self._geometry(t)
        if self._g is not None:
            self._g["tip"] = contact_tip_share(self._g, veh, self.config.deck, self.config.airframe)
            self.chase.note(self._g["est"], self._g["age"] <= self.config.deck.fresh_s, t)
            self.intercept.update(self._g, t, self.drag, self._push(), self._focal, self._size)

    def _confirm(self, dets) -> None:
        """Count the frame for the track's board confirmation; a lone largest tag is dropped as a decoy."""
        if self.tracker.filter.starts != self._track_no:
            self._track_no = self.tracker.filter.starts
            self.confirm.new_track()
            self._dropped = None
        self.confirm.frame(dets, self._size)
        if self.confirm.decoy:
            self.tracker.filter.disown()
            self.confirm.new_track()
            n, e = self.tracker.filter.vetting.decoys[-1] if self.tracker.filter.vetting.decoys else (math.nan,) * 2
            self._dropped = (f"the tag at ({n:.1f}, {e:.1f}) m showed without the board's other tags "
                             f"{self.config.deck.confirm_misses} times where they had to be seen: a decoy")

    def contact_height(self) -> tuple[float, float] | None:
        g = self._g
        return (g["h"], self._t) if g is not None and g["age"] <= self.config.deck.coast_s else None

    def _geometry(self, t: float) -> dict | None:
        """The deck relative to the vehicle now (world NED), and what the law needs to judge it."""
        est = self.tracker.estimate(t)
        pose = self.tracker.vehicle_now(t)
        if est is None or pose is None:
            return None
        c = self.config
        en, ee = est.position_ned[0] - pose.position_ned[0], est.position_ned[1] - pose.position_ned[1]
        vdn, vde = est.velocity_ne
        rn, re = vdn - pose.velocity_ned[0], vde - pose.velocity_ned[1]
        h = est.position_ned[2] - (pose.position_ned[2] + c.estimator.camera_offset_frd_m[2])  # below the camera
        sigma = est.position_sigma_m
        age = t - self.tracker.last_frame_t if self.tracker.last_frame_t is not None else math.inf
        # the tilt that keeps pace with the deck: drag at its speed, the wind, its acceleration
        nn, ne = keep_pace_accel(self.drag.k, (vdn, vde), self._push(), est.accel_ne)
        need = tilt_deg_for_accel(math.hypot(nn, ne))
        limit = self.touchdown_tilt.limit_deg(*ned_to_heading(nn, ne, pose.yaw))  # the body's corners meet it first
        # and at the steady wind's push (the drag fit's): in a lull the push now is below it, and comes back
        sn, se = keep_pace_accel(self.drag.k, (vdn, vde), self.drag.b[:2], est.accel_ne)
        steady = (tilt_deg_for_accel(math.hypot(sn, se)),
                  self.touchdown_tilt.limit_deg(*ned_to_heading(sn, se, pose.yaw)))
        d = c.deck
        r_ok = d.gate_radius_m + d.gate_radius_per_m * max(h, 0.0)
        return dict(est=est, pose=pose, e=(en, ee), v_rel=(rn, re), h=h, sigma=sigma, age=age, need=need,
                    need_ne=(nn, ne), limit=limit, steady=steady, r_ok=r_ok, dist=math.hypot(en, ee))

    # ---- verdicts --------------------------------------------------------------------------

    def verdicts(self, t: float, state, veh) -> Verdicts:
        g = self._g
        if g is None:
            return Verdicts(None, dropped=self._dropped)
        v = self.verdict.judge(g, t, state, veh, self._commit_reason, self.intercept.plan is not None)
        return replace(v, dropped=self._dropped) if self._dropped else v

    def _commit_reason(self, g: dict, veh) -> str | None:
        if not self.confirm.commit_ok():
            return None  # the board's other tags had to be seen on this track and never were
        lean = self.touchdown_tilt.limit_deg(-math.tan(veh.pitch), math.tan(veh.roll))  # towards the lean now
        return commit_reason(g, veh, self.config.deck, g["limit"], self._gust(), math.hypot(*self.drag.b[:2]), lean)

    def entered(self, state, before, veh, t: float) -> None:
        if state is State.FINAL:
            vz = veh.vz if veh.vz is not None and math.isfinite(veh.vz) else 0.0
            self._commit = (t, min(max(vz, 0.0), self.config.deck.fast_rate_m_s))
        if state is State.TRACK and before is State.SEARCH:
            self._integral, self._int_t = (0.0, 0.0), None  # a new acquisition
        if state is State.SEARCH:
            self._dropped = None  # named once, in the transition to LOST
            newest = self.tracker.track.newest
            self.search_pattern.restart(None if newest is None else newest.position_ned)

    # ---- steering --------------------------------------------------------------------------

    def _integrate(self, g: dict, t: float) -> tuple[float, float]:
        """The integral term (world NE, m/s^2): the offset integrated along/across the deck, fresh and close."""
        c = self.config.deck
        est = g["est"]
        dt = 0.0 if self._int_t is None else min(max(t - self._int_t, 0.0), 0.2)
        self._int_t = t
        if c.ki_per_s3 <= 0.0:
            return 0.0, 0.0
        # only close to the centre: overshooting on the approach 0.5-1 m off had wound it up to lean the vehicle
        # 0.12 m outside a turning deck (and behind it) through the whole descent (paper scenario, tuning seed 1)
        if g["age"] <= c.fresh_s and g["dist"] < min(g["r_ok"], c.integral_radius_m):
            along, across = ned_to_heading(g["e"][0], g["e"][1], est.heading_rad)
            cap = c.integral_max_m_s2 / c.ki_per_s3
            self._integral = (min(max(self._integral[0] + along * dt, -cap), cap),
                              min(max(self._integral[1] + across * dt, -cap), cap))
        ia, ix = self._integral
        return heading_to_ned(c.ki_per_s3 * ia, c.ki_per_s3 * ix, est.heading_rad)

    def _pursue(self, g: dict, veh, max_tilt_deg: float, yaw: float, integrate: bool = True,
                touchdown: TouchdownTilt | None = None, close_share: float = 1.0) -> tuple[float, float]:
        """(pitch_deg, roll_deg) that follows the deck, in the heading frame of the yaw setpoint `yaw` sent with it;
        with `touchdown`, never leaning more than the airframe touches down with in the lean's direction; the offset's
        terms (proportional, integral) scaled by `close_share`."""
        c = self.config.deck
        est = g["est"]
        i_n, i_e = self._integrate(g, self._t) if integrate else (0.0, 0.0)
        w = est.turn_rate_rad_s
        ca, sa = math.cos(w * c.lead_s), math.sin(w * c.lead_s)
        vdn, vde = est.velocity_ne
        vdn, vde = vdn * ca - vde * sa, vdn * sa + vde * ca
        an, ae = est.accel_ne
        k = self.drag.k
        kp = gain_schedule(c, g["h"])
        pn, pe = clamp_norm(kp * g["e"][0], kp * g["e"][1], c.p_max_m_s2)
        pn, pe, i_n, i_e = pn * close_share, pe * close_share, i_n * close_share, i_e * close_share
        bn, be = self._push()
        a_n = k * vdn + bn + an + pn + c.kd_per_s * g["v_rel"][0] + i_n
        a_e = k * vde + be + ae + pe + c.kd_per_s * g["v_rel"][1] + i_e
        a_n, a_e = descent_accel(a_n, a_e, *self._descent())
        return _tilt(a_n, a_e, yaw, max_tilt_deg, touchdown)

    def _push(self) -> tuple[float, float]:
        """The tilt acceleration (world NE, m/s^2) that holds the air's push now: the gust observer's, else the wind fit's."""
        if self.config.deck.gust_tau_s > 0.0 and self.gust.value is not None:
            return self.gust.value
        return self.drag.b[0], self.drag.b[1]

    def _descent(self) -> tuple[float, float, float]:
        """(k, vz, a_down): the drag fit's k and the vehicle's measured descent and its acceleration (the gust
        observer's, read with the same model), for tagland.control.deck_descent."""
        return self.drag.k, self.gust.vz, self.gust.a_down

    def _gust(self) -> float:
        """The push beyond the steady wind's (m/s^2): a gust the vehicle is leaning into now."""
        (pn, pe), (bn, be) = self._push(), self.drag.b
        return math.hypot(pn - bn, pe - be)

    def _yaw(self, g: dict) -> float:
        return self.yaw.setpoint(g)

    def track(self, t: float, veh) -> Steer:
        g = self._g
        if g is None or g["age"] > self.config.deck.coast_s:
            return Steer(0.0, 0.0, 0.0)
        if (wait := self._wait(g, veh)) is not None:
            return wait
        yaw = self._yaw(g)
        pitch, roll = self._pursue(g, veh, self.config.grid.max_tilt_deg, yaw)
        return Steer(pitch, roll, self.rate.track(g), yaw)

    def _wait(self, g: dict, veh) -> Steer | None:  # to where the deck will be followable (deck_intercept), or None
        return self.intercept.steer(g, veh, self.drag, self._push(), self._focal, self._size)

    def final(self, t: float, veh, age: float | None, height_m: float | None) -> Steer:
        g = self._g
        if g is None:
            return Steer(0.0, 0.0, self.config.deck.fast_rate_m_s)
        # committed: never lean more than the airframe touches down with (the body would meet the deck first),
        # nor more than keeping pace needs (while descending, tagland.control.deck_descent) plus a correction: a
        # skid meeting the deck at a steep lean tips it
        d, rate = self.config.deck, self._final_rate(t)
        need = tilt_deg_for_accel(math.hypot(*descent_accel(*g["need_ne"], *self._descent())))
        # the offset's closing fades out over the last decimetres, the damping stays: closing a 0.18 m offset at
        # 29 deg where keeping pace needed 20, the body met a deck the sea had rolled and pitched (ship 9200, trial 38)
        fade = d.final_correction_fade_m
        share = 1.0 if fade <= 0.0 else min(max((g["h"] - self.verdict.contact_h) / fade, 0.0), 1.0)
        lim = min(self.config.grid.max_tilt_deg, need + d.final_correction_tilt_deg)
        yaw = self._yaw(g)
        pitch, roll = self._pursue(g, veh, lim, yaw, touchdown=self.touchdown_tilt, close_share=share)
        return Steer(pitch, roll, rate, yaw)

    def _final_rate(self, t: float) -> float:
        """The downward speed asked in the final approach: ramped up from the commit's at `final_accel_m_s2`."""
        d = self.config.deck
        if self._commit is None:
            return d.fast_rate_m_s
        t0, v0 = self._commit
        return min(d.fast_rate_m_s, v0 + d.final_accel_m_s2 * max(t - t0, 0.0))

    def go_around(self, t: float, veh) -> Steer:
        g = self._g
        if g is None:
            return Steer(0.0, 0.0, -self.config.thrust.climb_rate_m_s)
        if (wait := self._wait(g, veh)) is not None:
            return wait
        # gently: a go-around at the tilt limit and full thrust, flown on through a link loss, tipped over (faults)
        lim = min(self.config.grid.max_tilt_deg, g["need"] + self.config.deck.go_around_extra_tilt_deg)
        yaw = self._yaw(g)
        pitch, roll = self._pursue(g, veh, lim, yaw)
        climb = g["h"] < self.verdict.climb_to
        return Steer(pitch, roll, -self.config.thrust.climb_rate_m_s if climb else 0.0, yaw)

    def lost(self, t: float, veh) -> Steer | None:
        g = self._g
        if g is None or g["age"] > self.config.deck.coast_s + self.config.mission.lost_grace_s:
            return None
        if (wait := self._wait(g, veh)) is not None:
            return wait
        yaw = g["pose"].yaw
        pitch, roll = self._pursue(g, veh, self.config.deck.search_max_tilt_deg, yaw, integrate=False)  # coast
        return Steer(pitch, roll, self.rate.stale(g), yaw)

    def search(self, t: float, veh) -> Steer | None:
        pose = self.tracker.vehicle_now(t)
        if pose is None:
            return None
        c = self.config
        g = self._g
        if (wait := self._wait(g, veh)) is not None:
            return wait
        moving = (0.0, 0.0)  # the target's velocity: a deck predicted or reported on the move is met, not trailed
        base = self.search_pattern.ceiling_m(c.mission.takeoff_altitude_m, self._focal)  # where it can see the tag
        alt = self.search_pattern.altitude_m(base)  # lower while nothing is found
        chase = None
        hinted = g is not None and self.tracker.hint_age(t) <= c.deck.hint_fresh_s
        # the chase only when no fresh hint wins: its target is where the square starts if the chase finds nothing
        if not hinted and g is not None and g["age"] <= c.deck.coast_s + c.mission.lost_grace_s + c.deck.chase_s:
            chase = self.chase.target(g["est"], t, self.search_pattern.footprint_half_m(alt, self._focal, self._size))
        if hinted:
            target, moving = g["est"].position_ned[:2], g["est"].velocity_ne  # the rover reports where it is
        elif chase is not None:
            target, moving = chase  # where the deck should be: chase it first
            self._chasing = True
        elif c.deck.search_pattern:
            if self._chasing:  # the chase found nothing: the square starts where the deck should have been
                self.search_pattern.restart(self.chase.last_target)
                self._chasing = False
            target = self.search_pattern.waypoint(pose, base, self._focal, self._size, t)
        else:
            return None
        if target is None:
            return None
        return steer_to(target, pose, veh, self.drag, c, alt, moving)

    def home(self, t: float, veh):
        pose = self.tracker.vehicle_now(t)
        if pose is None or self._home is None:
            return None
        c = self.config
        if math.hypot(*(pose.position_ned[:2] - self._home[:2])) < 1.0:
            return LandSetpoint()
        return steer_to(self._home[:2], pose, veh, self.drag, c, c.mission.takeoff_altitude_m)

    def deck_turn_rate(self, t: float) -> float | None:
        g = self._g
        return None if g is None or g["age"] > self.config.deck.coast_s else float(g["est"].turn_rate_rad_s)

    def status(self, active: bool) -> LawStatus:
        g = self._g
        lat = self.tracker.latency.estimate_s if self.config.estimator.latency == "estimate" else None
        if not active or g is None:
            return LawStatus(latency_s=lat)
        return LawStatus(pixel_width=self._pw, height_m=g["h"], tag_id=self._tag, latency_s=lat)


def _tilt(a_n: float, a_e: float, yaw: float, max_tilt_deg: float,
          touchdown: TouchdownTilt | None = None) -> tuple[float, float]:
    """World NED acceleration -> (pitch_deg, roll_deg) in the heading frame, clamped to the tilt limit (and to the
    touchdown tilt in the lean's direction)."""
    af, ar = ned_to_heading(a_n, a_e, yaw)
    if touchdown is not None:
        max_tilt_deg = min(max_tilt_deg, touchdown.limit_deg(af, ar))
    return tilt_deg_of_accel(*bounded_accel(af, ar, max_tilt_deg))

