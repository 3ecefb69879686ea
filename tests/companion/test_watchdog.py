"""The watchdog's decisions, on a fake clock (no threads started)."""

from __future__ import annotations

import math

from tagland.config.fly import WatchdogConfig
from tagland.types import AttitudeSetpoint
from tagland.companion.watchdog import Watchdog


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def _dog(clock, last=AttitudeSetpoint(math.radians(20), math.radians(-10), 0.3, 0.6)):
    calls = []
    cfg = WatchdogConfig(pilot_limit_s=0.3, camera_limit_s=0.5, level_s=0.0)
    dog = Watchdog(cfg, level=lambda yaw, th: calls.append(("level", yaw, th)), hold=lambda: calls.append(("hold",)) or "hold",
                   lock_out=lambda: calls.append(("lock",)), last_attitude=lambda: last, clock=clock)
    return dog, calls


def test_quiet_while_not_under_offboard_control():
    c = Clock()
    dog, _ = _dog(c)
    c.t += 10.0
    assert dog.check() is None


def test_pilot_stall_trips_after_the_limit_only():
    c = Clock()
    dog, calls = _dog(c)
    dog.set_active(True)
    dog.feed_pilot()
    dog.feed_camera()
    c.t += 0.29
    assert dog.check() is None
    c.t += 0.02
    reason = dog.check()
    assert reason and reason.startswith("pilot loop stalled")
    dog._fire(reason)
    # order: lock the pilot out, level, then hold
    assert [k[0] for k in calls] == ["lock", "level", "hold"]
    _, yaw, thrust = calls[1]
    assert yaw == 0.3
    assert math.isclose(thrust, 0.6 * math.cos(math.radians(20)) * math.cos(math.radians(-10)))
    assert dog.trip.action == "hold" and dog.tripped.is_set()
    assert dog.check() is None  # trips once


def test_camera_stall_trips():
    c = Clock()
    dog, _ = _dog(c)
    dog.set_active(True)
    dog.feed_camera()
    for _ in range(6):
        c.t += 0.1
        dog.feed_pilot()
    assert dog.check().startswith("camera stalled")


def test_a_failing_link_is_reported_not_raised():
    c = Clock()
    dog = Watchdog(WatchdogConfig(level_s=0.0), level=lambda y, t: (_ for _ in ()).throw(RuntimeError("gone")),
                   hold=lambda: "hold", lock_out=lambda: None, last_attitude=lambda: None, clock=c)
    dog._fire("pilot loop stalled")
    assert dog.trip.action.startswith("failed: gone")
