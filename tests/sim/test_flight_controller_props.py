"""Whatever it is sent, the flight controller's motor commands stay finite and inside 0..1."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.config.scenario import ScenarioConfig
from tagland.sim.world import SimWorld

_WORLD = SimWorld(ScenarioConfig())
_WORLD.autopilot.takeoff(4.0)
_WORLD.advance(5.0)
_K = _WORLD._fc_kinematics()

anyfloat = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=150, deadline=None)
@given(targets=st.lists(st.tuples(anyfloat, anyfloat, anyfloat, anyfloat), min_size=1, max_size=8),
       cmds=st.lists(st.sampled_from(["hold", "land", "offboard", "takeoff", "none"]), min_size=1, max_size=8))
def test_motor_commands_finite_and_bounded(targets, cmds):
    import copy

    fc = copy.deepcopy(_WORLD.autopilot)
    t = _WORLD.time
    for (r, p, y, th), c in zip(targets, cmds):
        fc.set_attitude_target(r, p, y, th, t)
        if c == "hold":
            fc.hold()
        elif c == "land":
            fc.land()
        elif c == "offboard":
            fc.start_offboard()
        elif c == "takeoff":
            fc.takeoff(th if math.isfinite(th) else 3.0)
        for _ in range(5):
            t += fc.dt
            u = fc.update(t, _K)
            assert len(u) == 6 and all(math.isfinite(x) and 0.0 <= x <= 1.0 for x in u)
        st_ = fc.state()
        assert all(math.isfinite(v) for v in (st_.roll, st_.pitch, st_.yaw, st_.altitude_m, *st_.velocity_ned))
