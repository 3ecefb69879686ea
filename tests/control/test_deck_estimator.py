"""The deck estimator on synthetic measurements with known truth: convergence, consistency, late data."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.config.deck import EstimatorConfig
from tagland.control.deck_estimator import DeckEstimator, DeckMeasurement

CFG = EstimatorConfig()


def circle(t: float, r: float = 5.0, v: float = 1.0):
    """A deck on a circle (world NED, clockwise seen from above): position, speed, heading, turn rate."""
    w = v / r
    ang = w * t
    return (r * math.sin(ang), r * (1 - math.cos(ang)), -0.3), v, ang, w


def meas(t, p, yaw, rng, s=0.05, sy=0.05):
    return DeckMeasurement(t=t, position_ned=tuple(np.asarray(p) + rng.normal(0, s, 3)), position_sigma_m=(s, s, s),
                           yaw=yaw + rng.normal(0, sy), yaw_sigma_rad=sy)


def test_converges_on_a_circle():
    rng = np.random.default_rng(1)
    est = DeckEstimator(CFG)
    turn = []
    for k in range(150):
        t = 0.1 * k
        p, _, yaw, _ = circle(t)
        assert est.update(meas(t, p, yaw, rng))
        turn.append(est.predict(t).turn_rate_rad_s)
    p, v, yaw, w = circle(15.0)
    e = est.predict(15.0)
    assert math.dist(e.position_ned[:2], p[:2]) < 0.08
    assert abs(e.speed_m_s - v) < 0.12
    assert abs(float(np.mean(turn[-50:])) - w) < 0.03  # the turn rate, over the last 5 s
    assert abs((e.heading_rad - yaw + math.pi) % (2 * math.pi) - math.pi) < 0.1
    # the deck's velocity and its centripetal acceleration in world NED
    vn, ve = e.velocity_ne
    assert abs(vn - math.cos(yaw)) < 0.1 and abs(ve - math.sin(yaw)) < 0.1
    an, ae = e.accel_ne
    assert abs(an - (-v * w * math.sin(yaw))) < 0.12 and abs(ae - v * w * math.cos(yaw)) < 0.12


def _chi2_bounds(dof: int, p: float = 0.99) -> tuple[float, float]:
    """Two-sided bounds of a chi-square with `dof` degrees of freedom (Wilson-Hilferty)."""
    z = {0.95: 1.960, 0.99: 2.576}[p]
    a = 2.0 / (9.0 * dof)
    return dof * (1 - a - z * math.sqrt(a)) ** 3, dof * (1 - a + z * math.sqrt(a)) ** 3


def _model_truth(rng, steps: int, dt: float):
    """Truth drawn from the filter's own model (its priors and process noise): what NEES is defined for."""
    c = CFG
    x = np.array([0.0, 0.0, -0.3, rng.normal(0, c.init_speed_sigma_m_s), rng.uniform(-math.pi, math.pi),
                  rng.normal(0, c.init_turn_sigma_rad_s), rng.normal(0, c.init_accel_sigma_m_s2), rng.normal(0, 0.5)])
    q = np.array([c.q_position] * 3 + [c.q_speed, c.q_heading, c.q_turn, c.q_accel, c.q_heave])
    out = []
    sub = 5
    for _ in range(steps):
        for _ in range(sub):
            h = dt / sub
            v, psi = x[3], x[4]
            x[0] += v * math.cos(psi) * h
            x[1] += v * math.sin(psi) * h
            x[2] += x[7] * h
            x[3] += x[6] * h
            x[4] += x[5] * h
            x[6] *= math.exp(-h / c.accel_tau_s)
            x[5] *= math.exp(-h / c.turn_tau_s)
            x[7] *= math.exp(-h / c.heave_tau_s)
            x += rng.normal(0, np.sqrt(q * h))
        out.append(x.copy())
    return out


def test_nees_within_chi_square_bounds():
    runs, dt, steps = 40, 0.1, 60
    checks = (20, 40, 59)
    nees = {k: [] for k in checks}
    idx = [0, 1, 3, 4, 5]  # n, e, v, psi, w
    for r in range(runs):
        rng = np.random.default_rng(100 + r)
        truth = _model_truth(rng, steps, dt)
        est = DeckEstimator(CFG)
        for k, x in enumerate(truth):
            est.update(meas(k * dt, x[:3], x[4], rng, s=0.05, sy=0.05))
            if k in checks:
                e = est.predict(k * dt)
                xe = np.array(e.position_ned[:2] + (e.speed_m_s, e.heading_rad, e.turn_rate_rad_s))
                err = xe - x[idx]
                err[3] = (err[3] + math.pi) % (2 * math.pi) - math.pi
                P = e.covariance[np.ix_(idx, idx)]
                nees[k].append(float(err @ np.linalg.solve(P, err)))
    lo, hi = _chi2_bounds(runs * len(idx))
    for k in checks:
        avg = float(np.mean(nees[k]))
        assert lo / runs <= avg <= hi / runs, (k, avg, lo / runs, hi / runs)


def test_late_measurements_fused_at_their_own_time():
    rng = np.random.default_rng(3)
    ms = []
    for k in range(60):
        t = 0.1 * k
        p, _, yaw, _ = circle(t, v=2.0)
        ms.append(meas(t, p, yaw, rng))
    in_order = DeckEstimator(CFG)
    for m in ms:
        in_order.update(m)
    late = DeckEstimator(CFG)
    order = list(range(10)) + [j for k in range(10, 60, 3) for j in (k + 2, k, k + 1) if j < 60]  # each 0.1-0.2 s late
    assert sorted(order) == list(range(60))
    for k in order:
        assert late.update(ms[k])
    a, b = in_order.predict(6.5), late.predict(6.5)
    assert np.allclose(a.position_ned, b.position_ned, atol=1e-9)
    assert np.allclose(a.covariance, b.covariance, atol=1e-9)


def test_too_late_is_dropped_and_changes_nothing():
    rng = np.random.default_rng(4)
    est = DeckEstimator(CFG)
    for k in range(30):
        p, _, yaw, _ = circle(0.1 * k)
        est.update(meas(0.1 * k, p, yaw, rng))
    before = est.predict(3.0)
    old = meas(2.9 - CFG.max_lag_s - 0.05, (9.0, 9.0, -0.3), 0.0, rng)
    assert not est.update(old)
    assert np.allclose(est.predict(3.0).position_ned, before.position_ned)


def test_outlier_rejected_by_nis_then_track_restarts_on_a_persistent_jump():
    rng = np.random.default_rng(5)
    est = DeckEstimator(CFG)
    for k in range(50):
        p, _, yaw, _ = circle(0.1 * k)
        est.update(meas(0.1 * k, p, yaw, rng))
    p, _, yaw, _ = circle(5.0)
    assert not est.update(meas(5.0, (p[0] + 4.0, p[1], p[2]), yaw, rng))  # a decoy 4 m off the deck
    assert est.last_nis > 16.3
    assert math.dist(est.predict(5.0).position_ned[:2], p[:2]) < 0.2
    for k in range(51, 75):  # the deck really is over there (the track was wrong): restart within ~1 s
        t = 0.1 * k
        q, _, yaw, _ = circle(t)
        est.update(meas(t, (q[0] + 4.0, q[1], q[2]), yaw, rng))
    q, _, _, _ = circle(7.4)
    assert math.dist(est.predict(7.4).position_ned[:2], (q[0] + 4.0, q[1])) < 0.3


def test_coasting_follows_the_turn_and_grows_uncertain():
    rng = np.random.default_rng(6)
    est = DeckEstimator(CFG)
    for k in range(100):
        p, _, yaw, _ = circle(0.1 * k, v=2.0)
        est.update(meas(0.1 * k, p, yaw, rng, s=0.03))
    now, later = est.predict(9.9), est.predict(11.9)
    assert later.position_sigma_m > 2 * now.position_sigma_m
    assert later.age_s > now.age_s
    p, _, _, _ = circle(11.9, v=2.0)
    straight = np.array(now.position_ned[:2]) + 2.0 * np.array(now.velocity_ne)
    # the turn is kept: 2 s ahead on the circle, far closer than a straight-line prediction
    assert math.dist(later.position_ned[:2], p[:2]) < 0.3 < math.dist(straight, p[:2])


def test_hint_alone_gives_position_and_velocity():
    rng = np.random.default_rng(7)
    est = DeckEstimator(CFG)
    for k in range(50):
        t = 0.2 * k
        p = (3.0 * t, 10.0, 0.0)
        est.update(DeckMeasurement(t=t, position_ned=(p[0] + rng.normal(0, 0.5), p[1] + rng.normal(0, 0.5), math.nan),
                                   position_sigma_m=(0.5, 0.5, 1.0), velocity_ne=(3.0 + rng.normal(0, 0.2), 0.0),
                                   velocity_sigma_m_s=0.2, source="hint"))
    e = est.predict(9.8)
    assert math.dist(e.position_ned[:2], (29.4, 10.0)) < 0.6
    assert math.dist(e.velocity_ne, (3.0, 0.0)) < 0.2


def test_a_wandering_hint_does_not_keep_the_camera_out_nor_let_a_decoy_in():
    """A rover's GNSS 3 m off (its error wanders, correlated over ~30 s): fused as white noise, hundreds of hints
    made a confident track there, and frames of the deck failed its gate while the hints passed. The hints may not
    make the track surer than one hint, so the frames are taken, and the hints do not drag the track back; a copy of
    the board's tag 25 m away, seen for seconds, disagrees with the hint and never restarts the track."""
    rng = np.random.default_rng(8)
    est = DeckEstimator(CFG)

    def hint(t):
        p, v, psi, _ = circle(t)
        return DeckMeasurement(t=t, position_ned=(p[0] + 3.0, p[1], math.nan), position_sigma_m=(3.0, 3.0, 1.0),
                               velocity_ne=(v * math.cos(psi), v * math.sin(psi)), velocity_sigma_m_s=0.5,
                               source="hint")

    for k in range(150):  # 30 s of hints at 5 Hz
        est.update(hint(0.2 * k))
    assert est.predict(29.8).position_sigma_m > 2.0  # no surer than one hint
    for k in range(300, 340):  # 3 s of a decoy at 10 Hz, with the hints still coming at 5 Hz
        t = 0.1 * k
        est.update(meas(t, (25.0, 0.0, -0.3), 0.0, rng))
        if k % 2 == 0:
            est.update(hint(t + 0.05))
    p, _, _, _ = circle(33.95)
    assert math.dist(est.predict(33.95).position_ned[:2], (p[0] + 3.0, p[1])) < 2.0  # still on the hints
    for k in range(340, 370):  # 3 s of frames of the deck
        t = 0.1 * k
        p, _, yaw, _ = circle(t)
        assert est.update(meas(t, p, yaw, rng)) or k < 345
        if k % 2 == 0:
            est.update(hint(t + 0.05))
    p, _, _, _ = circle(36.95)
    assert math.dist(est.predict(36.95).position_ned[:2], p[:2]) < 0.3


def test_a_still_decoy_seen_first_is_dropped_for_the_hints_that_drive_away():
    """A copy of the board's tag on the ground 3 m from where the car's GNSS says it is, seen first: frames of it
    make a still track while the hints say the car drives off at 3 m/s. The rejected hints restart the track."""
    rng = np.random.default_rng(9)
    est = DeckEstimator(CFG)
    for k in range(60):  # 6 s: frames of the decoy at 10 Hz, hints of the car at 5 Hz
        t = 0.1 * k
        est.update(meas(t, (3.0, 0.0, -0.3), 0.0, rng))
        if k % 2 == 0:
            est.update(DeckMeasurement(t=t, position_ned=(3.0 * t, 0.0, math.nan), position_sigma_m=(3.0, 3.0, 1.0),
                                       velocity_ne=(3.0, 0.0), velocity_sigma_m_s=0.5, source="hint"))
    e = est.predict(5.9)
    assert math.dist(e.velocity_ne, (3.0, 0.0)) < 1.0 and e.position_ned[0] > 10.0


finite = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(finite, finite, finite, finite, finite, st.floats(-1, 10)), max_size=25), finite)
def test_any_input_gives_finite_bounded_output(rows, tq):
    est = DeckEstimator(CFG)
    for t, n, e, yaw, s, v in rows:
        est.update(DeckMeasurement(t=t, position_ned=(n, e, -0.3), position_sigma_m=(s, s, s), yaw=yaw,
                                   velocity_ne=(v, v), velocity_sigma_m_s=abs(s)))
    for q in (tq, 0.0, 1e9):
        out = est.predict(q)
        if out is None:
            continue
        vals = list(out.position_ned) + [out.speed_m_s, out.heading_rad, out.turn_rate_rad_s, out.accel_m_s2]
        assert all(math.isfinite(v) for v in vals) and np.all(np.isfinite(out.covariance))
        assert all(abs(v) <= 1e5 for v in vals)
        assert np.all(np.diag(out.covariance) <= CFG.max_position_var + 1e-6)
