"""The pilot: a pure, synchronous core, `step(observation, t) -> setpoint`. No I/O, no clock.

Each step: sanitise the input (safety), hand the observation to the law (chosen once from the
configuration, tagland.control.laws: the image laws or the deck law), let the mission decide its
state on the law's verdicts (mission), then build that state's setpoint:

- track / final / go-around: the law's pitch/roll, its downward speed through the vertical-speed
  loop (thrust), its yaw or the pilot's yaw rule;
- touchdown: level (levelled first with thrust to do it, if so configured), minimum thrust, the yaw
  held or following the vehicle's;
- lost: the law's, or level (or braking) holding the altitude; search: the law's, or climb back
  level after a loss, then HOLD; abort: HOLD, LAND, or the law's way home.
Time `t` is the caller's (simulated or wall) seconds; it never runs backwards inside the pilot.
"""

from __future__ import annotations

import math

from tagland.config.pilot import PilotConfig
from tagland.control import safety
from tagland.control.deck_law import DeckLaw
from tagland.control.estimators import DeckContact
from tagland.control.image_law import ImageLaw
from tagland.control.laws import Law, Steer
from tagland.control.mission import Facts, Mission, State
from tagland.control.touchdown import YawFollower
from tagland.control.thrust import VerticalSpeedController
from tagland.frames import ned_to_heading, tilt_deg
from tagland.types import (
    AttitudeSetpoint,
    HoldSetpoint,
    IdleSetpoint,
    LandSetpoint,
    Observation,
    PilotStatus,
    Setpoint,
    TakeoffSetpoint,
)


def make_law(cfg: PilotConfig) -> Law:
    """The steering law, chosen once: the deck law, or the image laws (matrix / pursuit)."""
    return DeckLaw(cfg) if cfg.law == "deck" else ImageLaw(cfg)


class Pilot:
    def __init__(self, config: PilotConfig) -> None:
        self.config = config
        self.mission = Mission(config)
        self.vertical = VerticalSpeedController(config.thrust)
        self.law = make_law(config)
        self.yaw_follow = YawFollower(config.mission.touchdown_yaw_lead_s)
        m = config.mission
        self.contact = DeckContact(m.touchdown_height_m, m.touchdown_speed_fraction, m.touchdown_confirm_s)
        self.reset()

    def reset(self) -> None:
        self.mission.reset()
        self.vertical.reset()
        self.contact.reset()
        self.law.reset()
        self.yaw_follow.reset()
        self._veh = safety.clean_vehicle(None)
        self._t: float | None = None
        self._last_capture: float | None = None  # capture time of the last frame used
        self._yaw_ref: float | None = None
        self._climbing = False
        self._touched = False  # a touchdown on the deck came before LANDED
        self._levelling = False  # on the deck, still levelling before the thrust is cut
        self._vz_des: float | None = None  # downward speed asked of the vertical loop this step
        self._log: tuple = ()
        self._log_n = 0
        self._status = PilotStatus(state=State.INIT)

    @property
    def status(self) -> PilotStatus:
        return self._status

    # ---- the step --------------------------------------------------------------------------

    def step(self, obs: Observation, t: float) -> Setpoint:
        t = self._clock(t)
        veh = safety.clean_vehicle(getattr(obs, "vehicle", None))
        self._veh = veh
        self._take_frame(obs, t, veh)
        before = self.mission.state
        v = self.law.verdicts(t, before, veh)
        contact = self.contact.update(t, veh.vz, self.config.descent.fast_rate_m_s, before is State.FINAL)
        self.mission.decide(Facts(t, veh, v.target_age_s, v.final_trigger, contact, v.go_around, v.resume, v.decline,
                                  v.dropped))
        state = self.mission.state
        if state is not before:
            self._enter(state, before, veh, t)
        self._vz_des = None
        sp = safety.bound(self._setpoint(state, veh, t, v.target_age_s), self.config)
        self._publish(state, sp)
        return sp

    def _clock(self, t: float) -> float:
        try:
            t = float(t)
        except (TypeError, ValueError):
            t = math.nan
        if not math.isfinite(t):
            t = self._t if self._t is not None else 0.0
        self._t = t if self._t is None else max(self._t, t)
        return self._t

    def _take_frame(self, obs: Observation, t: float, veh) -> None:
        """Hand the law the observation, and the usable detections when it carries a new frame."""
        if not isinstance(obs, Observation):
            return
        dets = None
        size = safety.image_size(obs)
        if size is not None and safety.fresh_frame(obs, t, self._last_capture, self.config):
            self._last_capture = float(obs.capture_time)
            try:
                dets = [d for d in obs.detections if safety.usable_detection(d, size, self.config)]
            except TypeError:
                dets = []
        self.law.observe(obs, t, veh, dets, size)
        seen = self.law.contact_height()
        if seen is not None:
            self.contact.observe(*seen)

    def _enter(self, state: State, before: State, veh, t: float) -> None:
        if state is State.TRACK and self._yaw_ref is None and self.config.grid.yaw == "hold":
            self._yaw_ref = veh.yaw
        if state is State.TOUCHDOWN:
            self.yaw_follow.reset()  # anchored at this contact
            self._touched = True
            self._levelling = self.config.mission.touchdown_level_s > 0.0
        self.law.entered(state, before, veh, t)
        if state is State.SEARCH:
            self._climbing = before is State.LOST

    # ---- setpoints -------------------------------------------------------------------------

    def _on_deck(self, veh, t: float) -> AttitudeSetpoint:
        c = self.config
        follow = c.mission.touchdown_yaw == "follow" and veh.yaw is not None
        yaw = self.yaw_follow.setpoint(t, veh.yaw, self.law.deck_turn_rate(t)) if follow else self._yaw(veh)
        return AttitudeSetpoint(roll=0.0, pitch=0.0, yaw=yaw, thrust=self._deck_thrust(veh, t))

    def _deck_thrust(self, veh, t: float) -> float:
        """min_thrust, once level: a lean the skids met the deck with is first levelled with thrust to do it."""
        m, th = self.config.mission, self.config.thrust
        if self._levelling:
            s = self.mission
            self._levelling = (s.state is State.TOUCHDOWN and t - s.entered_t < m.touchdown_level_s
                               and tilt_deg(veh.roll, veh.pitch) > m.touchdown_level_deg)
        return max(th.min_thrust, m.touchdown_level_thrust * self.vertical.hover) if self._levelling else th.min_thrust

    def _yaw(self, veh) -> float:
        if self.config.grid.yaw == "zero":
            return 0.0
        if self._yaw_ref is None:
            self._yaw_ref = veh.yaw
        return self._yaw_ref if self._yaw_ref is not None else 0.0

    def _attitude(self, pitch_deg: float, roll_deg: float, vz_des: float, veh, t: float,
                  yaw: float | None = None) -> AttitudeSetpoint:
        lim = self.config.grid.max_tilt_deg
        pitch = math.radians(min(max(pitch_deg, -lim), lim))
        roll = math.radians(min(max(roll_deg, -lim), lim))
        self._vz_des = vz_des
        thrust = self.vertical.thrust(vz_des, veh.vz, roll, pitch, t)
        return AttitudeSetpoint(roll=roll, pitch=pitch, yaw=self._yaw(veh) if yaw is None else yaw, thrust=thrust)

    def _steer(self, s: Steer, veh, t: float) -> AttitudeSetpoint:
        return self._attitude(s.pitch_deg, s.roll_deg, s.rate_m_s, veh, t, s.yaw)

    def _brake(self, veh) -> tuple[float, float]:
        k = self.config.mission.lost_brake_deg_per_m_s
        if k <= 0 or veh.vn is None or veh.ve is None:
            return 0.0, 0.0
        yaw = veh.yaw or 0.0
        fwd, right = ned_to_heading(veh.vn, veh.ve, yaw)
        return k * fwd, -k * right  # nose up against forward motion, roll against sideways motion

    def _setpoint(self, state: State, veh, t: float, age: float | None) -> Setpoint:
        c = self.config
        if state is State.TAKEOFF:
            return TakeoffSetpoint(c.mission.takeoff_altitude_m)
        if state is State.SEARCH:
            steer = self.law.search(t, veh)
            if steer is not None:
                return self._steer(steer, veh, t)
            alt = veh.altitude_m
            m = c.mission
            if self._climbing and alt is not None and alt < m.takeoff_altitude_m - m.altitude_tolerance_m:
                return self._attitude(*self._brake(veh), -c.thrust.climb_rate_m_s, veh, t)
            self._climbing = False
            return HoldSetpoint()
        if state is State.TRACK:
            return self._steer(self.law.track(t, veh), veh, t)
        if state is State.FINAL:
            return self._steer(self.law.final(t, veh, age, self.contact.height_m), veh, t)
        if state is State.GO_AROUND:
            return self._steer(self.law.go_around(t, veh), veh, t)
        if state is State.TOUCHDOWN:  # on the deck: level, minimum thrust, let the land detector work
            return self._on_deck(veh, t)
        if state is State.LOST:
            steer = self.law.lost(t, veh)
            return self._steer(steer, veh, t) if steer is not None else self._attitude(*self._brake(veh), 0.0, veh, t)
        if state is State.LAND:
            return LandSetpoint()
        if state is State.ABORT:
            if c.mission.abort_action == "home":
                way = self.law.home(t, veh)
                if isinstance(way, Steer):
                    return self._steer(way, veh, t)
                return way if way is not None else HoldSetpoint()
            return LandSetpoint() if c.mission.abort_action == "land" else HoldSetpoint()
        if state is State.LANDED:
            if not veh.armed:
                return IdleSetpoint()
            # on a deck that turns, LAND's held yaw would twist the skids: keep turning with it until disarmed
            return self._on_deck(veh, t) if self._touched and c.mission.landed_setpoint == "touchdown" else LandSetpoint()
        return IdleSetpoint()

    def _publish(self, state: State, sp: Setpoint) -> None:
        active = state in (State.TRACK, State.FINAL, State.GO_AROUND)
        law = self.law.status(active)
        if self._log_n != self.mission.count:  # copy the log only when it changed
            self._log, self._log_n = tuple(self.mission.transitions), self.mission.count
        self._status = PilotStatus(
            state=state,
            cell=law.cell,
            pixel_width=law.pixel_width,
            height_estimate_m=law.height_m,
            tracked_tag_id=law.tag_id,
            command_pitch_deg=math.degrees(sp.pitch) if isinstance(sp, AttitudeSetpoint) else None,
            command_roll_deg=math.degrees(sp.roll) if isinstance(sp, AttitudeSetpoint) else None,
            descent_rate_m_s=self._vz_des,
            transitions=self._log,
            latency_estimate_s=law.latency_s,
        )
