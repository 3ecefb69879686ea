"""The pilot: a pure, synchronous core, `step(observation, t) -> setpoint`. No I/O, no clock.

Each step: sanitise the input (safety), take the tracked target from a new frame (target), let the
mission decide its state (mission), then build that state's setpoint:

- track / final: the matrix law's pitch/roll for the aim point's cell (+ damping), recomputed every
  `grid.update_period_s` and held in between (the caller steps at 10 Hz or faster); yaw held;
  thrust from the descent law's rate through the vertical-speed loop (thrust); with
  `pursuit.enabled` the pitch/roll come from the pursuit law instead (pursuit) and the rate is gated
  on being centred;
- lost: level (or braking), hold altitude; search after a loss: climb back level, then HOLD.
Time `t` is the caller's (simulated or wall) seconds; it never runs backwards inside the pilot.
"""

from __future__ import annotations

import math

from tagland.config.pilot import PilotConfig
from tagland.control import descent_law, safety
from tagland.control.estimators import DeckContact, OffsetIntegral, RelativeVelocity
from tagland.control.matrix_law import command_for_cell
from tagland.control.mission import Facts, Mission, State
from tagland.control.pursuit import PursuitLaw
from tagland.control.touchdown import YawFollower
from tagland.control.target import Target, target_of
from tagland.control.thrust import VerticalSpeedController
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
from tagland.vision.grid import cell_of


class Pilot:
    def __init__(self, config: PilotConfig) -> None:
        self.config = config
        self.mission = Mission(config)
        self.vertical = VerticalSpeedController(config.thrust)
        self.motion = RelativeVelocity(config.grid.damping_filter_s)
        self.integral = OffsetIntegral(config.grid.integral_deg_per_m_s, config.grid.integral_max_deg)
        self.pursuit = PursuitLaw(config.pursuit)  # used only when config.pursuit.enabled
        self.yaw_follow = YawFollower(config.mission.touchdown_yaw_lead_s)
        m = config.mission
        self.contact = DeckContact(m.touchdown_height_m, m.touchdown_speed_fraction, m.touchdown_confirm_s)
        self.reset()

    def reset(self) -> None:
        self.mission.reset()
        self.vertical.reset()
        self.motion.reset()
        self.contact.reset()
        self.integral.reset()
        self.pursuit.reset()
        self.yaw_follow.reset()
        self._veh = safety.clean_vehicle(None)
        self._gate = 1.0  # pursuit: fraction of the descent rate allowed (1 = not gated)
        self._pursuit_capture: float | None = None  # capture time of the frame the pursuit command is from
        self._pursuit_cmd = (0.0, 0.0)
        self._t: float | None = None
        self._last_capture: float | None = None  # capture time of the last frame used
        self._target: Target | None = None  # from the last frame that had a usable target
        self._target_capture: float | None = None
        self._law_t: float | None = None  # last law update
        self._cmd = (0.0, 0.0)  # held (pitch_deg, roll_deg)
        self._cell: tuple[int, int] | None = None
        self._decision: descent_law.DescentDecision | None = None
        self._yaw_ref: float | None = None
        self._climbing = False
        self._size = (640, 480)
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
        if self.config.pursuit.enabled:
            self.pursuit.observe_vehicle(t, veh.vn, veh.ve, veh.roll, veh.pitch, veh.yaw)
        self._take_frame(obs, t)
        before = self.mission.state
        self._maybe_update_law(t, force=False, tracking=before in (State.TRACK, State.FINAL))
        age = None if self._target_capture is None else t - self._target_capture
        trigger = self._decision.basis if self._decision is not None and self._decision.phase == "final" else None
        contact = self.contact.update(t, veh.vz, self.config.descent.fast_rate_m_s, before is State.FINAL)
        self.mission.decide(Facts(t, veh, age, trigger, contact))
        state = self.mission.state
        if state is not before:
            self._enter(state, before, veh, t)
        self._vz_des = None
        sp = safety.bound(self._setpoint(state, veh, t, age), self.config)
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

    def _take_frame(self, obs: Observation, t: float) -> None:
        if not isinstance(obs, Observation):
            return
        size = safety.image_size(obs)
        if size is None or not safety.fresh_frame(obs, t, self._last_capture, self.config):
            return
        capture = float(obs.capture_time)
        self._last_capture = capture
        try:
            dets = [d for d in obs.detections if safety.usable_detection(d, size, self.config)]
        except TypeError:
            dets = []
        if not dets:
            return
        tgt = target_of(obs, dets, self.config, size)
        self._target, self._target_capture = tgt, capture
        if tgt.height_m is not None:
            self.contact.observe(tgt.height_m, capture)
        self._size = size
        if tgt.metres_per_px is not None:
            cx, cy = (size[0] - 1) / 2.0, (size[1] - 1) / 2.0
            self.motion.update(capture, (tgt.aim_px[0] - cx) * tgt.metres_per_px,
                               (tgt.aim_px[1] - cy) * tgt.metres_per_px, tgt.aim_source)
        else:
            self.motion.reset()

    def _maybe_update_law(self, t: float, force: bool, tracking: bool) -> None:
        """Recompute cell, command and descent decision from the latest target, every update period.

        The offset integral accumulates only while tracking a fresh target.
        """
        g = self.config.grid
        if self._target is None:
            return
        if not force and self._law_t is not None and t - self._law_t < g.update_period_s - 1e-9:
            return
        self._law_t = t
        tgt = self._target
        w, h = self._size
        self._cell = cell_of(tgt.aim_px[0], tgt.aim_px[1], w, h, g.size)
        if self._cell is None:  # cannot happen for a clamped point; stay level rather than guess
            self._cmd = (0.0, 0.0)
        else:
            pitch, roll = command_for_cell(*self._cell, size=g.size, profile=g.profile,
                                           max_tilt_deg=g.max_tilt_deg, center_rule=g.center_rule)
            vel = self.motion.velocity
            if g.damping_deg_per_m_s > 0 and vel is not None:
                # camera x right = body right (roll +), camera y down = body backward (pitch +)
                lim = g.damping_max_deg
                roll += min(max(g.damping_deg_per_m_s * vel[0], -lim), lim)
                pitch += min(max(g.damping_deg_per_m_s * vel[1], -lim), lim)
            fresh = self._target_capture is not None and t - self._target_capture <= self.config.mission.track_hold_s
            if tracking and fresh and tgt.metres_per_px is not None:
                ex, ey = tgt.aim_px[0] - (w - 1) / 2.0, tgt.aim_px[1] - (h - 1) / 2.0
                self.integral.update(t, ex * tgt.metres_per_px, ey * tgt.metres_per_px, 2 * g.update_period_s)
            else:
                self.integral.pause()
            ir, ip = self.integral.contribution
            self._cmd = (pitch + ip, roll + ir)
            if self.config.pursuit.enabled and tgt.metres_per_px is not None:
                if self._target_capture != self._pursuit_capture:  # a new frame; else hold the command
                    self._pursuit_capture = self._target_capture
                    self._pursuit_cmd = self._pursue(t, tgt, tracking and fresh)
                self._cmd = self._pursuit_cmd
        self._decision = descent_law.decide(self.config.descent, float(tgt.detection.pixel_width), tgt.height_m)

    def _pursue(self, t: float, tgt: Target, integrate: bool) -> tuple[float, float]:
        """The pursuit law's (pitch_deg, roll_deg); also sets the descent gate."""
        w, h = self._size
        mpp = tgt.metres_per_px
        # camera x right = body right, camera y down = body backward
        e_fr = (-(tgt.aim_px[1] - (h - 1) / 2.0) * mpp, (tgt.aim_px[0] - (w - 1) / 2.0) * mpp)
        vel = self.motion.velocity
        v_fr = (-vel[1], vel[0]) if vel is not None else None
        veh = self._veh
        self._gate = self.pursuit.descent_gate(e_fr, tgt.height_m)
        return self.pursuit.command(t, e_fr, v_fr, tgt.height_m, veh.vn, veh.ve, veh.yaw,
                                    self.config.grid.max_tilt_deg, integrate)

    def _enter(self, state: State, before: State, veh, t: float) -> None:
        if state is State.TRACK:
            if self._yaw_ref is None and self.config.grid.yaw == "hold":
                self._yaw_ref = veh.yaw
            if before is State.SEARCH:
                self.integral.reset()  # a new acquisition
                self.pursuit.restart()
            self._maybe_update_law(t, force=True, tracking=True)
        if state is State.SEARCH:
            self._climbing = before is State.LOST

    # ---- setpoints -------------------------------------------------------------------------

    def _yaw(self, veh) -> float:
        if self.config.grid.yaw == "zero":
            return 0.0
        if self._yaw_ref is None:
            self._yaw_ref = veh.yaw
        return self._yaw_ref if self._yaw_ref is not None else 0.0

    def _attitude(self, pitch_deg: float, roll_deg: float, vz_des: float, veh, t: float) -> AttitudeSetpoint:
        lim = self.config.grid.max_tilt_deg
        pitch = math.radians(min(max(pitch_deg, -lim), lim))
        roll = math.radians(min(max(roll_deg, -lim), lim))
        self._vz_des = vz_des
        thrust = self.vertical.thrust(vz_des, veh.vz, roll, pitch, t)
        return AttitudeSetpoint(roll=roll, pitch=pitch, yaw=self._yaw(veh), thrust=thrust)

    def _brake(self, veh) -> tuple[float, float]:
        k = self.config.mission.lost_brake_deg_per_m_s
        if k <= 0 or veh.vn is None or veh.ve is None:
            return 0.0, 0.0
        yaw = veh.yaw or 0.0
        fwd = veh.vn * math.cos(yaw) + veh.ve * math.sin(yaw)
        right = -veh.vn * math.sin(yaw) + veh.ve * math.cos(yaw)
        return k * fwd, -k * right  # nose up against forward motion, roll against sideways motion

    def _setpoint(self, state: State, veh, t: float, age: float | None) -> Setpoint:
        c = self.config
        if state is State.TAKEOFF:
            return TakeoffSetpoint(c.mission.takeoff_altitude_m)
        if state is State.SEARCH:
            alt = veh.altitude_m
            m = c.mission
            if self._climbing and alt is not None and alt < m.takeoff_altitude_m - m.altitude_tolerance_m:
                return self._attitude(*self._brake(veh), -c.thrust.climb_rate_m_s, veh, t)
            self._climbing = False
            return HoldSetpoint()
        if state is State.TRACK:
            rate = self._decision.rate_m_s if self._decision is not None else c.descent.slow_rate_m_s
            if c.pursuit.enabled:
                rate *= self._gate  # descend only when centred, otherwise hold the height
            return self._attitude(*self._cmd, rate, veh, t)
        if state is State.FINAL:
            fresh = age is not None and age <= c.mission.track_hold_s
            hold = fresh or c.mission.final_loss_command == "hold"
            cmd = self._cmd if hold else (0.0, 0.0)  # brief loss: level (or held), keep descending
            lim = c.mission.final_max_tilt_deg
            below = c.mission.final_level_below_m
            if below is not None and (self.contact.height_m is None or self.contact.height_m > below):
                lim = None  # not yet: keep pace with the deck, level only just before contact
            if lim is not None:
                cmd = (min(max(cmd[0], -lim), lim), min(max(cmd[1], -lim), lim))
            return self._attitude(*cmd, c.descent.fast_rate_m_s, veh, t)
        if state is State.TOUCHDOWN:  # on the deck: level, minimum thrust, let the land detector work
            follow = c.mission.touchdown_yaw == "follow" and veh.yaw is not None
            yaw = self.yaw_follow.setpoint(t, veh.yaw) if follow else self._yaw(veh)
            return AttitudeSetpoint(roll=0.0, pitch=0.0, yaw=yaw, thrust=c.thrust.min_thrust)
        if state is State.LOST:
            return self._attitude(*self._brake(veh), 0.0, veh, t)
        if state is State.LAND:
            return LandSetpoint()
        if state is State.ABORT:
            return LandSetpoint() if c.mission.abort_action == "land" else HoldSetpoint()
        if state is State.LANDED:
            return LandSetpoint() if veh.armed else IdleSetpoint()
        return IdleSetpoint()

    def _publish(self, state: State, sp: Setpoint) -> None:
        tgt = self._target
        active = state in (State.TRACK, State.FINAL) and tgt is not None
        if self._log_n != self.mission.count:  # copy the log only when it changed
            self._log, self._log_n = tuple(self.mission.transitions), self.mission.count
        self._status = PilotStatus(
            state=state,
            cell=self._cell if active else None,
            pixel_width=float(tgt.detection.pixel_width) if active else None,
            height_estimate_m=tgt.height_m if active else None,
            tracked_tag_id=tgt.detection.tag_id if active else None,
            command_pitch_deg=math.degrees(sp.pitch) if isinstance(sp, AttitudeSetpoint) else None,
            command_roll_deg=math.degrees(sp.roll) if isinstance(sp, AttitudeSetpoint) else None,
            descent_rate_m_s=self._vz_des,
            transitions=self._log,
        )
