"""The image laws: steer on the latest frame -- the matrix law (paper, tagland) or the pursuit law (pursuit).

Both take the tracked target from each new frame (target), its image motion (estimators), and
recompute every `grid.update_period_s` (held in between): the matrix law the aim point's cell
command (+ damping, + the optional offset integral), the pursuit law its acceleration command on a
new frame (tagland.control.pursuit) and a descent gate on being centred. Which of the two commands
is chosen once, at construction. The descent law (eq. 11, or its range form) gives the rate and the
final trigger. Frames and signs: tagland.control.matrix_law, tagland.control.pursuit.
"""

from __future__ import annotations

from tagland.config.pilot import PilotConfig
from tagland.control import descent_law
from tagland.control.estimators import OffsetIntegral, RelativeVelocity
from tagland.control.laws import LawStatus, Steer, Verdicts
from tagland.control.matrix_law import command_for_cell
from tagland.control.mission import State
from tagland.control.pursuit import PursuitLaw
from tagland.control.target import Target, target_of
from tagland.vision.grid import cell_of


class ImageLaw:
    def __init__(self, cfg: PilotConfig) -> None:
        self.config = cfg
        self.motion = RelativeVelocity(cfg.grid.damping_filter_s)
        self.integral = OffsetIntegral(cfg.grid.integral_deg_per_m_s, cfg.grid.integral_max_deg)
        self.pursuit = PursuitLaw(cfg.pursuit) if cfg.pursuit.enabled else None
        self.reset()

    def reset(self) -> None:
        self.motion.reset()
        self.integral.reset()
        if self.pursuit is not None:
            self.pursuit.reset()
        self._veh = None
        self._gate = 1.0  # pursuit: fraction of the descent rate allowed (1 = not gated)
        self._pursuit_capture: float | None = None  # capture time of the frame the pursuit command is from
        self._pursuit_cmd = (0.0, 0.0)
        self._target: Target | None = None  # from the last frame that had a usable target
        self._target_capture: float | None = None
        self._new_height: tuple[float, float] | None = None
        self._law_t: float | None = None  # last law update
        self._cmd = (0.0, 0.0)  # held (pitch_deg, roll_deg)
        self._cell: tuple[int, int] | None = None
        self._decision: descent_law.DescentDecision | None = None
        self._size = (640, 480)

    # ---- inputs ----------------------------------------------------------------------------

    def observe(self, obs, t: float, veh, dets, size) -> None:
        self._veh = veh
        if self.pursuit is not None:
            self.pursuit.observe_vehicle(t, veh.vn, veh.ve, veh.roll, veh.pitch, veh.yaw)
        self._new_height = None
        if not dets:
            return
        capture = float(obs.capture_time)
        tgt = target_of(obs, dets, self.config, size)
        self._target, self._target_capture = tgt, capture
        if tgt.height_m is not None:
            self._new_height = (tgt.height_m, capture)
        self._size = size
        if tgt.metres_per_px is not None:
            cx, cy = (size[0] - 1) / 2.0, (size[1] - 1) / 2.0
            self.motion.update(capture, (tgt.aim_px[0] - cx) * tgt.metres_per_px,
                               (tgt.aim_px[1] - cy) * tgt.metres_per_px, tgt.aim_source)
        else:
            self.motion.reset()

    def contact_height(self) -> tuple[float, float] | None:
        return self._new_height

    def verdicts(self, t: float, state, veh) -> Verdicts:
        self._update(t, force=False, tracking=state in (State.TRACK, State.FINAL))
        age = None if self._target_capture is None else t - self._target_capture
        d = self._decision
        return Verdicts(age, final_trigger=d.basis if d is not None and d.phase == "final" else None)

    def entered(self, state, before, veh, t: float) -> None:
        if state is State.TRACK:
            if before is State.SEARCH:
                self.integral.reset()  # a new acquisition
                if self.pursuit is not None:
                    self.pursuit.restart()
            self._update(t, force=True, tracking=True)

    # ---- the law update --------------------------------------------------------------------

    def _update(self, t: float, force: bool, tracking: bool) -> None:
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
            if self.pursuit is not None and tgt.metres_per_px is not None:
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

    # ---- steering --------------------------------------------------------------------------

    def track(self, t: float, veh) -> Steer:
        c = self.config
        rate = self._decision.rate_m_s if self._decision is not None else c.descent.slow_rate_m_s
        return Steer(self._cmd[0], self._cmd[1], rate * self._gate)  # pursuit: descend only when centred

    def final(self, t: float, veh, age: float | None, height_m: float | None) -> Steer:
        m = self.config.mission
        fresh = age is not None and age <= m.track_hold_s
        hold = fresh or m.final_loss_command == "hold"
        cmd = self._cmd if hold else (0.0, 0.0)  # brief loss: level (or held), keep descending
        lim = m.final_max_tilt_deg
        if m.final_level_below_m is not None and (height_m is None or height_m > m.final_level_below_m):
            lim = None  # not yet: keep pace with the deck, level only just before contact
        if lim is not None:
            cmd = (min(max(cmd[0], -lim), lim), min(max(cmd[1], -lim), lim))
        return Steer(cmd[0], cmd[1], self.config.descent.fast_rate_m_s)

    def go_around(self, t: float, veh) -> Steer:
        return Steer(self._cmd[0], self._cmd[1], -self.config.thrust.climb_rate_m_s)  # never asked: no verdict

    def lost(self, t: float, veh) -> Steer | None:
        return None

    def search(self, t: float, veh) -> Steer | None:
        return None

    def home(self, t: float, veh):
        return None

    def deck_turn_rate(self, t: float) -> float | None:
        return None  # the image laws keep no deck estimate

    def status(self, active: bool) -> LawStatus:
        tgt = self._target
        if not active or tgt is None:
            return LawStatus()
        return LawStatus(cell=self._cell, pixel_width=float(tgt.detection.pixel_width), height_m=tgt.height_m,
                         tag_id=tgt.detection.tag_id)
