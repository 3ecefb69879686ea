"""The touchdown guard (flight/touchdown_guard.py): PX4 ends up landed and disarmed, never armed on a
moving deck. Limits from PX4's land detector (MulticopterLandDetector.cpp `_get_ground_contact_state`:
no ground contact above LNDMC_XY_VEL_MAX) and commander's auto-disarm (COM_DISARM_LAND)."""

from __future__ import annotations

import math

import pytest

from tagland.flight.touchdown_guard import GuardLimits, TouchdownGuard
from tagland.types import FlightMode, VehicleState


def _v(speed=1.0, vz=0.0, tilt_deg=1.0, landed=False, armed=True):
    return VehicleState(roll=math.radians(tilt_deg), velocity_ned=(speed, 0.0, vz), armed=armed, landed=landed,
                        mode=FlightMode.OFFBOARD)


def _run(guard, seconds, state="touchdown", t0=0.0, **kw):
    out, t = [], t0
    while t < t0 + seconds - 1e-9:
        t += 0.1
        a = guard.update(t, state, _v(**kw))
        out.append((round(t, 1), a.kind if a else None))
    return out


def test_px4_landing_by_itself_needs_nothing():
    g = TouchdownGuard()
    assert all(a is None for _, a in _run(g, 0.5))
    assert all(a is None for _, a in _run(g, 2.0, t0=0.5, landed=True))  # within COM_DISARM_LAND + margin
    assert all(a is None for _, a in _run(g, 2.0, t0=2.5, landed=True, armed=False))


def test_landed_but_still_armed_is_disarmed_by_command():
    g = TouchdownGuard(GuardLimits(disarm_land_s=2.0, disarm_margin_s=2.0))
    acts = _run(g, 5.0, landed=True)
    first = next(t for t, a in acts if a)
    assert dict(acts)[first] == "disarm" and 3.9 <= first <= 4.2


def test_deck_faster_than_lndmc_xy_vel_max_is_force_disarmed_after_contact_with_evidence():
    g = TouchdownGuard(GuardLimits(xy_vel_max=1.5, contact_s=1.0))
    acts = _run(g, 2.0, speed=2.2, vz=0.05)
    first = next(t for t, a in acts if a)
    assert dict(acts)[first] == "force_disarm" and 0.9 <= first <= 1.2
    reason = g.actions[-1][1].reason
    assert "LNDMC_XY_VEL_MAX 1.5" in reason and "ground speed >= 2.20" in reason and "|vz| <= 0.05" in reason


def test_no_contact_no_disarm():
    g = TouchdownGuard()
    assert all(a is None for _, a in _run(g, 10.0, speed=2.2, vz=0.6))  # still descending / bouncing
    assert all(a is None for _, a in _run(g, 10.0, speed=2.2, tilt_deg=30.0))


def test_slow_deck_without_px4_landing_hands_over_to_land_then_force_disarms():
    g = TouchdownGuard(GuardLimits(land_after_s=3.0, force_after_land_s=6.0))
    acts = _run(g, 10.0, speed=0.3)  # contact from the first step, t = 0.1
    land = next(t for t, a in acts if a == "land")
    force = next(t for t, a in acts if a == "force_disarm")
    assert 3.0 <= land <= 3.2 and 8.9 <= force - land + 3.0 <= 9.2
    assert all(a == "land" for t, a in acts if land <= t < force)


def test_a_moving_deck_below_lndmc_xy_vel_max_is_force_disarmed_not_handed_to_land():
    g = TouchdownGuard(GuardLimits(land_after_s=3.0, land_max_speed=0.5))
    acts = _run(g, 5.0, speed=1.3)  # a car at 1.3 m/s: PX4 LAND would hold the vehicle's position against it
    first = next(t for t, a in acts if a)
    assert dict(acts)[first] == "force_disarm" and 3.0 <= first <= 3.2
    assert "land" not in {a for _, a in acts}
    assert "moving faster than 0.5 m/s" in g.actions[-1][1].reason


def test_a_speed_dip_in_the_window_is_not_a_fast_deck():
    g = TouchdownGuard(GuardLimits(xy_vel_max=1.5, contact_s=1.0, land_after_s=3.0))
    acts = _run(g, 0.5, speed=2.0) + _run(g, 0.1, t0=0.5, speed=1.0) + _run(g, 1.0, t0=0.6, speed=2.0)
    assert all(a is None for _, a in acts)


def test_a_deck_that_sets_off_from_a_stop_is_force_disarmed_not_handed_to_land():
    g = TouchdownGuard(GuardLimits(land_after_s=3.0, land_max_speed=0.5))
    acts = _run(g, 1.0, speed=0.15) + _run(g, 2.5, t0=1.0, speed=1.2)  # slow at contact, 1.2 m/s at 3 s
    assert "land" not in {a for _, a in acts}
    first = next(t for t, a in acts if a)
    assert dict(acts)[first] == "force_disarm" and 3.0 <= first <= 3.2
    assert "up to 1.20" in g.actions[-1][1].reason


class _TouchedDown:
    """A pilot already in TOUCHDOWN, commanding level attitude at minimum thrust."""

    def __init__(self):
        from tagland.types import PilotState, PilotStatus

        self.status = PilotStatus(state=PilotState.TOUCHDOWN)

    def step(self, obs, t):
        from tagland.types import AttitudeSetpoint

        return AttitudeSetpoint(0.0, 0.0, 0.0, 0.08)


def _core_run(seconds: float, **vehicle):
    """The flight core (the one every path steps) over a vehicle on the deck: what each step applied."""
    from tagland.flight.core import FlightCore
    from tagland.types import Observation

    core, out, t = FlightCore(_TouchedDown()), [], 0.0
    while t < seconds - 1e-9:
        t += 0.1
        applied = core.step(t, _v(**vehicle), lambda v, h: Observation(vehicle=v), lambda sp: sp)
        out.append((round(t, 1), type(applied).__name__, core.disarm_request.kind if core.disarm_request else None))
    return core, out


def test_the_flight_core_runs_the_guard_for_every_path():
    """The core (lockstep sim, fly) asks for the force-disarm on a fast deck, re-asked only every 2 s."""
    core, out = _core_run(4.0, speed=2.2, vz=0.05)
    asks = [t for t, _, d in out if d == "force_disarm"]
    assert asks and 0.9 <= asks[0] <= 1.2 and len(asks) == 2 and 1.9 < asks[1] - asks[0] < 2.2
    assert all(kind == "AttitudeSetpoint" for _, kind, _ in out)  # the pilot's setpoint still goes out
    assert core.guard_actions()[0]["action"] == "force_disarm"


def test_the_flight_core_hands_a_slow_deck_to_land():
    core, out = _core_run(4.0, speed=0.3)
    kinds = [kind for t, kind, _ in out if t >= 3.2]
    assert kinds and all(k == "LandSetpoint" for k in kinds)  # the setpoint applied is LAND


@pytest.mark.slow  # a lockstep flight, ~10 s of CPU
def test_the_lockstep_simulator_goes_through_the_guard(tmp_path):
    """`tagland sim` flies the same flight core: on a deck at 2 m/s (> LNDMC_XY_VEL_MAX) PX4's detector
    never says landed, and the guard force-disarms after 1 s of contact, its evidence in the summary."""
    from tagland.config.scenario import ScenarioConfig
    from tagland.sim.runner import simulate

    s = simulate(ScenarioConfig(controller="deck", rover_speed=2.0, seed=1, max_duration=60.0), tmp_path / "s",
                 video=False)
    assert s["outcome"] == "landed" and s["landed_on_deck"]
    (guard,) = s["touchdown_guard"]
    assert guard["action"] == "force_disarm" and "LNDMC_XY_VEL_MAX 1.5" in guard["reason"]
    events = [(e["t"], e["event"]) for e in s["autopilot_events"]]
    assert "landed" not in [e for _, e in events]  # PX4's detector never did
    assert any(e == "disarmed" and abs(t - guard["t"]) < 0.05 for t, e in events)
