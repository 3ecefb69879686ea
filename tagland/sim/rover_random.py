"""`rover_path = "random"`: seeded manoeuvres within limits, like a car in town.

A manoeuvre is a target speed and a target heading for a while, drawn from the seed:
- cruise: a new speed in [rover_speed_min, rover_speed_max], heading held, 3-8 s;
- turn: left or right by 45-180 deg on a radius of 4-25 m;
- lane change: 3.5 m to one side (steer off by 15-25 deg, then back), the road's heading kept;
- stop (only when rover_speed_min is 0): brake to rest, wait 1-4 s, go again.
Beyond max(3 rover_radius, 15 m) from the path centre the next manoeuvre turns back towards it.

The rover starts at rest where the circle would start (rover_phase_deg about the centre, facing
clockwise) and follows the targets with a speed loop and a heading loop whose outputs are limited
so that the deck's motion stays smooth and within the limits: |yaw rate| <= rover_max_turn_rate,
<= speed / 2 m (a car's turning circle), lateral acceleration <= 0.8 rover_max_accel, and the
speed changes by at most what is left of rover_max_accel (|a| <= rover_max_accel in total).
Integrated at 50 Hz; `tagland.sim.rover_track.Track` interpolates (continuous velocity).
"""

from __future__ import annotations

import math

import numpy as np

from tagland.sim.rover_track import Track, _wrap

RANDOM_DEFAULT_ACCEL = 1.5  # m/s^2 when rover_max_accel is not set: a calm driver
DT = 0.02
LANE_M = 3.5
MIN_TURN_RADIUS_M = 2.0
HEADING_GAIN = 1.0  # 1/s: heading error -> yaw rate
LATERAL_SHARE = 0.8  # of rover_max_accel that turning may use
YAW_ACCEL_PER_S = 2.0  # yaw-rate slew, in units of the yaw-rate limit per second


def random_track(sc) -> Track:
    rng = np.random.default_rng([sc.seed, 0x524F5652])
    vmax = sc.rover_speed if sc.rover_speed_max is None else sc.rover_speed_max
    vmin = min(sc.rover_speed_min, vmax)
    a_max = sc.rover_max_accel or RANDOM_DEFAULT_ACCEL
    r_lim = math.radians(sc.rover_max_turn_rate)
    roam = max(3.0 * sc.rover_radius, 15.0)
    cn, ce = sc.rover_center_north, sc.rover_center_east
    ph = math.radians(sc.rover_phase_deg)
    n, e, psi = cn + sc.rover_radius * math.cos(ph), ce + sc.rover_radius * math.sin(ph), ph + math.pi / 2.0
    v = r = 0.0
    plan: list[tuple[float, float, float]] = []  # (duration s, target speed, target heading)
    v_t = float(rng.uniform(max(vmin, 0.5 * vmax), vmax))
    plan.append((float(rng.uniform(3.0, 8.0)), v_t, psi))
    ts, ns, es, vns, ves, yaws = [], [], [], [], [], []
    steps = int(math.ceil((sc.max_duration + 2.0) / DT)) + 1
    left = 0.0
    for k in range(steps):
        if left <= 0.0:
            if not plan:
                plan.extend(_next(rng, n - cn, e - ce, psi, v_t, vmin, vmax, a_max, roam))
            left, v_t, psi_t = plan.pop(0)
        ts.append(k * DT)
        ns.append(n)
        es.append(e)
        vns.append(v * math.cos(psi))
        ves.append(v * math.sin(psi))
        yaws.append(psi)
        # heading loop -> yaw rate, limited; then the speed loop with what is left of the acceleration
        cap = min(r_lim, LATERAL_SHARE * a_max / max(v, 1e-6), v / MIN_TURN_RADIUS_M)
        r_des = max(-cap, min(cap, HEADING_GAIN * _wrap(psi_t - psi)))
        dr = YAW_ACCEL_PER_S * r_lim * DT
        r = max(-cap, min(cap, r + max(-dr, min(dr, r_des - r))))
        a_long = math.sqrt(max(a_max * a_max - (v * r) ** 2, 0.0))
        vn0, ve0 = v * math.cos(psi), v * math.sin(psi)
        v = max(0.0, v + max(-a_long * DT, min(a_long * DT, v_t - v)))
        psi += r * DT
        # trapezoidal, so that the Hermite curve between samples has the samples' acceleration
        n += 0.5 * (vn0 + v * math.cos(psi)) * DT
        e += 0.5 * (ve0 + v * math.sin(psi)) * DT
        left -= DT
    return Track(ts, ns, es, vns, ves, yaws)


def _next(rng, dn, de, psi, v_now, vmin, vmax, a_max, roam):
    """The next manoeuvre(s) as [(duration, target speed, target heading)]."""
    v_t = float(rng.uniform(vmin, vmax))
    kinds = ["cruise", "turn", "lane", "stop"] if vmin == 0.0 else ["cruise", "turn", "lane"]
    p = np.array([0.3, 0.35, 0.2, 0.15][: len(kinds)])
    kind = kinds[int(rng.choice(len(kinds), p=p / p.sum()))]
    if kind != "stop" and math.hypot(dn, de) > roam:  # far out: turn back towards the centre
        home = math.atan2(-de, -dn)
        v_t = max(v_t, 0.3 * vmax)
        return [(abs(_wrap(home - psi)) / max(v_t / 10.0, 0.05) + 3.0, v_t, home)]
    if kind == "cruise":
        return [(float(rng.uniform(3.0, 8.0)), v_t, psi)]
    if kind == "turn":
        v_t = max(v_t, 0.3 * vmax)
        radius = float(rng.uniform(4.0, 25.0))
        angle = float(rng.uniform(math.radians(45), math.pi)) * (1 if rng.random() < 0.5 else -1)
        rate = max(v_t / radius, 0.05)
        return [(abs(angle) / rate + 2.0, v_t, psi + angle)]
    if kind == "lane":
        v_t = max(v_t, 0.3 * vmax, 0.5)
        delta = math.radians(float(rng.uniform(15.0, 25.0))) * (1 if rng.random() < 0.5 else -1)
        t_side = LANE_M / (v_t * abs(math.sin(delta)))
        return [(t_side, v_t, psi + delta), (3.0, v_t, psi)]
    hold = float(rng.uniform(1.0, 4.0))
    return [(v_now / a_max + hold, 0.0, psi), (2.0, max(v_t, 0.5 * vmax), psi)]
