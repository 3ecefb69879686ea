"""The deck pilot closes its loop on the toy point mass, also with frames stamped 0.2 s late on arrival.

The toy (tests/control/_pointmass.py) carries no position error and no wind; the sign checks here
are the pilot's (board pose into the world, the law's acceleration, the descent and the commit),
the real closed-loop proof is the simulator's.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest

from tagland.config.deck import AirframeConfig
from tagland.config.pilot import PRESETS, pilot_config
from tagland.control.airframe import TouchdownTilt, contact_angles_deg, contact_tilt_deg, touchdown_tilt_limit_deg
from tagland.control.mission import LEGAL, State
from tagland.control.pilot import Pilot
from tagland.types import Detection, Observation, TagPose, VehicleState

from ._pointmass import DECK_UP, F, H, W, World


def _board_pose(world: World, t: float) -> TagPose | None:
    """camera <- board for the nadir camera of a yaw-0 vehicle: camera x = east, y = south, z = down."""
    c, psi = world.deck(t)
    h = -world.p[2] - DECK_UP
    dn, de = c - world.p[:2]
    x, y = de, -dn
    if h < 0.3 or abs(F * x / h) > W / 2 or abs(F * y / h) > H / 2:
        return None
    R = np.array([[math.sin(psi), math.cos(psi), 0.0], [-math.cos(psi), math.sin(psi), 0.0], [0.0, 0.0, 1.0]])
    return TagPose(R=R, t=np.array([x, y, h]))


def _state(world: World, t: float) -> VehicleState:
    s = world.state()
    return VehicleState(roll=s.roll, pitch=s.pitch, yaw=0.0, velocity_ned=s.velocity_ned, altitude_m=s.altitude_m,
                        armed=s.armed, landed=s.landed, mode=s.mode, position_ned=tuple(world.p), time_s=t)


def _no_corners(world: World, t: float) -> tuple[Detection, ...]:
    return (Detection(0, np.zeros((4, 2)), (W / 2, H / 2), 50.0, tag_size_m=0.5),)


def fly(pilot: Pilot, world: World, latency: float = 0.0, duration: float = 60.0, dt: float = 0.02,
        detections=_no_corners, seen=None):
    """Frames at 10 Hz, each arriving `latency` after capture and stamped on arrival; `detections(world, t)` the
    frame's tags when the board is in view (default: the large tag without its corners), `seen(t, height)` called
    each step."""
    t = 0.0
    history: deque = deque(maxlen=40)
    pending: deque = deque()
    frame = (None, None, ())
    while t < duration and world.touch is None:
        history.append(_state(world, t))
        if round(t / dt) % 5 == 0:
            bp = _board_pose(world, t)
            pending.append((t + latency, bp, () if bp is None else detections(world, t)))
        while pending and pending[0][0] <= t + 1e-9:
            frame = pending.popleft()
        obs = Observation(vehicle=history[-1], detections=frame[2], capture_time=frame[0], image_size=(W, H),
                          focal_px=F, board_pose=frame[1], vehicle_history=tuple(history))
        world.step(pilot.step(obs, t), t, dt)
        if seen is not None:
            seen(t, -world.p[2] - DECK_UP)
        t += dt
    return world.touch


@pytest.mark.parametrize("latency", [0.0, 0.2])
def test_deck_pilot_lands_on_the_moving_deck(latency):
    cfg = pilot_config("deck", overrides={"estimator": {"camera_offset_frd_m": (0.0, 0.0, 0.0)}})
    p = Pilot(cfg)
    touch = fly(p, World(speed=1.0, drag=0.5), latency=latency)
    assert touch is not None, p.status.state
    on_deck, offset, _ = touch
    assert on_deck and offset < 0.3, (offset, p.status.transitions)
    assert "final" in [tr.target for tr in p.status.transitions]


def test_deck_preset_is_the_deck_law_and_the_others_unchanged():
    assert PRESETS["deck"].law == "deck"
    assert all(PRESETS[n].law == "image" for n in ("paper", "tagland", "pursuit"))


def test_go_around_and_decline_are_legal_transitions_only_from_the_approach():
    assert State.GO_AROUND in LEGAL[State.TRACK] and State.GO_AROUND in LEGAL[State.FINAL]
    assert LEGAL[State.GO_AROUND] == frozenset({State.TRACK, State.LOST, State.LANDED})
    assert State.ABORT in LEGAL[State.TRACK]


def test_touchdown_tilt_limit_from_the_simulators_airframe():
    from tagland.config.deck import AirframeConfig
    from tagland.sim.hexacopter import DEFAULT_PARAMS as P

    a = AirframeConfig()
    assert a.skid_y_m == P.skid_y and math.isclose(a.skid_bottom_z_m, P.gear_bottom_flu, abs_tol=1e-6)
    assert math.isclose(a.skid_front_x_m, P.skid_x_center + P.skid_half_length)
    assert math.isclose(a.skid_rear_x_m, P.skid_x_center - P.skid_half_length)
    assert a.body_half_m == P.body_box_half
    roll, pitch = contact_angles_deg(a)
    assert 30.0 < roll < 45.0 and 30.0 < pitch < 45.0  # skid depth 0.144 m, body 0.19 m past the skids
    # towards a corner the body sticks out 0.27 m past the skids' corner: it meets the deck from 28 deg
    corner = contact_tilt_deg(a, math.radians(-45.0))
    assert corner == pytest.approx(math.degrees(math.atan2(0.144461, (0.67 - 0.145 - 0.14314) / math.sqrt(2))))
    assert 27.0 < corner < 29.0 < min(roll, pitch)
    tilt = TouchdownTilt(a)
    assert touchdown_tilt_limit_deg(a) == tilt.worst_deg == pytest.approx(
        min(contact_tilt_deg(a, math.radians(k)) for k in range(360)) - a.tilt_margin_deg, abs=0.05)
    assert tilt.limit_deg(1.0, 0.0) == pytest.approx(pitch - a.tilt_margin_deg, abs=0.2)  # forward: nose down
    assert tilt.limit_deg(0.0, -2.0) == pytest.approx(roll - a.tilt_margin_deg, abs=0.2)  # to the left
    assert tilt.limit_deg(1.0, 1.0) == pytest.approx(corner - a.tilt_margin_deg, abs=0.2)  # ahead and right
    assert tilt.limit_deg(0.0, 0.0) == tilt.worst_deg


def test_the_deck_law_leans_less_towards_a_corner_in_the_final_approach():
    from tagland.control.deck_law import _tilt

    tilt = TouchdownTilt(AirframeConfig())
    ahead = _tilt(-9.81 * 0.9, 0.0, math.pi, 40.0, tilt)  # a 42 deg demand, south, facing south: ahead
    assert -ahead[0] == pytest.approx(tilt.limit_deg(1.0, 0.0), abs=1e-9) and abs(ahead[1]) < 1e-9
    pitch, roll = _tilt(9.81 * 0.6, 9.81 * 0.6, 0.0, 40.0, tilt)  # north-east, facing north: towards a corner
    # the law's tilt is atan(|a| / g); as roll and pitch of the attitude it comes out up to 0.6 deg more there
    assert math.degrees(math.acos(math.cos(math.radians(pitch)) * math.cos(math.radians(roll)))) < tilt.limit_deg(
        1.0, 1.0) + 0.7
    assert pitch < 0 and roll > 0  # nose down, right side down
