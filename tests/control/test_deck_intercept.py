"""The intercept of a deck the vehicle cannot follow into the wind: wait where its predicted path will be reachable
and followable through a landing; never when it can be followed now."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.config.deck import AirframeConfig
from tagland.config.pilot import pilot_config
from tagland.control.airframe import TouchdownTilt
from tagland.control.deck_estimator import DeckEstimate
from tagland.control.deck_intercept import air_model, commit_tilt_fit, deck_path, intercept, keep_pace_accel
from tagland.control.deck_law import DeckLaw
from tagland.control.deck_measurement import Pose
from tagland.control.mission import State
from tagland.control.planar import accel_of_tilt_deg, tilt_deg_for_accel
from tagland.types import VehicleState

K = 1.35  # the airframe's drag, 1/s
FIT = commit_tilt_fit(TouchdownTilt(AirframeConfig()), 5.0)
LANDING = (7.0, 4.0, 1.5)  # from 7.6 m: the descent, the commit's wait, the final approach, s


def _circle(phase: float, speed: float = 1.0, radius: float = 5.0, pos_sigma: float = 0.1) -> DeckEstimate:
    """A deck driving clockwise (seen from above) around the origin, heading `phase` rad."""
    w = speed / radius
    n, e = radius * math.sin(phase), -radius * math.cos(phase)  # the centre lies to the right of the heading
    P = np.diag([pos_sigma ** 2, pos_sigma ** 2, 0.01, 0.01, 0.01, 0.12 ** 2, 0.01, 0.01])
    return DeckEstimate(t=0.0, position_ned=(n, e, 0.0), speed_m_s=speed, heading_rad=phase, turn_rate_rad_s=w,
                        accel_m_s2=0.0, vertical_speed_m_s=0.0, covariance=P, age_s=0.0)


def _push(wind_speed: float, towards_rad: float) -> tuple[float, float]:
    """The law's b (the lean that holds the vehicle still) for a wind blowing towards `towards_rad`."""
    return -K * wind_speed * math.cos(towards_rad), -K * wind_speed * math.sin(towards_rad)


def _need_deg(est: DeckEstimate, tau: float, push) -> float:
    _, vel, acc, _ = deck_path(est, np.array([tau]))
    return tilt_deg_for_accel(math.hypot(*keep_pace_accel(K, vel[0], push, acc[0])))


def test_the_circle_is_where_the_estimator_predicts_it():
    est = _circle(0.0)
    pos, vel, _, _ = deck_path(est, np.linspace(0.0, 31.4, 40))
    assert np.allclose(np.hypot(pos[:, 0], pos[:, 1]), 5.0, atol=1e-6)  # stays on its circle
    assert np.allclose(np.hypot(vel[:, 0], vel[:, 1]), 1.0)


def test_a_deck_driving_into_the_wind_is_waited_for_on_its_path_where_it_turns_downwind():
    push = _push(4.5, 0.0)  # 4.5 m/s blowing north: the southbound leg is into the wind
    est = _circle(math.pi)  # heading south, on the east side: into the wind
    assert _need_deg(est, 0.0, push) > 35.0  # followed now, the vehicle would fall behind
    plan = intercept(est, est.position_ned[:2], K, push, 35.0, FIT, LANDING, 40.0, 0.5, 9.4)
    assert plan is not None and plan.tau_s > 0.0
    assert math.hypot(*plan.point_ne) == pytest.approx(5.0, abs=1e-6)  # on the deck's path
    # from there the deck is followed down the downwind leg: every step within the follow limit through the landing
    assert all(_need_deg(est, plan.tau_s + s, push) <= 35.0 for s in np.arange(0.0, sum(LANDING) - 4.0, 0.5))
    # reachable: within the drift field's disk
    wn, we = -push[0] / K, -push[1] / K
    gap = math.hypot(plan.point_ne[0] - est.position_ned[0] - wn * plan.tau_s,
                     plan.point_ne[1] - est.position_ned[1] - we * plan.tau_s)
    assert gap <= accel_of_tilt_deg(35.0) / K * plan.tau_s


def test_a_deck_that_can_be_followed_is_followed():
    for phase in np.linspace(-math.pi, math.pi, 13):
        est = _circle(phase)
        for push in ((0.0, 0.0), _push(2.0, phase), _push(3.0, 1.0)):
            assert intercept(est, est.position_ned[:2], K, push, 35.0, FIT, LANDING, 40.0, 0.5, 9.4) is None


def test_no_intercept_when_no_leg_fits_a_landing():
    est = _circle(0.0, speed=5.0)  # 5 m/s on a 5 m circle in still air needs ~41 deg all the way round
    assert intercept(est, est.position_ned[:2], K, (0.0, 0.0), 35.0, FIT, LANDING, 40.0, 0.5, 9.4) is None


def test_the_airframes_drag_sets_the_slope_a_slow_decks_fit_cannot():
    k, push = air_model(0.6, (3.0, -4.0), (1.0, 0.5), K)
    assert k == K
    assert np.allclose(keep_pace_accel(k, (1.0, 0.5), push, (0.0, 0.0)), keep_pace_accel(0.6, (1.0, 0.5),
                                                                                         (3.0, -4.0), (0.0, 0.0)))
    assert air_model(2.0, (1.0, 1.0), (1.0, 0.0), K) == (2.0, (1.0, 1.0))


finite = st.floats(-1e3, 1e3, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(n=finite, e=finite, speed=st.floats(0.0, 15.0), heading=st.floats(-4.0, 4.0), turn=st.floats(-2.0, 2.0),
       wind=st.floats(0.0, 12.0), towards=st.floats(-4.0, 4.0), k=st.floats(0.3, 4.0), vn=finite, ve=finite,
       sigma=st.floats(0.01, 20.0), h=st.floats(0.0, 20.0))
def test_an_intercept_is_finite_reachable_and_followable_for_any_deck_and_wind(n, e, speed, heading, turn, wind,
                                                                             towards, k, vn, ve, sigma, h):
    P = np.diag([sigma ** 2, sigma ** 2, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01])
    est = DeckEstimate(t=0.0, position_ned=(n, e, 0.0), speed_m_s=speed, heading_rad=heading, turn_rate_rad_s=turn,
                       accel_m_s2=0.0, vertical_speed_m_s=0.0, covariance=P, age_s=0.0)
    push = (-k * wind * math.cos(towards), -k * wind * math.sin(towards))
    plan = intercept(est, (vn, ve), k, push, 35.0, FIT, (h, 4.0, 1.5), 40.0, 0.5, 9.4)
    if plan is None:
        return
    assert 0.0 < plan.tau_s <= 40.0 and all(math.isfinite(x) for x in (*plan.point_ne, plan.sigma_m))
    gap = math.hypot(plan.point_ne[0] - vn + push[0] / k * plan.tau_s, plan.point_ne[1] - ve + push[1] / k * plan.tau_s)
    assert gap <= accel_of_tilt_deg(35.0) / k * plan.tau_s + 1e-6
    pos, vel, acc, _ = deck_path(est, np.array([plan.tau_s]))
    assert np.allclose(pos[0], plan.point_ne)
    assert tilt_deg_for_accel(math.hypot(*keep_pace_accel(k, vel[0], push, acc[0]))) <= 35.0 + 1e-9


def _law(on: bool = True) -> DeckLaw:
    cfg = pilot_config("deck", None, None)
    return DeckLaw(cfg.model_copy(update={"deck": cfg.deck.model_copy(update={"intercept": on})}))


def _geometry(law: DeckLaw, est: DeckEstimate, vehicle_ne, h: float) -> dict:
    pose = Pose(t=0.0, position_ned=np.array([vehicle_ne[0], vehicle_ne[1], -h]), velocity_ned=np.zeros(3), roll=0.0,
                pitch=0.0, yaw=0.0)
    e = (est.position_ned[0] - vehicle_ne[0], est.position_ned[1] - vehicle_ne[1])
    return dict(est=est, pose=pose, e=e, v_rel=est.velocity_ne, h=h, sigma=est.position_sigma_m, age=0.0, need=38.0,
                need_ne=(0.0, 0.0), limit=24.0, r_ok=2.0, dist=math.hypot(*e), tip=0.0)


def test_the_pilot_waits_on_the_path_instead_of_chasing_the_deck_upwind():
    law = _law()
    push = _push(4.5, 0.0)
    law.drag.k, law.drag.b = K, np.array(push)
    est = _circle(math.pi)  # into the wind, the vehicle just behind it (north of it, downwind)
    veh = VehicleState(altitude_m=6.0, armed=True, landed=False)
    g = _geometry(law, est, (est.position_ned[0] + 1.0, est.position_ned[1]), 6.0)
    law._g = g
    for t in np.arange(0.0, 20.0, 0.1):  # the wind the air's push says settles, and its gusts' spread (2 m/s^2)
        gust = 2.0 * math.sqrt(2.0) * math.sin(2.1 * t)
        law.intercept.update(g, float(t), law.drag, (push[0] + gust, push[1] - gust), None, (640, 480))
    assert law.intercept.gust_m_s2 == pytest.approx(2.0, rel=0.3)
    plan = law.intercept.plan
    assert plan is not None
    steer = law.track(20.0, veh)
    assert steer.rate_m_s <= 0.0  # no descent while waiting (it climbs to keep the deck in view)
    # it leans towards the waiting point, not after the deck
    to = np.array(plan.point_ne) - g["pose"].position_ned[:2]
    a = np.array(keep_pace_accel(K, (0.0, 0.0), push, (0.0, 0.0)))
    lean = np.array([-math.tan(math.radians(steer.pitch_deg)), math.tan(math.radians(steer.roll_deg))]) * 9.81
    assert float(np.dot(lean - a, to)) > 0.0
    law.verdict.steep_since = -100.0  # asking for more than the touchdown tilt for long: no decline while it waits
    assert law.verdicts(20.0, State.TRACK, veh).decline is None


def test_the_pilot_follows_a_deck_it_can_follow():
    law = _law()
    law.drag.k, law.drag.b = K, np.array(_push(1.0, 0.0))
    est = _circle(math.pi)
    g = _geometry(law, est, est.position_ned[:2], 6.0)
    for t in np.arange(0.0, 6.0, 0.1):
        law.intercept.update(g, float(t), law.drag, tuple(law.drag.b), None, (640, 480))
    assert law.intercept.plan is None
    law._g = g
    assert law._wait(g, VehicleState(altitude_m=6.0)) is None


def test_the_intercept_is_off_by_default():
    assert pilot_config("deck", None, None).deck.intercept is False
    law = _law(on=False)
    push = _push(4.5, 0.0)
    law.drag.k, law.drag.b = K, np.array(push)
    est = _circle(math.pi)
    g = _geometry(law, est, (est.position_ned[0] + 1.0, est.position_ned[1]), 6.0)
    for t in np.arange(0.0, 20.0, 0.1):
        gust = 2.0 * math.sqrt(2.0) * math.sin(2.1 * t)
        law.intercept.update(g, float(t), law.drag, (push[0] + gust, push[1] - gust), None, (640, 480))
    assert law.intercept.plan is None
