"""The outcome judge on real physics: a motor cut in flight is a crash, a gentle LAND beside the deck a miss."""

import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.sim.outcome import Judge
from tagland.sim.world import SimWorld
from tagland.types import PilotState as S


def _judge_until(world, judge, t_end, state=S.TRACK):
    while world.time < t_end:
        world.step_physics()
        v = judge.update(world.truth(), world.autopilot.armed, state, True)
        if v is not None:
            return v
    return judge.at_time_limit(state, True)


@pytest.mark.parametrize("physics_hz", [250.0, 500.0])
def test_motor_cut_in_flight_is_a_crash(physics_hz):
    """Judged on the approach speed (~10 m/s after a 6 m fall), not on what the contact step's
    impulse has left of it, which depends on the step size (0.8 m/s at 250 Hz, 6 m/s at 500 Hz)."""
    w = SimWorld(ScenarioConfig(), physics_hz=physics_hz)
    w.autopilot.takeoff(6.0)
    w.advance(6.0)
    j = Judge()
    for _ in range(10):
        j.update(w.truth(), True, S.TRACK, True)
    w.autopilot.armed = False  # motors stop (a failure, not a command PX4 would accept)
    v = _judge_until(w, j, 12.0)
    assert v.outcome == "crashed" and "m/s" in v.reason
    assert 9.5 < j.touchdown["vertical_speed"] < 11.0  # sqrt(2 g 5.8 m) = 10.7 m/s less the rotor and frame drag


def test_land_on_the_ground_beside_the_deck_is_missed_with_its_offset():
    w = SimWorld(ScenarioConfig())
    w.autopilot.takeoff(3.0)
    w.advance(4.0)
    w.autopilot.land()
    j = Judge(rest_s=2.0)
    v = _judge_until(w, j, 30.0)
    assert v.outcome == "missed" and j.touchdown is not None and not j.touchdown["on_deck"]
    assert 3.0 < j.touchdown["offset"] < 7.0  # the rover circles 5 m away
    assert j.touchdown["vertical_speed"] < 1.0


def test_time_limit_verdicts():
    j = Judge()
    assert j.at_time_limit(S.TRACK, True).outcome == "timeout"
    assert Judge().at_time_limit(S.LOST, True).outcome == "missed"
    assert Judge().at_time_limit(S.SEARCH, False).outcome == "timeout"
    assert Judge().at_time_limit(S.ABORT, True).outcome == "aborted"
