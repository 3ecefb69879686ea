"""The pursuit law (tagland.control.pursuit): the sign of every term, its bounds, and the preset.

Frames: heading frame (f forward, r right) for offsets and relative velocities; world NED for the
vehicle's and the deck's velocities. Positive pitch = nose up (flies backward), positive roll = right.
"""

import math

import pytest

from tagland.config.pilot import PRESETS, pilot_config
from tagland.config.pursuit import PursuitConfig
from tagland.control.mission import State
from tagland.control.pilot import Pilot
from tagland.control.touchdown import YawFollower
from tagland.control.planar import tilt_accel_ned
from tagland.control.pursuit import DragFit, PursuitLaw
from tagland.frames import heading_to_ned, ned_to_heading
from tagland.types import FlightMode, VehicleState

from ._obs import CX, CY, obs, tag

BARE = dict(drag_estimate=False, wind_feedforward=False, ki_per_s3=0.0, accel_feedforward=0.0)


def _law(**over) -> PursuitLaw:
    return PursuitLaw(PursuitConfig(enabled=True, **{**BARE, **over}))


def _cmd(law, e=(0.0, 0.0), v=(0.0, 0.0), vn=0.0, ve=0.0, yaw=0.0, t=0.0, h=3.0, integrate=True):
    return law.command(t, e, v, h, vn, ve, yaw, 40.0, integrate)


def test_frames_round_trip_and_tilt_accel_sign():
    assert heading_to_ned(1.0, 0.0, math.pi / 2) == pytest.approx((0.0, 1.0))  # facing east: forward = east
    assert ned_to_heading(*heading_to_ned(0.3, -0.7, 1.1), 1.1) == pytest.approx((0.3, -0.7))
    an, ae = tilt_accel_ned(0.0, math.radians(-10), 0.0)  # nose down, facing north
    assert an == pytest.approx(9.81 * math.tan(math.radians(10))) and ae == pytest.approx(0.0)
    assert tilt_accel_ned(math.radians(10), 0.0, 0.0)[1] > 0  # right wing down: east


def test_proportional_term_pulls_towards_the_deck():
    pitch, roll = _cmd(_law(kd_per_s=0.0, drag_prior_per_s=0.0, drag_min_per_s=0.0), e=(1.0, 0.0))
    assert pitch < 0 and roll == pytest.approx(0.0)  # deck ahead: nose down
    pitch, roll = _cmd(_law(kd_per_s=0.0, drag_prior_per_s=0.0, drag_min_per_s=0.0), e=(0.0, -1.0))
    assert roll < 0 and pitch == pytest.approx(0.0, abs=1e-12)  # deck to the left: roll left


def test_proportional_gain_is_scheduled_by_height_and_bounded():
    law = _law(kp_far_per_s2=0.5, kp_near_per_s2=2.0, far_height_m=4.0, near_height_m=1.0)
    assert law.gain_p(8.0) == 0.5 and law.gain_p(0.2) == 2.0 and law.gain_p(2.5) == pytest.approx(1.25)
    assert law.gain_p(None) == 0.5
    # the clamp: a far offset asks at most p_max
    law = _law(kd_per_s=0.0, drag_prior_per_s=0.0, drag_min_per_s=0.0, p_max_m_s2=2.0)
    pitch, _ = _cmd(law, e=(50.0, 0.0), h=0.5)
    assert pitch == pytest.approx(-math.degrees(math.atan(2.0 / 9.81)))


def test_damping_term_follows_the_relative_velocity():
    law = _law(kp_far_per_s2=0.0, kp_near_per_s2=0.0, drag_prior_per_s=0.0, drag_min_per_s=0.0)
    pitch, roll = _cmd(law, v=(0.0, 1.0))  # deck drifting right relative to the vehicle
    assert roll > 0 and abs(pitch) < 1e-9


def test_drag_feedforward_matches_the_decks_velocity_in_world_ned():
    # vehicle already at the deck's speed (no relative motion, no offset): only the drag balance is left
    for yaw, expect in [(0.0, "pitch-"), (math.pi / 2, "roll-"), (math.pi, "pitch+")]:
        law = _law(kp_far_per_s2=0.0, kp_near_per_s2=0.0, kd_per_s=0.0, drag_prior_per_s=1.3)
        pitch, roll = _cmd(law, vn=2.0, yaw=yaw)  # deck (and vehicle) going north at 2 m/s
        want = math.degrees(math.atan(1.3 * 2.0 / 9.81))
        got = {"pitch-": -pitch, "pitch+": pitch, "roll-": -roll}[expect]
        assert got == pytest.approx(want, abs=1e-6)


def test_turning_deck_feeds_its_centripetal_acceleration_forward():
    law = _law(kp_far_per_s2=0.0, kp_near_per_s2=0.0, kd_per_s=0.0, drag_prior_per_s=0.0, drag_min_per_s=0.0,
               accel_feedforward=1.0, deck_filter_s=0.0, deck_accel_filter_s=0.0)
    w, v = 0.4, 2.0  # a clockwise circle seen from above (north -> east), radius 5 m
    for n in range(30):
        t = 0.1 * n
        _, roll = _cmd(law, vn=v * math.cos(w * t), ve=v * math.sin(w * t), t=t)
    assert law.turn_rate == pytest.approx(w, rel=1e-3)
    ang = w * 2.9  # velocity heading now; the centre of the turn is to its right: a = w v to the right
    an, ae = law.deck_a
    assert an * -math.sin(ang) + ae * math.cos(ang) == pytest.approx(w * v, rel=1e-2)


def test_drag_fit_recovers_drag_and_wind_push_and_wind_feedforward_leans_into_the_wind():
    cfg = PursuitConfig(enabled=True, drag_prior_per_s=1.0, drag_accel_filter_s=0.0, drag_memory_s=50.0)
    fit = DragFit(cfg)
    k, bn = 1.3, 2.0  # wind from the north pushes south: holding still needs +2 m/s^2 of north tilt
    for n in range(300):
        t = 0.1 * n
        vn, ve = 1.5 * math.sin(0.5 * t), 1.0 * math.cos(0.3 * t)
        an, ae = 0.75 * math.cos(0.5 * t), -0.3 * math.sin(0.3 * t)
        yn, ye = an + k * vn + bn, ae + k * ve
        pitch, roll = -math.atan(yn / 9.81), math.atan(ye / 9.81)  # attitude (yaw 0) that gives that accel
        fit.update(t, vn + 0.05 * an, ve + 0.05 * ae, roll, pitch, 0.0)  # velocity sampled mid-step
    assert fit.k == pytest.approx(k, abs=0.1) and fit.b[0] == pytest.approx(bn, abs=0.3) and abs(fit.b[1]) < 0.3
    law = PursuitLaw(PursuitConfig(enabled=True, wind_feedforward=True, kp_far_per_s2=0.0, kp_near_per_s2=0.0))
    law.drag.k, law.drag.b = 1.3, [2.0, 0.0]
    pitch, _ = law.command(0.0, (0.0, 0.0), None, 3.0, 0.0, 0.0, 0.0, 40.0, False)
    assert pitch == pytest.approx(-math.degrees(math.atan(2.0 / 9.81)))  # nose down, into the wind


def test_drag_fit_ignores_a_hover_and_stays_bounded():
    fit = DragFit(PursuitConfig(enabled=True))
    for n in range(100):
        fit.update(0.1 * n, 0.0, 0.0, 0.3, -0.3, 0.0)
    assert fit.k == PursuitConfig().drag_prior_per_s and fit.b == [0.0, 0.0]  # no speed: nothing to fit
    for n in range(100, 400):
        fit.update(0.1 * n, 5.0 * (-1) ** n, 5.0, 1.2, -1.2, 0.0)  # absurd data
    c = PursuitConfig()
    assert c.drag_min_per_s <= fit.k <= c.drag_max_per_s and all(abs(b) <= c.wind_max_m_s2 for b in fit.b)


def test_integral_removes_a_steady_offset_and_is_clamped_with_anti_windup():
    law = _law(kp_far_per_s2=0.0, kp_near_per_s2=0.0, kd_per_s=0.0, drag_prior_per_s=0.0, drag_min_per_s=0.0,
               ki_per_s3=0.5, integral_max_m_s2=1.0)
    pitches = [_cmd(law, e=(1.0, 0.0), t=0.1 * n)[0] for n in range(100)]
    assert pitches[5] < 0 and pitches[10] < pitches[5]  # deck steadily ahead: leans further forward
    assert pitches[-1] == pytest.approx(-math.degrees(math.atan(1.0 / 9.81)))  # clamped at the limit
    law.restart()
    assert law.integral == (0.0, 0.0)
    frozen = _law(ki_per_s3=0.5)
    for n in range(10):
        _cmd(frozen, e=(1.0, 0.0), t=0.1 * n, integrate=False)
    assert frozen.integral == (0.0, 0.0)


def test_command_is_bounded_by_the_tilt_limit():
    law = PursuitLaw(PursuitConfig(enabled=True))
    for n in range(20):
        pitch, roll = law.command(0.1 * n, (1e9, -1e9), (1e9, 1e9), 0.3, 1e9, -1e9, 0.0, 25.0, True)
        assert math.hypot(math.tan(math.radians(pitch)), math.tan(math.radians(roll))) <= math.tan(
            math.radians(25.0)) + 1e-9


def test_descent_gate_holds_the_height_until_centred():
    law = PursuitLaw(PursuitConfig(enabled=True, gate_radius_m=0.3, gate_radius_per_m=0.1))
    assert law.descent_gate((0.1, 0.0), 2.0) == 1.0
    assert law.descent_gate((1.5, 0.0), 2.0) == 0.0  # beyond 2 x (0.3 + 0.2)
    assert 0.0 < law.descent_gate((0.75, 0.0), 2.0) < 1.0
    assert PursuitLaw(PursuitConfig(enabled=True)).descent_gate((9.0, 9.0), 2.0) == 1.0  # no gate by default


def test_old_presets_do_not_use_it_and_the_pursuit_preset_does():
    assert not PRESETS["paper"].pursuit.enabled and not PRESETS["tagland"].pursuit.enabled
    p = PRESETS["pursuit"]
    assert p.pursuit.enabled and p.descent.final_action == "track" and p.mission.touchdown_yaw == "follow"
    assert pilot_config("pursuit", "table").pursuit.enabled
    for name in ("paper", "tagland"):  # the new fields' defaults are the old behaviour
        m = PRESETS[name].mission
        assert m.touchdown_yaw == "hold" and m.final_level_below_m is None


def test_yaw_follower_leads_the_measured_yaw_by_its_rate():
    f = YawFollower(0.4)
    assert f.setpoint(0.0, 1.0) == pytest.approx(1.0)  # no rate yet
    assert f.setpoint(0.1, 1.05) == pytest.approx(1.05 + 0.5 * 0.4)  # turning at +0.5 rad/s
    assert f.setpoint(0.2, 1.0) == pytest.approx(1.0 - 0.5 * 0.4)  # and back
    f.reset()
    f.setpoint(0.0, math.pi - 0.01)
    assert abs(f.setpoint(0.1, -math.pi + 0.01)) <= math.pi  # across the wrap: +0.2 rad/s, stays wrapped
    assert f.rate == pytest.approx(0.2)
    assert f.setpoint(5.0, 0.3) == pytest.approx(0.3)  # a long gap forgets the rate


def _touchdown_pilot(preset, **mission):
    p = Pilot(pilot_config(preset, None, {"mission": mission} if mission else None))
    for n in range(3):
        p.step(obs(0.1 * n, tag(6.0), vehicle=_flying()), 0.1 * n)
    p.mission.state = State.TOUCHDOWN  # as if contact had been detected
    return p


def test_touchdown_yaw_follows_the_deck_only_when_asked():
    for preset, follow in (("tagland", False), ("pursuit", True)):
        p = _touchdown_pilot(preset)
        sps = [p.step(obs(1.0 + 0.1 * n, vehicle=_flying(yaw=0.05 * n)), 1.0 + 0.1 * n) for n in range(5)]
        yaws = [sp.yaw for sp in sps]
        if follow:
            assert yaws[-1] > 0.05 * 4  # ahead of the measured yaw of a vehicle turning with the deck
        else:
            assert yaws == [yaws[0]] * 5  # the tracking yaw, held


def test_final_tilt_limit_applies_only_below_the_level_height():
    def final_pitch(**mission):
        p = Pilot(pilot_config("tagland", None, {"mission": mission}))
        sp = None
        for n in range(40):  # the tag far ahead, the vehicle coming down into the final approach
            t = 0.1 * n
            h = max(2.0 - 0.1 * n, 0.9)
            sp = p.step(obs(t, tag(h, y=20.0), vehicle=_flying()), t)
        assert p.status.state == "final"
        return abs(math.degrees(sp.pitch))

    assert final_pitch(final_max_tilt_deg=5.0) == pytest.approx(5.0)
    assert final_pitch(final_max_tilt_deg=5.0, final_level_below_m=0.5) > 5.0  # 0.9 m: not yet
    assert final_pitch(final_max_tilt_deg=5.0, final_level_below_m=1.0) == pytest.approx(5.0)


def _flying(vn=0.0, ve=0.0, yaw=0.0):
    return VehicleState(armed=True, landed=False, altitude_m=8.0, mode=FlightMode.HOLD, velocity_ned=(vn, ve, 0.0),
                        yaw=yaw)


def test_pilot_with_the_preset_holds_height_off_centre_and_leans_towards_the_deck():
    p = Pilot(PRESETS["pursuit"])
    sp = None
    for n in range(12):
        t = 0.1 * n
        sp = p.step(obs(t, tag(6.0, x=CX + 150, y=CY - 100), vehicle=_flying()), t)
    assert p.status.state == "track"
    assert p.status.descent_rate_m_s == 0.0  # 4.5 m right, 3 m ahead: hold the height
    assert sp.roll > 0 and sp.pitch < 0
    p = Pilot(PRESETS["pursuit"])
    for n in range(12):
        t = 0.1 * n
        p.step(obs(t, tag(6.0), vehicle=_flying()), t)
    assert p.status.descent_rate_m_s == PRESETS["pursuit"].descent.slow_rate_m_s  # centred: come down


def test_absurd_vehicle_states_leave_the_drag_fit_finite():
    fit = DragFit(PursuitConfig(enabled=True))
    for n, v in enumerate([1e308, -1e308, 3.0, 1e-300, 5e3]):
        fit.update(0.1 * n, v, -v, 1e308, -1e308, 1e308)
        assert all(math.isfinite(x) for x in (fit.k, *fit.b, *(fit._acc or ())))
