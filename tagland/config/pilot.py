"""The pilot's configuration: the matrix law, the descent law, thrust, the mission, safety.

Three presets (`PRESETS`):

- ``paper``: the law exactly as printed (section 3, eq. 9-11, Figure 8): aim at the tracked tag's
  centre, linear +-30 deg cell commands, eq. 11's pixel-width thresholds (77 px -> 0.125/0.833 m/s),
  PX4 LAND (position-holding) once Pw > 100 px, yaw 0.
- ``tagland``: the closest variant that meets the paper's claim: the same cell law aimed at the
  board centre, plus a damping term from the target's image motion (the cell law alone is a pure
  proportional pull, damped by nothing but drag); the descent law in metres
  (range from the known tag size), with thresholds that coincide with 77/100 px for the 0.5 m
  reference tag and the default camera (fx 205.46 px), so it is not fooled when the small tag
  replaces the large one; the results section's rates; track to touchdown instead of LAND (LAND
  holds the position where it was sent while the deck keeps going), cutting thrust on contact.
- ``pursuit``: the same mission with the pursuit law (`PursuitConfig`, tagland.control.pursuit) in place
  of the cell command: the deck's velocity and turn fed forward with an online drag and wind fit, a
  height-scheduled PD, descent gated on being centred, the yaw turning with the deck once on it.

Frames: angles are body FRD in world NED (positive pitch = nose up), rates are downward m/s.
"""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import Field, ValidationInfo, field_validator, model_validator

from tagland.config.base import StrictModel, validate
from tagland.config.deck import AirframeConfig, DeckLawConfig, EstimatorConfig
from tagland.config.pursuit import PursuitConfig
from tagland.errors import UserError

# Default camera of the project (640x480, HFOV 2.0 rad): fx = 320 / tan(1.0).
DEFAULT_FOCAL_PX = 320.0 / math.tan(1.0)
REFERENCE_TAG_M = 0.5  # the board's large tag (black-border edge)


class GridLawConfig(StrictModel):
    """Matrix law (eq. 2-4, 8-10, Figure 4): the cell holding the aim point -> pitch and roll."""

    center_rule: Literal["odd", "between"] = Field(
        "odd",
        description="Which cell is the centre: 'odd' = the middle cell, only for odd N (the paper's 11); "
        "'between' = the centre lies between cells, offsets are i - (N-1)/2 (needed for even N).",
    )
    size: int = Field(11, ge=1, le=101, description="N of the N x N matrix (paper: 11).")
    profile: Literal["linear", "table"] = Field(
        "linear", description="'linear' = eq. 9-10; 'table' = Figure 4's levels 0, .1, .2, .3, .4, .6."
    )
    max_tilt_deg: float = Field(
        30.0, gt=0.0, lt=90.0, description="Command at the edge cell, degrees (paper: 30 = 0.5 x eq. 8's 60)."
    )
    aim: Literal["tag", "board"] = Field(
        "tag",
        description="Point whose cell is used: 'tag' = the tracked tag's centre (paper); 'board' = "
        "Observation.board_center_px, falling back to the tag centre (the board centre is the landing target).",
    )
    damping_deg_per_m_s: float = Field(
        0.0, ge=0.0, le=60.0,
        description="Deviation: extra tilt per m/s of the target's horizontal motion relative to the "
        "vehicle (from the aim point's image motion scaled to metres). 0 = the paper (no damping).",
    )
    integral_deg_per_m_s: float = Field(
        0.0, ge=0.0, le=60.0,
        description="Deviation: extra tilt per metre-second of the aim point's integrated offset (metres at the "
        "target's depth), so following a moving deck needs no steady offset. 0 = the paper.",
    )
    integral_max_deg: float = Field(10.0, ge=0.0, lt=90.0, description="Clamp of the integral term, degrees.")
    damping_filter_s: float = Field(0.2, ge=0.0, le=5.0, description="Low-pass time constant of that motion, s.")
    damping_max_deg: float = Field(10.0, ge=0.0, lt=90.0, description="Clamp of the damping term, degrees.")
    update_period_s: float = Field(0.1, gt=0.0, le=2.0, description="A new command every this many s (paper: 0.1).")
    yaw: Literal["zero", "hold"] = Field(
        "zero", description="Yaw setpoint: 'zero' = north, as the paper; 'hold' = the yaw when tracking started."
    )

    @field_validator("size")
    @classmethod
    def _even_needs_rule(cls, n: int, info: ValidationInfo) -> int:
        if n % 2 == 0 and info.data.get("center_rule") == "odd":
            raise ValueError(f"even N ({n}) has no centre cell; state a centre rule (center_rule = 'between')")
        return n


class DescentConfig(StrictModel):
    """Descent law (eq. 11) and the land trigger; Pw = the tracked tag's mean side length in px."""

    law: Literal["pixel", "range"] = Field(
        "pixel",
        description="'pixel' = eq. 11 on Pw (paper); 'range' = the same thresholds in metres of height above the "
        "tag, from the known tag size (h = f*S/Pw) or pose, so a switch to the small tag does not fool it.",
    )
    fast_above_px: float = Field(77.0, gt=0.0, description="Eq. 11: descend fast once Pw >= this, px.")
    final_above_px: float = Field(100.0, gt=0.0, description="Final approach / LAND once Pw > this, px.")
    slow_rate_m_s: float = Field(0.125, ge=0.0, le=5.0, description="Eq. 11 rate while far, m/s down.")
    fast_rate_m_s: float = Field(0.833, ge=0.0, le=5.0, description="Eq. 11 rate while near, m/s down.")
    reference_tag_m: float = Field(
        REFERENCE_TAG_M, gt=0.0, description="Tag the pixel thresholds are meant for (the large tag), m."
    )
    reference_focal_px: float = Field(
        DEFAULT_FOCAL_PX, gt=0.0, description="Camera the pixel thresholds are meant for (fx), px; also used "
        "when an observation carries no focal length."
    )
    fast_below_m: float | None = Field(
        None, gt=0.0, description="Range law: fast below this height, m. None = f_ref*S_ref/fast_above_px (1.33 m)."
    )
    final_below_m: float | None = Field(
        None, gt=0.0, description="Range law: final approach below this height, m. None = f_ref*S_ref/final_above_px "
        "(1.03 m)."
    )
    range_source: Literal["size", "pose", "auto"] = Field(
        "size", description="Height from 'size' (f*S/Pw), 'pose' (tag/board pose z), or 'auto' (pose if present)."
    )
    final_action: Literal["land", "track"] = Field(
        "land",
        description="When triggered: 'land' = PX4 LAND at the current position (paper); 'track' = keep sending the "
        "cell law while descending at fast_rate_m_s until touchdown.",
    )

    @property
    def fast_height_m(self) -> float:
        return self.fast_below_m or self.reference_focal_px * self.reference_tag_m / self.fast_above_px

    @property
    def final_height_m(self) -> float:
        return self.final_below_m or self.reference_focal_px * self.reference_tag_m / self.final_above_px


class ThrustConfig(StrictModel):
    """Vertical speed -> normalised thrust (attitude mode takes thrust, not a climb rate)."""

    hover_thrust: float = Field(0.5, gt=0.0, lt=1.0, description="Initial hover-thrust estimate (PX4 MPC_THR_HOVER).")
    hover_min: float = Field(0.2, gt=0.0, lt=1.0, description="Lower bound of the hover estimate.")
    hover_max: float = Field(0.8, gt=0.0, lt=1.0, description="Upper bound of the hover estimate.")
    kp_per_m_s: float = Field(
        0.2, ge=0.0, le=5.0, description="Thrust per m/s of vertical-speed error (PX4: 4 m/s^2 per m/s x 0.5/g)."
    )
    ki_per_m: float = Field(
        0.1, ge=0.0, le=5.0, description="Hover-estimate adaptation per m of integrated speed error: a slow "
        "integrator, time constant kp/ki = 2 s (PX4: MPC_Z_VEL_I_ACC 2 m/s^2 per m x 0.5/g)."
    )
    min_thrust: float = Field(
        0.08, ge=0.0, lt=1.0, description="Thrust floor (keeps the rotors spinning), also the touchdown thrust. PX4 "
        "detects landing in OFFBOARD attitude only at or below MPC_MANTHR_MIN + 0.01 (default 0.08 + 0.01; "
        "MulticopterLandDetector::_get_maybe_landed_state): PX4's default MPC_MANTHR_MIN; `tagland fly` takes the "
        "vehicle's own."
    )
    flight_min_thrust: float = Field(
        0.12, ge=0.0, lt=1.0, description="Thrust floor in flight, PX4's MPC_THR_MIN: PX4 (MC_AIRMODE 0) steers "
        "by taking thrust from some rotors, so at min_thrust (0.08) it had too little torque to stop a 39 deg pitch "
        "(faults, a stall: tumbled). min_thrust only once on the deck; the larger of the two in flight."
    )
    max_accel_down_m_s2: float | None = Field(
        None, gt=0.0, le=20.0, description="The vertical loop asks for at most this downward acceleration "
        "(PX4's MPC_ACC_DOWN_MAX 3 m/s^2): thrust >= hover x sqrt(1 - this/g) before tilt compensation (thrust as the "
        "setpoint squared: the cautious reading, tagland.control.thrust), so that every "
        "setpoint keeps the rotors' torque to correct its tilt with, and one held through a 1 s link loss "
        "(COM_OF_LOSS_T) does not drop the vehicle. None: bounded by the floor only."
    )
    max_accel_up_m_s2: float | None = Field(
        None, gt=0.0, le=20.0, description="... and at most this upward one (PX4's MPC_ACC_UP_MAX 4 m/s^2): "
        "thrust <= hover x (1 + this/g) before tilt compensation. None: bounded by max_thrust only."
    )
    max_thrust: float = Field(0.9, gt=0.0, le=1.0, description="Thrust ceiling.")
    climb_rate_m_s: float = Field(1.0, gt=0.0, le=5.0, description="Climb rate back to search altitude, m/s.")

    @model_validator(mode="after")
    def _ordered(self) -> "ThrustConfig":
        if not self.min_thrust < self.max_thrust:
            raise ValueError(f"min_thrust ({self.min_thrust}) must be below max_thrust ({self.max_thrust})")
        if not self.flight_min_thrust < self.max_thrust:
            raise ValueError(f"flight_min_thrust ({self.flight_min_thrust}) must be below max_thrust ({self.max_thrust})")
        if not self.hover_min <= self.hover_thrust <= self.hover_max:
            raise ValueError(f"hover_thrust ({self.hover_thrust}) must lie in [hover_min, hover_max]")
        return self

    @property
    def flight_floor(self) -> float:
        """The thrust floor while airborne: PX4's MPC_THR_MIN, never below the touchdown thrust."""
        return max(self.flight_min_thrust, self.min_thrust)


class MissionConfig(StrictModel):
    """The landing sequence (Figure 8) and its failure handling."""

    takeoff_altitude_m: float = Field(8.0, gt=0.5, le=100.0, description="Take-off / search altitude (paper: 8).")
    altitude_tolerance_m: float = Field(0.3, gt=0.0, le=5.0, description="'At altitude' within this, m.")
    takeoff_settle_s: float = Field(
        3.0, ge=0.0, le=60.0, description="At altitude this long counts as airborne even if the mode is not HOLD."
    )
    takeoff_timeout_s: float = Field(60.0, gt=0.0, le=600.0, description="Abort if not at altitude by then, s.")
    track_hold_s: float = Field(
        0.3, ge=0.0, le=5.0, description="Target missing this long is tolerated in TRACK (command held), s."
    )
    lost_grace_s: float = Field(2.0, ge=0.0, le=60.0, description="LOST: level and hold altitude this long, s.")
    search_timeout_s: float = Field(120.0, gt=0.0, le=3600.0, description="SEARCH this long without a tag: abort.")
    abort_action: Literal["hold", "land", "home"] = Field(
        "hold", description="On abort: 'hold' position (PX4 HOLD), 'land' where it is, or 'home': fly back to the "
        "take-off point and land (laws that can steer there: the deck law; the others hold)."
    )
    final_lost_grace_s: float = Field(
        1.0, ge=0.0, le=10.0, description="FINAL: target missing this long keeps the descent going, s."
    )
    final_loss_command: Literal["level", "hold"] = Field(
        "level", description="FINAL, target briefly missing: fly level, or hold the last command (keeps pace with "
        "the deck while the camera is too close to see the tags).",
    )
    final_max_tilt_deg: float | None = Field(
        None, gt=0.0, lt=90.0,
        description="FINAL: tilt commands clamped to this (the gear, not the body, should meet the deck). "
        "None = grid.max_tilt_deg.",
    )
    final_level_below_m: float | None = Field(
        None, gt=0.0, le=5.0,
        description="FINAL: apply final_max_tilt_deg only once the dead-reckoned height above the tag is below "
        "this (level just before contact, keep pace with the deck until then). None = the whole final approach.",
    )
    touchdown_height_m: float = Field(
        0.5, gt=0.0, le=5.0,
        description="FINAL (track to touchdown): contact is believed only below this height above the tag, dead-"
        "reckoned from the last estimate with the measured vertical speed; must exceed the camera's height above "
        "the deck when landed.",
    )
    touchdown_speed_fraction: float = Field(
        0.3, gt=0.0, lt=1.0, description="Contact: descending slower than this fraction of the commanded rate..."
    )
    touchdown_confirm_s: float = Field(0.2, ge=0.0, le=5.0, description="...for this long, s. Then thrust is cut.")
    touchdown_level_s: float = Field(
        0.0, ge=0.0, le=5.0, description="TOUCHDOWN: for up to this long after contact, a vehicle leaning more than "
        "touchdown_level_deg is levelled with touchdown_level_thrust x the hover estimate before the thrust is cut "
        "to min_thrust, s. PX4 (MC_AIRMODE 0) steers by taking thrust from rotors: cut at once, a wind lean the "
        "skids met the deck with could not be levelled and the vehicle tipped over its skid. 0: cut at once."
    )
    touchdown_level_deg: float = Field(3.0, gt=0.0, le=45.0, description="... level within this, deg.")
    touchdown_level_thrust: float = Field(
        0.5, gt=0.0, lt=1.0, description="... with this fraction of the hover thrust: enough torque to level with, "
        "less than the weight, so the skids stay on the deck."
    )
    touchdown_yaw: Literal["hold", "follow"] = Field(
        "hold", description="TOUCHDOWN (on the deck, thrust cut): 'hold' the tracking yaw, or 'follow' the measured "
        "yaw, so the autopilot does not twist the skids against a deck that turns under them (a rover on a circle "
        "turns at speed/radius; above the land detector's 1.5 m/s the vehicle rides the deck armed)."
    )
    touchdown_yaw_lead_s: float = Field(0.2, ge=0.0, le=2.0, description="touchdown_yaw 'follow': the measured "
                                        "yaw advanced by its measured rate over this, s.")
    landed_setpoint: Literal["land", "touchdown"] = Field(
        "land", description="LANDED after a touchdown, still armed: send PX4 LAND ('land'), or keep the touchdown "
        "setpoint -- level, minimum thrust, the yaw turning with the deck -- until the autopilot disarms "
        "('touchdown'). LAND holds the yaw it starts with: on a turning deck it twists the skids until they slip."
    )
    lost_brake_deg_per_m_s: float = Field(
        0.0, ge=0.0, le=30.0, description="Tilt against horizontal velocity while LOST/climbing (0 = level)."
    )


class SafetyConfig(StrictModel):
    """Input hygiene: what counts as a usable observation."""

    max_observation_age_s: float = Field(0.5, gt=0.0, le=10.0, description="Older detections count as none, s.")
    future_tolerance_s: float = Field(0.05, ge=0.0, le=1.0, description="Capture times this far ahead of t accepted.")
    accept_tag_ids: tuple[int, ...] | None = Field(None, description="Only these tag ids (None = all the vision gives).")


class PilotConfig(StrictModel):
    name: str = Field("custom", description="Preset this came from.")
    law: Literal["image", "deck"] = Field(
        "image", description="'image' = steer on the latest frame (the matrix law, or the pursuit law with "
        "pursuit.enabled); 'deck' = steer on the deck estimate (tagland.control.deck_law)."
    )
    grid: GridLawConfig = GridLawConfig()
    descent: DescentConfig = DescentConfig()
    thrust: ThrustConfig = ThrustConfig()
    mission: MissionConfig = MissionConfig()
    safety: SafetyConfig = SafetyConfig()
    pursuit: PursuitConfig = PursuitConfig()
    estimator: EstimatorConfig = EstimatorConfig()
    deck: DeckLawConfig = DeckLawConfig()
    airframe: AirframeConfig = AirframeConfig()


# The pilot `tagland sim`, `batch` and `fly` fly unless told: the deck pilot (#11). On every benchmark cell where any
# pilot lands it lands more, closer and with fewer crashes than `paper`, `tagland` and `pursuit`; where none lands
# (decks beyond what the airframe can touch down on, tools/physics_bound.py) it declines (`aborted`) or times out,
# never crashing (docs/RESULTS.md "The deck pilot", "The old pilots on the deck benchmark's own seeds"). The paper's
# law as printed stays the `paper` preset, and the matrix law with our fixes `tagland` (the default until 2026-12).
DEFAULT_CONTROLLER = "deck"

PRESETS: dict[str, PilotConfig] = {
    "paper": PilotConfig(name="paper"),
    "tagland": PilotConfig(
        name="tagland",
        # damping 14 deg per m/s: lands the toy point mass of tests/control at drag 0.3-1.4 /s and attitude lag
        # 0.15-0.3 s (6 did not at low drag); in the simulator (paper scenario) 10/10 seeds land 0.24-0.30 m from
        # the board centre, and 6-20 made little difference there. The offset integral also helped the simulator
        # on one day's build but lost the target on the low-drag toy: available, off.
        grid=GridLawConfig(aim="board", damping_deg_per_m_s=14.0, yaw="hold"),
        descent=DescentConfig(
            law="range", slow_rate_m_s=0.4, fast_rate_m_s=1.0, range_source="size", final_action="track"
        ),
    ),
    # pursuit: the deck followed by its velocity (drag and wind fitted online, the deck's acceleration fed
    # forward, PD + integral on the offset), descent gated on being centred, tilt limited in the final
    # approach so the gear, not the body, meets the deck. 40 deg: a 4-5 m/s deck needs 28-33 deg against
    # the rotor drag alone (the autopilot allows 45). README "A faster controller" has the measurements.
    "pursuit": PilotConfig(
        name="pursuit",
        grid=GridLawConfig(aim="board", yaw="hold", max_tilt_deg=40.0),
        descent=DescentConfig(
            law="range", slow_rate_m_s=0.6, fast_rate_m_s=1.0, range_source="size", final_action="track"
        ),
        # touchdown yaw lead 0.4 s ~ 1 / MC_YAW_P (2.8 /s, PX4 and the simulator) + half the pilot period: the
        # yaw error whose rate setpoint equals the deck's turn rate, so the rate integrator does not wind up
        # no final tilt limit: levelling before contact (15 deg, or 25 deg below 0.35-0.5 m) cost the vehicle the
        # deck's speed and it slid off after contact (3 m/s: 0-1/3 landed vs 3/3 without)
        mission=MissionConfig(final_loss_command="hold", touchdown_yaw="follow", touchdown_yaw_lead_s=0.4),
        # no offset integral: the fitted wind push holds the wind, and on a circle an integral lags the turn;
        # descent gate 0.15 m + 0.1 m per m: 0.3 m let it touch down near the board's side edge in wind
        pursuit=PursuitConfig(enabled=True, kp_far_per_s2=1.2, kp_near_per_s2=2.5, kd_per_s=2.0, ki_per_s3=0.0,
                              lead_s=0.5, gate_radius_m=0.15),
    ),
    # deck: the law on the deck estimate (tagland.control.deck_law; docs/RESULTS.md "The deck pilot"). The deck is
    # predicted through short losses (track_hold_s 1.5 s, 2 s of final approach blind: the last metre), the
    # pursuit preset's tilt limit, gains and touchdown yaw; the drag and wind fit are PursuitConfig's defaults.
    "deck": PilotConfig(
        name="deck",
        law="deck",
        grid=GridLawConfig(aim="board", yaw="hold", max_tilt_deg=40.0),
        # commit at 0.6 m, not 1.03: the final approach then lasts 0.4 s, not 0.8, for a gust to carry the vehicle
        # across the deck (wind 1.2 + gust 1.5, tuning seed 3: crashed, touching down 0.29 m across; now landed)
        descent=DescentConfig(law="range", slow_rate_m_s=1.0, fast_rate_m_s=1.0, range_source="size",
                              final_action="track", final_below_m=0.6),
        mission=MissionConfig(final_loss_command="hold", touchdown_yaw="follow", touchdown_yaw_lead_s=0.4,
                              track_hold_s=1.5, final_lost_grace_s=2.0, touchdown_confirm_s=0.1,
                              landed_setpoint="touchdown", touchdown_level_s=0.5),
        # contact confirmed in 0.1 s (one pilot tick), not 0.2: on the deck the law went on tilting 20 deg with
        # 20-40 % thrust for 0.35 s after the skids met it, and pushed the vehicle across it (wind 2.5 + gust 1.5)
        # drag at least 0.6 /s (the airframe's rotor drag is ~1.3 /s): in gusts the fit otherwise let k fall to 0.1
        # and put everything in the wind push, and the vehicle hung 5-9 m upwind of the deck (wind 3 + gust 1.5)
        pursuit=PursuitConfig(drag_min_per_s=0.6),
        # PX4's own vertical limits (MPC_ACC_DOWN_MAX 3, MPC_ACC_UP_MAX 4 m/s^2): a go-around's climb turning into a
        # descent asked 0.08 thrust at 26 deg of pitch, a 1.5 s link loss held it, and the vehicle fell 3.8 m onto
        # the deck (faults, tuning index 19)
        thrust=ThrustConfig(max_accel_down_m_s2=3.0, max_accel_up_m_s2=4.0),
    ),
}


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def pilot_config(
    controller: str, profile: str | None = None, overrides: dict[str, Any] | None = None, source: str = "pilot"
) -> PilotConfig:
    """The preset `controller` with the matrix-law `profile` and optional nested `overrides` applied.

    Raises UserError naming the preset, the profile or the overridden field.
    """
    if controller not in PRESETS:
        raise UserError(f"controller: unknown pilot preset '{controller}' (choose from {', '.join(PRESETS)})")
    data = PRESETS[controller].model_dump()
    if profile is not None:
        if profile not in ("linear", "table"):
            raise UserError(f"profile: unknown matrix-law profile '{profile}' (choose from linear, table)")
        data["grid"]["profile"] = profile
    if overrides:
        data = _merge(data, overrides)
    return validate(PilotConfig, data, source)
