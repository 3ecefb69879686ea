"""The deck-estimate pilot's configuration (the 'deck' preset): the estimator and the law on it.

Frames: world NED; heights above the deck in m; angles in degrees unless the name says rad.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from tagland.config.base import StrictModel
from tagland.config.vision import BoardConfig


class EstimatorConfig(StrictModel):
    """The deck estimator (tagland.control.deck_estimator) and the measurements it is fed (deck_measurement).

    Process noise q_* are spectral densities (variance per second) of the CTRA model's states; the
    measurement sigmas grow with the height above the deck (a 10 px tag at 8 m is coarse).
    """

    max_lag_s: float = Field(0.5, ge=0.0, le=2.0, description="Measurements up to this late are fused at their "
                             "own time (PX4's vision target estimator: 0.5 s).")
    gate_scale: float = Field(1.0, gt=0.0, le=100.0, description="NIS gate = this x the chi-square 99.9 % bound.")
    reinit_after_s: float = Field(1.0, gt=0.0, le=30.0, description="Every measurement rejected this long: "
                                  "start the track again from the newest.")
    init_position_var: float = Field(1.0, gt=0.0, le=1e4, description="Position variance before the first fix, m^2.")
    init_speed_sigma_m_s: float = Field(3.0, gt=0.0, le=40.0, description="Speed prior sigma, m/s.")
    init_turn_sigma_rad_s: float = Field(0.5, gt=0.0, le=3.0, description="Turn-rate prior sigma, rad/s.")
    init_accel_sigma_m_s2: float = Field(1.0, gt=0.0, le=15.0, description="Acceleration prior sigma, m/s^2.")
    q_position: float = Field(0.001, ge=0.0, le=100.0, description="Position process noise, m^2/s.")
    q_speed: float = Field(0.01, ge=0.0, le=100.0, description="Speed process noise, (m/s)^2/s.")
    q_heading: float = Field(0.001, ge=0.0, le=10.0, description="Heading process noise, rad^2/s.")
    q_turn: float = Field(0.02, ge=0.0, le=10.0, description="Turn-rate process noise, (rad/s)^2/s.")
    q_accel: float = Field(0.2, ge=0.0, le=100.0, description="Acceleration process noise, (m/s^2)^2/s.")
    q_heave: float = Field(0.05, ge=0.0, le=100.0, description="Vertical-speed process noise, (m/s)^2/s.")
    accel_tau_s: float = Field(2.0, gt=0.0, le=100.0, description="The along-track acceleration decays with this.")
    turn_tau_s: float = Field(10.0, gt=0.0, le=1000.0, description="The turn rate decays with this (coasting).")
    heave_tau_s: float = Field(1.0, gt=0.0, le=100.0, description="The vertical speed decays with this.")
    max_position_var: float = Field(100.0, gt=0.0, le=1e6, description="Cap of the position variance, m^2.")
    position_sigma_m: float = Field(0.03, gt=0.0, le=10.0, description="Board position sigma at the deck, m ...")
    position_sigma_per_m: float = Field(0.01, ge=0.0, le=1.0, description="... plus this per m of height.")
    depth_sigma_per_m: float = Field(0.02, ge=0.0, le=1.0, description="Board depth sigma per m of height.")
    yaw_sigma_rad: float = Field(0.03, gt=0.0, le=3.0, description="Board yaw sigma at the deck, rad ...")
    yaw_sigma_per_m: float = Field(0.02, ge=0.0, le=1.0, description="... plus this per m of height.")
    latency_sigma_s: float = Field(0.02, ge=0.0, le=1.0, description="Uncertainty of the frame time: adds the "
                                   "vehicle's speed x this to the position sigma.")
    camera_offset_frd_m: tuple[float, float, float] = Field(
        (0.0, 0.0, 0.162), description="The camera's position on the body, FRD, m (the Typhoon H480's gimbal: "
        "0.162 m below the base link)."
    )
    history_s: float = Field(3.0, gt=0.5, le=30.0, description="Vehicle states kept to place frames in time, s.")
    position_smoothing_s: float = Field(2.0, ge=0.0, le=30.0, description="The vehicle's positions are its "
                                        "velocity integrated and pulled towards the autopilot's position with this "
                                        "time constant, s (0: the autopilot's as they come): the deck's frames "
                                        "are placed with them, and an EKF position that wanders by centimetres "
                                        "within 0.5 s made the deck seem to brake in the last metre.")
    position_jump_m: float = Field(0.5, gt=0.0, le=100.0, description="... except that a position this far from the "
                                   "integrated one is a jump (a GNSS glitch), taken at once, m: eased in, a 3 m "
                                   "glitch looked like the deck moving and the vehicle chased it away (faults).")
    latency: Literal["estimate", "fixed"] = Field(
        "estimate", description="Camera latency: 'estimate' online from the data (frames stamped on arrival), or "
        "'fixed' at latency_s."
    )
    latency_s: float = Field(0.0, ge=0.0, le=1.0, description="The latency 'fixed' uses, and the estimate's start, s.")
    latency_max_s: float = Field(0.5, ge=0.0, le=1.0, description="Largest latency the estimate considers, s.")
    latency_step_s: float = Field(0.005, gt=0.0, le=0.1, description="Resolution of the latency search, s.")
    latency_window_s: float = Field(1.5, gt=0.2, le=10.0, description="Each fit of the deck's track spans this, s.")
    latency_memory_s: float = Field(20.0, gt=0.0, le=1000.0, description="The latency cost curve forgets with this, s.")


class AirframeConfig(StrictModel):
    """The airframe's touchdown geometry (FLU body frame, m): the Typhoon H480's, from sim/hexacopter.py.

    The landing skids run along x at y = +-skid_y, their bottom at skid_z - skid_radius; the body is a
    box of half-extents body_half. Tilted beyond the angle at which the body's lower edge reaches the
    plane of the skids' bottom, the body meets the deck first (tagland.control.airframe).
    """

    skid_y_m: float = Field(0.14314, gt=0.0, le=5.0, description="Half track of the skids, m.")
    skid_bottom_z_m: float = Field(-0.219461, lt=0.0, ge=-5.0, description="Lowest skid point, m (FLU z).")
    skid_front_x_m: float = Field(0.145, ge=-5.0, le=5.0, description="Front end of the skids, m.")
    skid_rear_x_m: float = Field(-0.155, ge=-5.0, le=5.0, description="Rear end of the skids, m.")
    body_half_m: tuple[float, float, float] = Field((0.335, 0.335, 0.075), description="Body box half-extents, m.")
    tilt_margin_deg: float = Field(4.0, ge=0.0, le=45.0, description="Touchdown tilt limit = the geometric one in "
                                   "the lean's direction (tagland.control.airframe: 37 deg ahead or aside, 28 towards a "
                                   "corner) minus this, for the attitude loop's overshoot: the body met the deck at "
                                   "29 deg towards a corner (wind, tuning), where 37 less 10 had allowed 27 and more.")
    com_flu_m: tuple[float, float] = Field((-0.0054, -0.0427), description="The centre of mass, (x, z) FLU, m (the "
                                           "composite of sim/hexacopter.py's SDF links: 0.18 m above the skids).")
    gyration_m: float = Field(0.115, gt=0.0, le=5.0, description="Radius of gyration about the centre of mass for "
                              "roll and pitch, m (sqrt(0.0354 kg m^2 / 2.665 kg), sim/hexacopter.py).")
    drag_per_s: float = Field(1.35, gt=0.0, le=10.0, description="The airframe's drag per m/s of airspeed as a "
                              "lean's push, 1/s: how the push the pilot needs changes with the velocity through the "
                              "air (the simulator's Typhoon, tools/physics_bound.py: g tan(tilt) / v is 1.33-1.41 "
                              "from 2 to 6 m/s). Deck intercepts use it when the drag fit's is lower: around a 1 m/s "
                              "deck the fit cannot tell drag from wind and sat at its 0.6 floor in 4.7 m/s of wind.")


class DeckLawConfig(StrictModel):
    """The law on the deck estimate (tagland.control.deck_law): a = k v_deck + b + a_deck + Kp(h) e + Kd v_rel.

    e, v_rel: the deck's predicted position and velocity relative to the vehicle (world NED), a_deck
    its predicted acceleration (turn and speed change), k and b the drag and wind fit of the pursuit
    law (`PursuitConfig.drag_*`). Heights are the camera's above the deck.
    """

    kp_far_per_s2: float = Field(2.0, ge=0.0, le=20.0, description="Kp at and above far_height_m, m/s^2 per m.")
    kp_near_per_s2: float = Field(3.0, ge=0.0, le=20.0, description="Kp at and below near_height_m, m/s^2 per m.")
    far_height_m: float = Field(4.0, gt=0.0, le=100.0, description="Kp schedule: far end, m.")
    near_height_m: float = Field(1.5, gt=0.0, le=100.0, description="Kp schedule: near end, m.")
    p_max_m_s2: float = Field(5.0, ge=0.0, le=30.0, description="Clamp of the proportional term, m/s^2.")
    kd_per_s: float = Field(2.0, ge=0.0, le=20.0, description="Damping on the relative velocity, m/s^2 per m/s.")
    ki_per_s3: float = Field(0.4, ge=0.0, le=20.0, description="Integral of the offset, kept along and across the "
                             "deck's heading (a steady lag turns with the deck), m/s^2 per m s.")
    integral_max_m_s2: float = Field(1.5, ge=0.0, le=30.0, description="Clamp of the integral term, m/s^2.")
    integral_radius_m: float = Field(0.3, gt=0.0, le=50.0, description="The offset is integrated only this close to "
                                     "the deck centre (and within the descent gate), m: the approach's overshoot "
                                     "wound it up the wrong way for the whole descent.")
    gust_tau_s: float = Field(0.2, ge=0.0, le=10.0, description="The air's push fed forward from the vehicle's own "
                              "history (tagland.control.disturbance), low-passed with this, s; 0: the 20 s wind fit's.")
    lead_s: float = Field(0.3, ge=0.0, le=3.0, description="The deck's velocity fed forward is turned this far "
                          "ahead (the vehicle's response lag), s.")
    slow_rate_m_s: float = Field(1.0, ge=0.0, le=5.0, description="Descent rate above descent.fast_height_m, m/s.")
    fast_rate_m_s: float = Field(1.0, ge=0.0, le=5.0, description="Descent rate below it, m/s.")
    settle_per_s: float = Field(1.0, gt=0.0, le=20.0, description="Tracking, the descent slows to this x the "
                                "height above the final height (m/s per m) and waits there for a commit.")
    settle_climb_m_s: float = Field(0.5, ge=0.0, le=5.0, description="... climbing back at most this fast, m/s.")
    final_accel_m_s2: float = Field(2.0, gt=0.0, le=20.0, description="Committed, the descent rate asked grows "
                                    "from the vehicle's at the commit by at most this: a step to 1 m/s cut the lift "
                                    "to 35 % of hover, and with it the tilt's push against the wind (1.9 m/s wind, "
                                    "tuning trial: blown 1.2 m/s across the deck before the skids met it), m/s^2.")
    settle_below_m: float = Field(0.1, ge=0.0, le=5.0, description="The settle aims this far below the final "
                                  "height, so that it crosses it in finite time (aimed at it, it crept ~4 s), m.")
    commit_above_m: float = Field(0.25, ge=0.0, le=5.0, description="A commit may come this far above the final "
                                  "height: on a calm deck (the commit's tests all pass) it is taken on the way down, "
                                  "without the settle's wait; in gusts the tests hold it to the settle, m.")
    gate_radius_m: float = Field(0.15, ge=0.0, le=50.0, description="Descend at full rate within r = this + "
                                 "gate_radius_per_m x height (+ gate_sigmas x the position sigma), none beyond 2 r.")
    gate_radius_per_m: float = Field(0.25, ge=0.0, le=5.0, description="Gate radius growth per m of height.")
    gate_sigmas: float = Field(2.0, ge=0.0, le=10.0, description="Position sigmas added to the offset in the gate.")
    fresh_s: float = Field(0.5, gt=0.0, le=5.0, description="Descend only on a frame stamped this recently, s (else "
                           "hold): the pilot's 0.1 s tick, a 30 fps frame, and a capture-stamped latency up to 0.3 s.")
    coast_s: float = Field(1.5, gt=0.0, le=10.0, description="Steer on the prediction this long without a frame, s.")
    deck_half_width_m: float = Field(0.5, gt=0.0, le=20.0, description="The deck (board) half width, m.")
    deck_half_length_m: float = Field(1.5, gt=0.0, le=20.0, description="The deck (board) half length, m.")
    commit_margin_m: float = Field(0.25, ge=0.0, le=10.0, description="Commit when the predicted touchdown point "
                                   "(+ 2 sigma) lies this far inside the deck's edges, m.")
    commit_radius_m: float = Field(0.3, gt=0.0, le=20.0, description="... and (+ 2 sigma) within this of the "
                                   "deck centre, m (the along-deck margin alone let it commit 1 m off).")
    commit_max_tilt_deg: float = Field(10.0, gt=0.0, le=60.0, description="... and only while the vehicle leans "
                                       "less than this beyond what keeping pace needs: a gust leaning it waits for a "
                                       "lull, deg (an absolute 15 deg never let it commit on a 3 m/s circle).")
    commit_tilt_margin_deg: float = Field(5.0, ge=0.0, le=45.0, description="... and only while keeping pace needs "
                                          "this much less than the touchdown tilt: committed at 25 deg of a 27 deg "
                                          "limit in a 3 m/s wind, the vehicle had 2 deg to correct with, fell 0.4 m/s "
                                          "behind the deck and slid off it after contact (realistic, tuning), deg.")
    commit_margin_wind_m_s2: float = Field(1.0, ge=0.0, le=30.0, description="... that margin only in wind: while "
                                           "the steady wind's push passes this, m/s^2 (in still air a 3 m/s circle "
                                           "needs 22-26 deg, steadily, and corrections stay small).")
    commit_max_gust_m_s2: float = Field(3.0, gt=0.0, le=30.0, description="... and only while the push beyond the "
                                        "steady wind's is below this (a gust may change in the final second), m/s^2.")
    commit_max_rel_speed_m_s: float = Field(0.35, gt=0.0, le=30.0, description="... and only while the vehicle "
                                            "moves less than this relative to the deck (a skid meeting a deck that "
                                            "slides under it trips the vehicle over it), m/s.")
    touchdown_horizon_s: float = Field(1.0, gt=0.0, le=10.0, description="The touchdown point is predicted from the "
                                       "offset and the relative velocity over the descent still to go, at most this, s.")
    final_abort_offset_m: float = Field(0.5, gt=0.0, le=20.0, description="Committed, the predicted touchdown "
                                        "this far from the centre above go_around_final_min_m: go around, m.")
    final_abort_rel_speed_m_s: float = Field(0.45, gt=0.0, le=30.0, description="... or the vehicle moves this fast "
                                             "relative to the deck (after contact it slid on at that speed, tripped "
                                             "over a skid and off the deck's side in gusts), m/s.")
    final_correction_tilt_deg: float = Field(8.0, ge=0.0, le=60.0, description="Committed, the tilt is clamped to "
                                             "what keeping pace needs plus this (never past the touchdown tilt), deg.")
    final_correction_fade_m: float = Field(0.3, ge=0.0, le=5.0, description="Committed, the offset's closing "
                                           "(the proportional and integral terms) fades out over this last height "
                                           "above the skids' contact, the damping stays, m (0: never).")
    commit_wait_s: float = Field(4.0, gt=0.0, le=60.0, description="Below the final height without a commit this "
                                 "long: go around, s.")
    go_around_below_m: float = Field(3.0, gt=0.0, le=50.0, description="Go-arounds are judged below this height, m.")
    go_around_final_min_m: float = Field(0.4, ge=0.0, le=10.0, description="In the final approach, not below this.")
    contact_check_min_m: float = Field(0.3, ge=0.0, le=10.0, description="In the final approach, below "
                                       "go_around_final_min_m, the contact across the deck (tagland.control."
                                       "deck_contact) is judged down to this camera height, m: the skids are ~0.1 m "
                                       "below it at a lean, and a 1 m/s descent stops within ~0.2 m.")
    tip_share_max: float = Field(1.0, gt=0.0, le=10.0, description="Committed, down to contact_check_min_m: balk "
                                 "when the skids would meet the deck with this share of the energy that tips the "
                                 "vehicle over a skid (tagland.control.airframe.tip_share: its lean, its slide over "
                                 "the deck, the descent); commit only below it: met leaning 22 deg into a 3 m/s wind "
                                 "and sliding 0.3 m/s the other way, the vehicle fell over the far skid (realistic, "
                                 "tuning 8: a share of 1.15 at contact, 1.66 at 0.35 m).")
    contact_across_max_m: float = Field(0.25, gt=0.0, le=20.0, description="... balk when the skids are predicted "
                                        "to meet the deck, or to come to rest on it, farther than this across its "
                                        "centre line, m: contacts 0.24-0.44 m across, sliding outwards, rolled over the "
                                        "side edge (half width 0.5 m; the skids reach 0.14 m further out).")
    contact_slide_s: float = Field(0.25, ge=0.0, le=5.0, description="... where they come to rest: the speed across "
                                   "at contact carried on this long (the touchdown levels for up to 0.5 s, the "
                                   "skids' friction stops them), s.")
    contact_horizon_s: float = Field(0.6, gt=0.0, le=10.0, description="... the contact predicted at most this far "
                                     "ahead (the relative velocity changes: further out it is no prediction), s.")
    contact_min_rate_m_s: float = Field(0.5, gt=0.0, le=5.0, description="... the time to contact taken at least at "
                                        "this descent rate (just after the commit the vehicle still hangs), m/s.")
    go_around_offset_factor: float = Field(3.0, gt=1.0, le=20.0, description="Go around when the offset passes "
                                           "this x the gate radius.")
    go_around_sigma_m: float = Field(0.35, gt=0.0, le=10.0, description="... or the position sigma passes this, m.")
    go_around_rel_speed_m_s: float = Field(2.0, gt=0.0, le=30.0, description="... or the relative speed this, m/s.")
    reapproach_height_m: float = Field(4.0, gt=0.0, le=50.0, description="A go-around climbs to this height, m.")
    balk_height_m: float = Field(1.5, gt=0.0, le=50.0, description="A go-around with the deck still under the "
                                 "vehicle (no commit in time, a final approach that drifted or slid in a gust) climbs "
                                 "only to this, m: climbing to reapproach_height_m each time, gusty tuning trials "
                                 "timed out after 4-7 go-arounds.")
    go_around_extra_tilt_deg: float = Field(15.0, gt=0.0, le=60.0, description="A go-around leans at most this "
                                            "beyond what keeping pace needs, deg: one at the 40 deg limit and full "
                                            "thrust, flown on by PX4 through a link loss, tipped over (faults).")
    decline_after_s: float = Field(25.0, gt=0.0, le=600.0, description="The deck asking for more than the touchdown "
                                   "tilt this long: decline (abort), s.")
    decline_hold_m: float = Field(3.0, gt=0.0, le=50.0, description="... and meanwhile hold at least this high, m.")
    yaw_align: bool = Field(True, description="Align the yaw with the deck's heading (skids along the deck).")
    yaw_lean_axis_deg: float | None = Field(None, gt=0.0, le=60.0, description="While keeping pace needs more "
                                            "than this tilt, turn the yaw from the deck's heading (by 45 deg, 60 at "
                                            "most) so the lean falls straight ahead, behind or aside, where the "
                                            "airframe touches down with 33 deg rather than 24 towards a corner "
                                            "(tagland.control.airframe), deg. None: the deck's heading.")
    yaw_step_max_deg: float = Field(20.0, gt=0.0, le=180.0, description="The yaw setpoint leads the vehicle's yaw "
                                    "by at most this (the tilt is sent in the setpoint's frame), deg.")
    chase_s: float = Field(15.0, ge=0.0, le=300.0, description="A lost deck is chased along its prediction this "
                           "long (after coast and the lost grace) before the search pattern, s.")
    chase_speed_sigma_m_s: float = Field(0.3, gt=0.0, le=10.0, description="The chase leads the last fix by at "
                                         "most the speed the estimate was last this sure of (its sigma), m/s: after a "
                                         "GNSS glitch a restarted track's 2.9 m/s for a 1 m/s deck led the vehicle 45 m "
                                         "away (faults, tuning); it ends once the prediction's 2 sigma passes the "
                                         "camera footprint's half width at the search altitude.")
    intercept: bool = Field(False, description="When the deck's predicted path cannot be followed through a "
                            "landing, fly to where it will be reachable and followable and wait for it there "
                            "(tagland.control.deck_intercept; in 3.8-5 m/s of wind the vehicle falls behind on the "
                            "upwind leg of the circle and loses the deck). Off: on the wind tuning batches it moved "
                            "landings little and it acted in 2.5 m/s of wind: in gusty air the mean push the vehicle "
                            "leans against is ~40 % above the steady model's (the gusts' drag averaged in), and a "
                            "one-sigma gust on top of it counts the gusts twice (docs/RESULTS.md, the deck "
                            "pilot's tenth round).")
    intercept_margin_deg: float = Field(2.0, ge=0.0, le=45.0, description="... followable while keeping pace with a "
                                        "one-sigma gust on the steady wind needs at most the lean limit "
                                        "(grid.max_tilt_deg) less this, deg: the attitude loop's overshoot (the "
                                        "touchdown tilt keeps 4 deg for it, AirframeConfig.tilt_margin_deg, where "
                                        "the body meets the deck; here only the deck's lead is lost).")
    intercept_horizon_s: float = Field(40.0, gt=0.0, le=300.0, description="... the path predicted this far ahead, "
                                       "s (a 5 m circle at 1 m/s laps in 31 s); never beyond the 2 sigma the chase "
                                       "trusts (chase_speed_sigma_m_s).")
    intercept_wind_tau_s: float = Field(5.0, gt=0.0, le=120.0, description="... in the wind the air's push says "
                                        "(the gust observer's, read with the airframe's drag_per_s) averaged with "
                                        "this time constant, s: the simulator's gusts correlate over ~2 s.")
    intercept_step_s: float = Field(0.5, gt=0.0, le=5.0, description="... sampled this often, s (0.5 m at 1 m/s: "
                                    "inside the descent's gate from 1.5 m up).")
    intercept_final_s: float = Field(1.5, ge=0.0, le=60.0, description="... the landing taken as the descent to "
                                     "the final height at fast_rate_m_s, a commit within commit_wait_s there, and "
                                     "this final approach, s (1-1.5 s from the commit to contact on tuning trials).")
    board: BoardConfig = Field(default_factory=BoardConfig, description="The board whose other tags confirm that "
                               "a track of its largest tag is the board, not a copy of that tag on the ground "
                               "(tagland.control.deck_confirm).")
    confirm_min_px: float = Field(16.0, gt=0.0, le=1000.0, description="... another tag projected at least this "
                                  "wide, px, and wholly in the image must be seen: from 16 px the small tag was "
                                  "detected in every frame of three tuning flights with 1.5-2 px of blur (12-16 px: "
                                  "67-100 %); with the default board 1.9 m above the deck, before the commit height.")
    confirm_misses: int = Field(5, ge=1, le=1000, description="... the largest tag seen alone where another had to "
                                "be, this many frames in a row (0.5 s at the camera's 10 Hz): the track is a decoy; "
                                "its place is dropped for the flight and the search resumes. A commit also needs "
                                "the track to have shown another tag once, wherever one had to be seen.")
    search_pattern: bool = Field(True, description="Without a target: fly an expanding square (else HOLD).")
    search_radius_m: float = Field(40.0, gt=0.0, le=1000.0, description="The pattern stays within this of its start.")
    search_speed_m_s: float = Field(4.0, gt=0.0, le=20.0, description="Search ground speed, m/s.")
    search_overlap: float = Field(0.8, gt=0.0, le=1.0, description="Leg spacing = this x the camera footprint's "
                                  "short side at the search altitude.")
    search_descend_after_s: float = Field(30.0, gt=0.0, le=3600.0, description="Each this long of pattern flight "
                                          "without a sighting, the search altitude steps down, s (15 s until stop "
                                          "27: each step shrinks the footprint's area to 0.72, and a rover that "
                                          "moves slipped through; docs/RESULTS.md, stop 27).")
    search_descend_ratio: float = Field(0.85, gt=0.0, le=1.0, description="... multiplied by this (1: never; the "
                                        "tag 18 % wider in pixels per step).")
    search_floor_m: float = Field(5.0, gt=0.5, le=100.0, description="... down to this, m (a 0.5 m tag is ~20 px "
                                  "from 5 m at the default camera, seen through 3 px of blur from 6 m and not from "
                                  "7 m: docs/RESULTS.md, speed's ninth round; never below where the search began).")
    search_min_tag_px: float = Field(12.0, ge=4.0, le=200.0, description="The search flies no higher than where the "
                                     "board's largest tag is this wide, px (0.5 m at the default camera: 8.6 m; AprilTag "
                                     "finds it in 92-100 % of frames through a 2 px blur up to 9 m above the deck and "
                                     "in 54-79 % from 9.5 m: docs/RESULTS.md, stop 27).")
    search_max_tilt_deg: float = Field(35.0, gt=0.0, lt=60.0, description="Tilt limit while searching or homing "
                                     "(hovering in 5 m/s of wind and a gust takes ~30 deg).")
    hint_sigma_m: float = Field(3.0, gt=0.0, le=100.0, description="Position sigma of a rover's GNSS hint, m (at "
                                "least; a hint that states a larger one keeps it).")
    hint_sigma_m_s: float = Field(0.5, gt=0.0, le=100.0, description="Velocity sigma of the hint, m/s (at least).")
    hint_fresh_s: float = Field(3.0, gt=0.0, le=60.0, description="Searching, fly to the hinted deck while the "
                                "newest hint is this recent, s.")
