"""The landing sequence (Figure 8): every state transition, driven through Pilot.step."""

import math

import pytest

from tagland.config.pilot import PRESETS, pilot_config
from tagland.control.mission import LEGAL, State
from tagland.control.pilot import Pilot
from tagland.types import (AttitudeSetpoint, FlightMode, HoldSetpoint, IdleSetpoint, LandSetpoint, Observation,
                           TakeoffSetpoint, VehicleState)

from ._obs import CX, CY, blind, obs, tag

GROUND = VehicleState()


def _airborne_pilot(preset="paper", t0=0.0, **over):
    p = Pilot(pilot_config(preset, None, over or None))
    p.step(blind(t0), t0)
    assert p.status.state == "search"
    return p


def _states(p):
    return [(tr.source, tr.target) for tr in p.status.transitions]


def _check_log(p):
    for tr in p.status.transitions:
        assert State(tr.target) in LEGAL[State(tr.source)] and tr.reason


def test_takeoff_then_search_when_holding_at_altitude():
    p = Pilot(PRESETS["paper"])
    assert p.step(Observation(vehicle=GROUND), 0.0) == TakeoffSetpoint(8.0)
    assert p.status.state == "takeoff"
    climbing = VehicleState(armed=True, landed=False, altitude_m=4.0, mode=FlightMode.TAKEOFF)
    assert p.step(Observation(vehicle=climbing), 3.0) == TakeoffSetpoint(8.0)
    at_alt = VehicleState(armed=True, landed=False, altitude_m=7.8, mode=FlightMode.HOLD)
    assert p.step(Observation(vehicle=at_alt), 6.0) == HoldSetpoint()
    assert _states(p) == [("init", "takeoff"), ("takeoff", "search")]
    assert "take off to 8 m" in p.status.transitions[0].reason
    _check_log(p)


def test_takeoff_settles_without_hold_mode_and_times_out():
    p = Pilot(PRESETS["paper"])
    p.step(Observation(vehicle=GROUND), 0.0)
    v = VehicleState(armed=True, landed=False, altitude_m=8.0, mode=FlightMode.UNKNOWN)
    p.step(Observation(vehicle=v), 1.0)
    p.step(Observation(vehicle=v), 3.9)
    assert p.status.state == "takeoff"
    p.step(Observation(vehicle=v), 4.0)
    assert p.status.state == "search" and "for 3 s" in p.status.transitions[-1].reason

    p = Pilot(PRESETS["paper"])
    p.step(Observation(vehicle=GROUND), 0.0)
    p.step(Observation(vehicle=GROUND), 59.9)
    assert p.status.state == "takeoff"
    assert p.step(Observation(vehicle=GROUND), 60.0) == HoldSetpoint()
    assert _states(p)[-1] == ("takeoff", "abort") and "60 s" in p.status.transitions[-1].reason


def test_search_to_track_and_the_command_signs():
    p = _airborne_pilot()
    # tag ahead and right of the vehicle: above and right of the image centre
    sp = p.step(obs(1.0, tag(6.0, x=500.0, y=60.0)), 1.0)
    assert isinstance(sp, AttitudeSetpoint) and p.status.state == "track"
    assert sp.pitch < 0 and sp.roll > 0  # nose down (fly forward), right wing down
    assert p.status.cell == (8, 1) and p.status.tracked_tag_id == 0
    assert p.status.descent_rate_m_s == 0.125
    assert _states(p)[-1] == ("search", "track")


def test_command_is_held_between_law_updates():
    p = _airborne_pilot()
    first = p.step(obs(1.0, tag(6.0, x=100.0, y=CY)), 1.0)
    # new frames at 30 fps with the tag elsewhere: the command changes only 0.1 s after the last update
    held = p.step(obs(1.033, tag(6.0, x=CX, y=CY)), 1.033)
    assert held.roll == first.roll < 0
    held = p.step(obs(1.066, tag(6.0, x=CX, y=CY)), 1.066)
    assert held.roll == first.roll
    new = p.step(obs(1.1, tag(6.0, x=CX, y=CY)), 1.1)
    assert new.roll == 0.0


def test_lost_then_reacquired_then_lost_to_search_and_climb_back():
    p = _airborne_pilot()
    p.step(obs(1.0, tag(6.0, x=100.0)), 1.0)
    p.step(blind(1.2), 1.2)
    assert p.status.state == "track"  # within track_hold_s = 0.3 s: command held
    sp = p.step(blind(1.31), 1.31)
    assert p.status.state == "lost" and isinstance(sp, AttitudeSetpoint)
    assert sp.roll == 0.0 and sp.pitch == 0.0 and p.status.descent_rate_m_s == 0.0  # level, hold altitude
    p.step(obs(2.0, tag(6.0)), 2.0)
    assert _states(p)[-2:] == [("track", "lost"), ("lost", "track")]
    assert p.status.transitions[-1].reason == "target reacquired"
    # lost again, for longer than the grace period: search, climbing back on attitude + thrust
    low = VehicleState(armed=True, landed=False, altitude_m=5.0, mode=FlightMode.OFFBOARD, yaw=0.0)
    p.step(blind(2.4, low), 2.4)
    assert p.status.state == "lost"
    p.step(blind(4.3, low), 4.3)
    assert p.status.state == "lost"
    sp = p.step(blind(4.4, low), 4.4)
    assert p.status.state == "search" and isinstance(sp, AttitudeSetpoint)
    assert p.status.descent_rate_m_s < 0 and sp.thrust > 0.5  # climbing
    assert "climb back" in p.status.transitions[-1].reason
    assert p.step(blind(9.0), 9.0) == HoldSetpoint()  # back at 8 m: hold
    _check_log(p)


def test_search_timeout_aborts_to_hold_or_land():
    p = _airborne_pilot(t0=0.0)
    p.step(blind(119.9), 119.9)
    assert p.status.state == "search"
    assert p.step(blind(120.0), 120.0) == HoldSetpoint()
    assert _states(p)[-1] == ("search", "abort") and "120 s" in p.status.transitions[-1].reason
    p = _airborne_pilot(mission={"abort_action": "land", "search_timeout_s": 5.0})
    assert p.step(blind(5.0), 5.0) == LandSetpoint()
    landed = VehicleState(armed=True, landed=True, altitude_m=0.0)
    p.step(blind(9.0, landed), 9.0)
    assert _states(p)[-1] == ("abort", "landed")


def test_paper_lands_when_pw_exceeds_100_px_then_landed_then_idle():
    p = _airborne_pilot("paper")
    p.step(obs(1.0, tag(1.2)), 1.0)  # Pw 85.6: fast descent
    assert p.status.state == "track" and p.status.descent_rate_m_s == 0.833
    sp = p.step(obs(1.1, tag(1.0)), 1.1)  # Pw 102.7 > 100
    assert sp == LandSetpoint() and _states(p)[-1] == ("track", "land")
    assert "Pw 102.7 px > 100 px" in p.status.transitions[-1].reason
    assert p.step(blind(3.0), 3.0) == LandSetpoint()  # committed: vision no longer matters
    touched = VehicleState(armed=True, landed=True, altitude_m=0.4, mode=FlightMode.LAND)
    assert p.step(blind(4.0, touched), 4.0) == LandSetpoint()
    assert _states(p)[-1] == ("land", "landed")
    assert p.step(blind(5.0, VehicleState(armed=False, landed=True)), 5.0) == IdleSetpoint()


def test_tagland_commits_to_final_and_a_brief_loss_keeps_descending():
    p = _airborne_pilot("tagland")
    p.step(obs(1.0, tag(1.2, size_m=0.15), board=(CX, CY - 40)), 1.0)
    assert p.status.state == "track" and p.status.descent_rate_m_s == 1.0
    sp = p.step(obs(1.1, tag(1.0, size_m=0.15), board=(CX, CY - 40)), 1.1)  # 1.0 m < 1.03 m
    assert _states(p)[-1] == ("track", "final") and "final approach" in p.status.transitions[-1].reason
    assert isinstance(sp, AttitudeSetpoint) and sp.pitch < 0  # aiming at the board centre, ahead
    sp = p.step(blind(1.6), 1.6)  # brief loss below the final-approach height
    assert p.status.state == "final" and p.status.descent_rate_m_s == 1.0 and sp.pitch == 0.0
    p.step(blind(2.1), 2.1)
    assert p.status.state == "final"
    p.step(blind(2.15), 2.15)
    assert _states(p)[-1] == ("final", "lost")  # 1.0 s without the target: stop and level


def _final_pilot(**over):
    p = _airborne_pilot("tagland", **over)
    p.step(obs(1.0, tag(0.8)), 1.0)
    p.step(obs(1.1, tag(0.8)), 1.1)
    assert p.status.state == "final"
    return p


def _sinking(vz):
    return VehicleState(armed=True, landed=False, altitude_m=1.0, mode=FlightMode.OFFBOARD, velocity_ned=(0, 0, vz))


def test_contact_in_final_cuts_thrust_until_the_autopilot_says_landed():
    p = _final_pilot()
    t = 1.1
    for _ in range(4):  # descending at the commanded 1 m/s, the tags leave the frame
        t += 0.1
        sp = p.step(blind(t, _sinking(1.0)), t)
        assert p.status.state == "final" and sp.thrust > 0.1
    for _ in range(3):  # then stopped: something holds it up, ~0.4 m below the last sighting
        t += 0.1
        sp = p.step(blind(t, _sinking(0.0)), t)
    assert p.status.state == "touchdown" and "contact" in p.status.transitions[-1].reason
    assert sp == AttitudeSetpoint(0.0, 0.0, 0.0, PRESETS["tagland"].thrust.min_thrust)
    t += 1.0
    p.step(blind(t, _sinking(0.0)), t)
    assert p.status.state == "touchdown"  # no LOST on the deck, however long the tags are out of sight
    t += 0.1
    assert p.step(blind(t, VehicleState(armed=True, landed=True)), t) == LandSetpoint()
    assert _states(p)[-2:] == [("final", "touchdown"), ("touchdown", "landed")]
    _check_log(p)


def test_landed_after_a_touchdown_keeps_the_touchdown_setpoint_until_disarmed_if_configured():
    # LAND would hold the yaw it starts with while a turning deck twists the skids: keep the touchdown setpoint
    p = _final_pilot(mission={"landed_setpoint": "touchdown"})
    t = 1.1
    for vz in (1.0, 1.0, 1.0, 0.0, 0.0, 0.0):
        t += 0.1
        p.step(blind(t, _sinking(vz)), t)
    assert p.status.state == "touchdown"
    t += 0.1
    sp = p.step(blind(t, VehicleState(armed=True, landed=True)), t)
    assert p.status.state == "landed" and sp == AttitudeSetpoint(0.0, 0.0, 0.0, PRESETS["tagland"].thrust.min_thrust)
    t += 0.1
    assert p.step(blind(t, VehicleState(armed=False, landed=True)), t) == IdleSetpoint()


def test_no_contact_high_above_the_deck_or_before_descending():
    p = _final_pilot()
    t = 1.1
    for _ in range(5):  # never descended in final: a slow vertical speed is not a contact
        t += 0.1
        p.step(obs(t, tag(0.8), vehicle=_sinking(0.0)), t)
    assert p.status.state == "final"
    p = _final_pilot(mission={"touchdown_height_m": 0.2})
    t = 1.1
    for vz in [1.0, 1.0, 0.0, 0.0, 0.0, 0.0]:  # stalls 0.6 m above the deck by dead reckoning
        t += 0.1
        p.step(blind(t, _sinking(vz)), t)
    assert p.status.state == "final"


def test_final_brief_loss_can_hold_the_last_command():
    for mode, expect_level in [("level", True), ("hold", False)]:
        p = _airborne_pilot("tagland", mission={"final_loss_command": mode})
        p.step(obs(1.0, tag(0.8, x=100.0)), 1.0)
        last = p.step(obs(1.1, tag(0.8, x=100.0)), 1.1)
        assert p.status.state == "final" and last.roll < 0
        sp = p.step(blind(1.5), 1.5)
        assert p.status.state == "final" and (sp.roll == 0.0) is expect_level
        assert expect_level or sp.roll == last.roll


def test_final_tilt_limit():
    p = _airborne_pilot("tagland", mission={"final_max_tilt_deg": 8.0})
    p.step(obs(1.0, tag(0.8, x=5.0, y=5.0)), 1.0)
    sp = p.step(obs(1.1, tag(0.8, x=5.0, y=5.0)), 1.1)
    assert p.status.state == "final"
    assert math.degrees(sp.pitch) == pytest.approx(-8.0) and math.degrees(sp.roll) == pytest.approx(-8.0)


def test_offset_integral_builds_tilt_towards_a_steady_offset():
    p = _airborne_pilot("tagland", grid={"integral_deg_per_m_s": 5.0, "damping_deg_per_m_s": 0.0})
    x = CX + 20.0  # inside the centre cell: the cell law alone commands nothing
    rolls = []
    for k in range(20):
        t = 1.0 + 0.1 * k
        rolls.append(math.degrees(p.step(obs(t, tag(5.0, x=x), board=(x, CY)), t).roll))
    offset_m = 20.0 * 5.0 / (320 / math.tan(1.0))
    assert rolls[0] == 0.0 and rolls[-1] == pytest.approx(5.0 * offset_m * 1.9, rel=0.02)
    assert all(b > a for a, b in zip(rolls[1:], rolls[2:]))
    for k in range(20, 400):
        t = 1.0 + 0.1 * k
        r = math.degrees(p.step(obs(t, tag(5.0, x=x), board=(x, CY)), t).roll)
    assert r == pytest.approx(10.0)  # clamped at integral_max_deg


def test_final_then_landed():
    p = _airborne_pilot("tagland")
    p.step(obs(1.0, tag(0.8)), 1.0)
    p.step(obs(1.1, tag(0.8)), 1.1)
    assert p.status.state == "final"
    sp = p.step(obs(1.2, tag(0.3), vehicle=VehicleState(armed=True, landed=True, altitude_m=0.4)), 1.2)
    assert sp == LandSetpoint() and _states(p)[-1] == ("final", "landed")
    _check_log(p)


def test_disarm_in_flight_ends_the_flight():
    p = _airborne_pilot()
    p.step(obs(1.0, tag(5.0)), 1.0)
    assert p.step(blind(1.1, VehicleState(armed=False, landed=False, altitude_m=5.0)), 1.1) == IdleSetpoint()
    assert p.status.transitions[-1].reason == "vehicle disarmed"


def test_stale_future_and_out_of_order_frames_count_as_none():
    p = _airborne_pilot()
    p.step(obs(10.0, tag(5.0), capture=9.4), 10.0)  # 0.6 s old > 0.5 s
    assert p.status.state == "search"
    p.step(obs(10.1, tag(5.0), capture=10.5), 10.1)  # from the future
    assert p.status.state == "search"
    p.step(obs(10.2, tag(5.0, x=100.0), capture=10.2), 10.2)
    assert p.status.state == "track" and p.status.cell[0] == 1
    sp = p.step(obs(10.3, tag(5.0, x=600.0), capture=10.15), 10.3)  # older than the last frame used
    assert p.status.cell[0] == 1 and sp.roll < 0


def test_yaw_is_zero_for_the_paper_and_held_for_tagland():
    turned = VehicleState(armed=True, landed=False, altitude_m=8.0, mode=FlightMode.HOLD, yaw=1.0)
    for preset, yaw in [("paper", 0.0), ("tagland", 1.0)]:
        p = Pilot(PRESETS[preset])
        p.step(blind(0.0, turned), 0.0)
        assert p.step(obs(1.0, tag(5.0), vehicle=turned), 1.0).yaw == yaw
        later = VehicleState(armed=True, landed=False, altitude_m=7.0, mode=FlightMode.OFFBOARD, yaw=0.3)
        assert p.step(obs(1.1, tag(5.0), vehicle=later), 1.1).yaw == yaw


def test_damping_follows_the_targets_relative_motion():
    cfg = PRESETS["tagland"]
    p = Pilot(cfg)
    p.step(blind(0.0), 0.0)
    # target at the centre cell but moving right in the image (relative to the vehicle): roll right
    x = CX - 10
    sp = None
    for k in range(6):
        t = 1.0 + 0.1 * k
        sp = p.step(obs(t, tag(5.0, x=x + 1.0 * k), board=(x + 1.0 * k, CY)), t)
    assert p.status.cell == (5, 5) and sp.roll > 0 and sp.pitch == pytest.approx(0.0)
    v = 1.0 / 0.1 * (0.5 / (205.46 * 0.5 / 5.0))  # px/s x m/px
    assert cfg.grid.damping_deg_per_m_s * v < cfg.grid.damping_max_deg  # not clamped
    assert math.degrees(sp.roll) == pytest.approx(cfg.grid.damping_deg_per_m_s * v, rel=0.05)


def test_reset_starts_over():
    p = _airborne_pilot()
    p.step(obs(1.0, tag(5.0)), 1.0)
    p.reset()
    assert p.status.state == "init" and p.status.transitions == ()
    assert p.step(Observation(vehicle=GROUND), 0.0) == TakeoffSetpoint(8.0)


def test_a_one_tick_contact_confirmation_takes_one_tick_on_float_times():
    from tagland.control.estimators import DeckContact

    c = DeckContact(0.5, 0.3, 0.1)
    c.observe(0.3, 19.4)
    assert c.update(19.5, 0.86, 1.0, True) is None  # descending at the commanded rate
    assert c.update(19.6, 0.09, 1.0, True) is None  # the skids meet the deck: slow, first tick
    assert 19.7 - 19.6 < 0.1  # the pilot's float ticks
    assert c.update(19.7, 0.04, 1.0, True) is not None  # confirmed on the next tick, not the one after


def _leaning(vz, roll_deg):
    return VehicleState(armed=True, landed=False, altitude_m=1.0, mode=FlightMode.OFFBOARD, velocity_ned=(0, 0, vz),
                        roll=math.radians(roll_deg))


def test_a_lean_at_contact_is_levelled_with_thrust_before_the_cut_if_configured():
    """PX4 (MC_AIRMODE 0) steers by taking thrust from rotors: at the touchdown thrust a lean cannot be levelled."""
    p = _final_pilot(mission={"touchdown_level_s": 0.5, "touchdown_level_deg": 3.0, "touchdown_level_thrust": 0.5})
    cfg = p.config
    t = 1.1
    for vz in (1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0):
        t += 0.1
        sp = p.step(blind(t, _leaning(vz, 12.0)), t)
    assert p.status.state == "touchdown" and p.status.transitions[-1].t == pytest.approx(t)
    level_thrust = 0.5 * p.vertical.hover
    assert sp.roll == 0.0 and sp.pitch == 0.0 and sp.thrust == pytest.approx(level_thrust)
    assert level_thrust > cfg.thrust.min_thrust
    t += 0.1
    assert p.step(blind(t, _leaning(0.0, 6.0)), t).thrust == pytest.approx(level_thrust)  # still leaning
    t += 0.1
    assert p.step(blind(t, _leaning(0.0, 2.0)), t).thrust == cfg.thrust.min_thrust  # level: cut
    t += 0.1
    assert p.step(blind(t, _leaning(0.0, 8.0)), t).thrust == cfg.thrust.min_thrust  # and cut for good


def test_a_lean_that_will_not_level_is_cut_after_the_levelling_time():
    p = _final_pilot(mission={"touchdown_level_s": 0.3})
    t = 1.1
    for vz in (1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0):
        t += 0.1
        p.step(blind(t, _leaning(vz, 15.0)), t)
    assert p.status.state == "touchdown"
    thrusts = []
    for _ in range(5):
        t += 0.1
        thrusts.append(p.step(blind(t, _leaning(0.0, 15.0)), t).thrust)
    assert thrusts[0] > p.config.thrust.min_thrust and thrusts[-1] == p.config.thrust.min_thrust
