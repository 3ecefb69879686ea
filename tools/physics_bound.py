"""Which trials of a deck batch the airframe can land at all: the tilt keeping pace needs against the touchdown tilt.

    python tools/physics_bound.py runs/q-wind [runs/q-fast5 ...]

For each trial (its scenario from trials.csv: rover path, speed and radius, the steady wind) the
deck is followed around its path with the yaw on the deck's heading (the deck preset). At each
point the vehicle must hold the deck's velocity through the air, against the simulator's own
rotor drag (sim/hexacopter.py: PX4's Typhoon H480 SDF, per rotor F = -|w| c v_perp), the thrust
lost to the axial airspeed and the frame drag, and turn with it (the centripetal acceleration).
Checked against a flight in the simulator (deck preset, 3 m/s of steady wind, no gust, seed 1,
while following above 1 m): the measured tilt is the predicted one +1.0 deg on average, std 1.9
deg, over 72 samples at 2.3-3.9 m/s of airspeed. The force balance gives the tilt and its
direction in the body frame; the airframe touches down with at most `contact_tilt_deg` in that
direction (tagland.control.airframe: 37 deg ahead or aside, 28 towards a corner). A trial is
landable when some point of the path needs no more than that, at the steady wind (gusts, std
`gust` m/s per axis over ~2 s, come and go: a lull can be waited for), and, stricter, with one
sigma of gust added to the wind's speed; followable when no point of the path needs more than the
pilot's 40 deg (else the deck is lost on the upwind leg). The geometric contact tilt is used, not
the pilot's limit (less AirframeConfig's 4 deg margin for the attitude loop's overshoot).
Prints one line a trial and a summary per arm: how many are landable, and the outcomes.
"""

from __future__ import annotations

import csv
import json
import math
import sys
from collections import defaultdict

from tagland.config.deck import AirframeConfig
from tagland.control.airframe import contact_tilt_deg
from tagland.sim.hexacopter import DEFAULT_PARAMS as P

_N = len(P.rotor_pos_flu)


def steady(a_ne: tuple[float, float], air_ne: tuple[float, float]) -> tuple[tuple[float, float, float], float]:
    """(the body's up axis N E Up, each rotor's speed rad/s) holding the acceleration `a_ne` at the airspeed `air_ne`.

    The simulator's force laws (tagland.sim.world `_rotor_wrench`) at steady state, the body rates zero:
    thrust T along the body's up axis z_b, scaled by (1 - |v.z_b| / 25) per rotor; rotor drag -N c w
    v_perp (the air velocity in the disc, which has a part up the slope of the lean); frame drag
    -k |v| v. Solved for the z_b and T that hold `a_ne` level, by fixed-point iteration."""
    m, g, n = P.mass_kg, P.gravity, _N
    k = 0.5 * P.air_density * P.frame_cda_m2
    vn, ve = air_ne  # the vehicle's velocity through the air, N E (up 0)
    speed = math.hypot(vn, ve)
    z = (0.0, 0.0, 1.0)  # the body's up axis, N E Up
    w = math.sqrt(m * g / (n * P.motor_constant))
    for _ in range(80):
        uz = vn * z[0] + ve * z[1]
        perp = (vn - uz * z[0], ve - uz * z[1], -uz * z[2])
        cd = n * P.rotor_drag_coefficient * w
        # T z_b = m a - drag + m g up
        req = (m * a_ne[0] + cd * perp[0] + k * speed * vn, m * a_ne[1] + cd * perp[1] + k * speed * ve,
               m * g + cd * perp[2])
        thrust = math.sqrt(sum(x * x for x in req))
        z_new = tuple(x / thrust for x in req)
        z = tuple(0.5 * (a + b) for a, b in zip(z, z_new))
        norm = math.sqrt(sum(x * x for x in z))
        z = tuple(x / norm for x in z)
        scale = max(1.0 - abs(vn * z[0] + ve * z[1]) / P.thrust_zero_airspeed, 1e-3)
        w = math.sqrt(thrust / (n * P.motor_constant * scale))
    return z, w


def tilt_for(a_ne: tuple[float, float], air_ne: tuple[float, float]) -> tuple[float, tuple[float, float]]:
    """(tilt deg, the direction of the lean NE) holding the acceleration `a_ne` at the airspeed `air_ne`."""
    z, _ = steady(a_ne, air_ne)
    return math.degrees(math.acos(min(z[2], 1.0))), (z[0], z[1])


def _path_points(sc: dict, n: int = 72):
    """(deck velocity NE, its acceleration NE, heading rad) around the deck's path, steadily driven.

    A circle turns clockwise (tagland.sim.rover); a line keeps its heading (`rover_phase_deg`); any other
    path (random, waypoints, figure8) is taken at every heading without a turn (bounds the need from below)."""
    speed, path = float(sc.get("rover_speed", 1.0)), sc.get("rover_path", "circle")
    radius = float(sc.get("rover_radius", 5.0))
    for k in range(n):
        psi = math.radians(float(sc.get("rover_phase_deg") or 0.0)) if path == "line" else 2.0 * math.pi * k / n
        v = (speed * math.cos(psi), speed * math.sin(psi))
        if path == "circle":
            c = speed * speed / radius  # towards the centre: the turn's side of the heading
            a = (-c * math.sin(psi), c * math.cos(psi))
        else:
            a = (0.0, 0.0)
        yield v, a, psi


def margins(sc: dict, extra_wind: float = 0.0) -> tuple[float, float]:
    """(max over the path of (contact tilt in the lean's direction - tilt needed), the most tilt the path needs), deg.

    The first >= 0: some point of the path can be landed on; `extra_wind` m/s is added to the steady wind's speed."""
    air = AirframeConfig()
    wind, frm = float(sc.get("wind", 0.0)), math.radians(float(sc.get("wind_direction_deg", 0.0)))
    wind += extra_wind if wind > 0.0 else 0.0
    wn, we = -wind * math.cos(frm), -wind * math.sin(frm)  # the wind blows from `frm`
    best, most = -math.inf, 0.0
    for v, a, psi in _path_points(sc):
        tilt, (fn, fe) = tilt_for(a, (v[0] - wn, v[1] - we))
        fwd, right = fn * math.cos(psi) + fe * math.sin(psi), -fn * math.sin(psi) + fe * math.cos(psi)
        lean = math.atan2(-right, fwd) if math.hypot(fwd, right) > 1e-9 else math.pi / 4  # FLU, 0: nose down
        best, most = max(best, contact_tilt_deg(air, lean) - tilt), max(most, tilt)
    return best, most


def main(dirs: list[str]) -> None:
    max_tilt = 40.0  # GridConfig.max_tilt_deg: the pilot's lean limit while following
    rows = defaultdict(list)
    for d in dirs:
        for r in csv.DictReader(open(f"{d}/trials.csv")):
            sc = json.loads(r["summary"])["scenario"] if r.get("summary") else {}
            if not sc:
                continue
            (geo, most), (gusty, _) = margins(sc), margins(sc, float(sc.get("gust", 0.0)))
            rows[(d, r["arm"])].append((geo >= 0.0, gusty >= 0.0, most <= max_tilt, r["outcome"], r["index"]))
            print(f"{d} {r['arm']} {r['index']:>3} wind {float(sc.get('wind', 0)):4.1f} speed "
                  f"{float(sc.get('rover_speed', 1)):4.1f}  margin {geo:+5.1f} deg ({gusty:+5.1f} with a 1-sigma gust "
                  f"on the wind), the path needs up to {most:4.1f} deg  {r['outcome']}")
    print("\narm | trials | landable at the steady wind | ... and with a 1-sigma gust on it | followable all the "
          "way within 40 deg | landed of the landable | the landable not landed (pilot failures) | outcomes of the rest")
    for (d, arm), xs in rows.items():
        n_land, n_gust, n_follow = (sum(x[k] for x in xs) for k in range(3))
        landed = sum(1 for x in xs if x[0] and x[3] == "landed")
        failed = [f"{x[4]} {x[3]}" for x in xs if x[0] and x[3] != "landed"]
        rest = defaultdict(int)
        for x in xs:
            if not x[0]:
                rest[x[3]] += 1
        print(f"{d} {arm} | {len(xs)} | {n_land} | {n_gust} | {n_follow} | {landed}/{n_land} | "
              f"{', '.join(failed) or '-'} | {dict(rest) or '-'}")

if __name__ == "__main__":
    main(sys.argv[1:])
