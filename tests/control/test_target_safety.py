"""Which tag is tracked, where the pilot aims, and the input/output gates."""

import math

import numpy as np
import pytest

from tagland.config.pilot import PRESETS, pilot_config
from tagland.control import safety
from tagland.control.pilot import Pilot
from tagland.control.target import height_of, select, target_of
from tagland.types import AttitudeSetpoint, Detection, TagPose, TakeoffSetpoint

from ._obs import CX, CY, F, blind, obs, tag

PAPER, TAGLAND = PRESETS["paper"], PRESETS["tagland"]


def test_the_large_tag_is_tracked_while_seen_then_the_small_one():
    big, small = tag(2.0, x=300, size_m=0.5), tag(2.0, x=350, size_m=0.15)
    assert select([small, big]).tag_id == 0
    assert select([small]).tag_id == 1
    # sizes unknown: the widest in pixels
    a, b = tag(2.0, size_m=0.15, known_size=False), tag(2.0, size_m=0.5, known_size=False)
    assert select([a, b]) is b


def test_aim_point_board_centre_with_fallbacks():
    det = tag(3.0, x=100.0, y=100.0)
    o = obs(0.0, det, board=(400.0, 300.0))
    assert target_of(o, [det], TAGLAND, (640, 480)).aim_px == (400.0, 300.0)
    assert target_of(o, [det], PAPER, (640, 480)).aim_px == (100.0, 100.0)  # the paper aims at the tag
    o = obs(0.0, det, board=(math.nan, 3.0))
    assert target_of(o, [det], TAGLAND, (640, 480)).aim_source == "tag 0"
    o = obs(0.0, det, board=(-900.0, 240.0))  # board centre off the frame, to the left
    tgt = target_of(o, [det], TAGLAND, (640, 480))
    assert tgt.aim_px == (-0.5, 240.0) and tgt.aim_source == "board"


def test_off_frame_board_centre_pulls_with_the_edge_cell():
    p = Pilot(TAGLAND)
    p.step(blind(0.0), 0.0)
    sp = p.step(obs(1.0, tag(3.0, x=20.0, y=CY), board=(-200.0, CY)), 1.0)
    assert p.status.cell == (0, 5) and math.degrees(sp.roll) == pytest.approx(-30.0)


def test_height_from_size_or_pose():
    det = tag(2.5, size_m=0.15)
    h, mpp = height_of(det, obs(0.0, det), TAGLAND)
    assert h == pytest.approx(2.5) and mpp == pytest.approx(2.5 / F)
    posed = Detection(0, det.corners, det.center, det.pixel_width, tag_size_m=0.15,
                      pose=TagPose(np.eye(3), np.array([0.1, 0.0, 2.4])))
    cfg = pilot_config("tagland", None, {"descent": {"range_source": "auto"}})
    assert height_of(posed, obs(0.0, posed), cfg)[0] == pytest.approx(2.4)
    assert height_of(det, obs(0.0, det), cfg)[0] == pytest.approx(2.5)  # no pose: size
    cfg = pilot_config("tagland", None, {"descent": {"range_source": "pose"}})
    assert height_of(det, obs(0.0, det), cfg) == (None, None)


@pytest.mark.parametrize("center, pw, ok", [
    ((CX, CY), 20.0, True), ((-0.5, -0.5), 20.0, True), ((639.5, 479.5), 20.0, True),
    ((640.0, 10.0), 20.0, False), ((math.nan, 10.0), 20.0, False), ((10.0, 10.0), 0.0, False),
    ((10.0, 10.0), math.inf, False), ((10.0, 10.0), -3.0, False),
])
def test_usable_detection(center, pw, ok):
    d = Detection(0, np.zeros((4, 2)), center, pw, tag_size_m=0.5)
    assert safety.usable_detection(d, (640, 480), PAPER) is ok


def test_accepted_ids_only():
    cfg = pilot_config("paper", None, {"safety": {"accept_tag_ids": [0, 1]}})
    assert not safety.usable_detection(tag(3.0, tag_id=7), (640, 480), cfg)
    assert safety.usable_detection(tag(3.0, tag_id=1, size_m=0.15), (640, 480), cfg)


def test_bound_makes_anything_finite_and_limited():
    cfg = PAPER
    sp = safety.bound(AttitudeSetpoint(math.nan, 5.0, 7.0, math.inf), cfg)
    assert sp.roll == 0.0 and sp.pitch == pytest.approx(math.radians(30)) and sp.thrust == cfg.thrust.hover_thrust
    assert -math.pi <= sp.yaw <= math.pi and sp.yaw == pytest.approx(7.0 - 2 * math.pi)
    sp = safety.bound(AttitudeSetpoint(-1.0, 0.0, math.nan, 3.0), cfg)
    assert sp.roll == pytest.approx(-math.radians(30)) and sp.yaw == 0.0 and sp.thrust == cfg.thrust.max_thrust
    assert safety.bound(TakeoffSetpoint(math.nan), cfg) == TakeoffSetpoint(8.0)


def test_time_never_runs_backwards_inside_the_pilot():
    p = Pilot(PAPER)
    p.step(blind(0.0), 0.0)
    p.step(obs(5.0, tag(5.0)), 5.0)
    p.step(blind(1.0), 1.0)  # the caller's clock jumps back: treated as no time passing
    p.step(blind(math.nan), math.nan)
    assert p.status.state == "track" and all(tr.t <= 5.0 for tr in p.status.transitions)
