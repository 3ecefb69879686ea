"""The board's small tag confirms a track of its large one; a lone large tag (a decoy with the board's id) is dropped."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.config.pilot import pilot_config
from tagland.config.vision import BoardConfig
from tagland.control.deck_confirm import BoardConfirm, Seen
from tagland.control.deck_law import DeckLaw
from tagland.control.mission import Facts, Mission, State
from tagland.control.pilot import Pilot
from tagland.control.safety import clean_vehicle
from tagland.types import Detection, VehicleState

from ._pointmass import CX, CY, DECK_UP, F, H, W, World
from .test_deck_pilot import fly

BOARD = BoardConfig()
TAGS = {t.id: t for t in BOARD.tags}
MIN_PX, MISSES = 16.0, 5


def _tag_px(tid: int, deck_ne, heading: float, cam_ne, h: float) -> np.ndarray:
    """4x2 pixels TL, TR, BR, BL of board tag `tid` for a nadir camera of a yaw-0 vehicle (image up = north)."""
    t = TAGS[tid]
    s, (cx, cy) = t.size_m / 2.0, t.center
    c, sn = math.cos(heading), math.sin(heading)
    out = []
    for x, y in ((cx + s, cy - s), (cx + s, cy + s), (cx - s, cy + s), (cx - s, cy - s)):
        n, e = deck_ne[0] + x * c - y * sn, deck_ne[1] + x * sn + y * c
        out.append((CX + F * (e - cam_ne[1]) / h, CY - F * (n - cam_ne[0]) / h))
    return np.array(out)


def _det(tid: int, px: np.ndarray) -> Detection:
    pw = float(np.mean(np.linalg.norm(px - np.roll(px, -1, axis=0), axis=1)))
    return Detection(tid, px, tuple(px.mean(axis=0)), pw, tag_size_m=TAGS[tid].size_m)


def _frame(h: float, ids=(0,), deck_ne=(0.0, 0.0), heading=0.3, cam_ne=(0.0, 0.0)) -> tuple[Detection, ...]:
    return tuple(_det(i, _tag_px(i, deck_ne, heading, cam_ne, h)) for i in ids)


def _confirm() -> BoardConfirm:
    return BoardConfirm(BOARD, MIN_PX, MISSES)


def test_a_lone_large_tag_is_judged_only_where_the_small_one_must_show():
    c = _confirm()
    assert c.judge(_frame(8.0), (W, H)) is Seen.UNKNOWN  # the small tag would be 4 px: nothing to say
    assert c.judge(_frame(1.5), (W, H)) is Seen.MISSED  # 21 px and in view: it must be there
    assert c.judge(_frame(1.5, ids=(0, 1)), (W, H)) is Seen.CONFIRMED
    assert c.judge(_frame(1.5, ids=(1,)), (W, H)) is Seen.CONFIRMED  # the large tag past the frame's edge
    # the small tag beyond the image's top edge: not judged (the board seen from behind its front)
    assert c.judge(_frame(1.5, heading=0.0, deck_ne=(1.5, 0.0)), (W, H)) is Seen.UNKNOWN
    two = _frame(1.5) + _frame(1.5, deck_ne=(0.0, 0.6))
    assert c.judge(two, (W, H)) is Seen.UNKNOWN  # two copies of the large tag: not judged alone


def test_misses_in_a_row_make_a_decoy_and_a_confirmation_clears_them():
    c = _confirm()
    for _ in range(MISSES - 1):
        c.frame(_frame(1.5), (W, H))
    assert not c.decoy and not c.commit_ok()  # the small tag had to be seen and never was
    c.frame(_frame(1.5, ids=(0, 1)), (W, H))
    assert c.confirmed and c.commit_ok() and c.run == 0
    for _ in range(MISSES):
        c.frame(_frame(1.5), (W, H))
    assert c.decoy
    c.new_track()
    assert not c.decoy and c.commit_ok()


@settings(max_examples=200, deadline=None)
@given(h=st.floats(0.4, 20.0), heading=st.floats(-math.pi, math.pi), dn=st.floats(-3.0, 3.0),
       de=st.floats(-3.0, 3.0))
def test_the_small_tags_projected_width_is_the_pinhole_one(h, heading, dn, de):
    """The homography of the large tag's corners puts the small tag where the camera sees it, at any pose."""
    c = _confirm()
    large, small = _tag_px(0, (dn, de), heading, (0.0, 0.0), h), _tag_px(1, (dn, de), heading, (0.0, 0.0), h)
    inside = np.all(small >= 4.0) and np.all(small[:, 0] <= W - 4.0) and np.all(small[:, 1] <= H - 4.0)
    expect = Seen.MISSED if inside and F * TAGS[1].size_m / h >= MIN_PX else Seen.UNKNOWN
    assert c.judge((_det(0, large),), (W, H)) is expect


@settings(max_examples=200, deadline=None)
@given(corners=st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=8, max_size=8),
       size=st.tuples(st.integers(-5, 2000), st.integers(-5, 2000)))
def test_any_corners_give_a_verdict_and_never_raise(corners, size):
    c = _confirm()
    det = Detection(0, np.array(corners).reshape(4, 2), (0.0, 0.0), 10.0, tag_size_m=0.5)
    assert c.frame((det,), size) in set(Seen)
    assert c.run <= 1


def _fly_over(ids):
    """The deck pilot over a still board (or its large tag alone) in the point-mass world, from 8 m."""
    cfg = pilot_config("deck", overrides={"estimator": {"camera_offset_frd_m": (0.0, 0.0, 0.0)}})
    p = Pilot(cfg)
    world = World(radius=0.0, speed=0.0, drag=0.5)
    heights: list[tuple[float, float, State]] = []

    def dets(w: World, t: float):
        c, psi = w.deck(t)
        h = -w.p[2] - DECK_UP
        out = []
        for tid in ids:
            px = _tag_px(tid, c, psi, w.p[:2], h)
            d = _det(tid, px)
            if d.pixel_width >= 8 and np.all(px >= -0.5) and np.all(px[:, 0] <= W - 0.5) and np.all(px[:, 1] <= H - 0.5):
                out.append(d)
        return tuple(out)

    touch = fly(p, world, duration=40.0, detections=dets, seen=lambda t, h: heights.append((t, h, p.status.state)))
    return p, touch, heights


def test_the_pilot_drops_a_lone_large_tag_before_the_commit_height_and_never_commits_on_it():
    p, touch, heights = _fly_over(ids=(0,))
    law = p.law
    assert touch is None, touch  # no touchdown on the decoy
    assert "final" not in [tr.target for tr in p.status.transitions]
    assert law.tracker.filter.vetting.decoys, "the decoy's place is remembered"
    n, e = law.tracker.filter.vetting.decoys[0]
    assert math.hypot(n, e) < 0.5
    lowest = min(h for _, h, _ in heights)
    cfg = p.config
    assert lowest > cfg.descent.final_height_m + cfg.deck.commit_above_m, lowest  # dropped before the commit zone
    assert any(tr.target == "search" for tr in p.status.transitions[1:])  # climbs back and searches
    assert heights[-1][1] > 4.0  # back at the search height, not re-acquiring it
    lost = [tr.reason for tr in p.status.transitions if tr.target == "lost"]
    assert lost and "a decoy" in lost[0] and lost[0].endswith("target dropped"), lost  # the pilot names why


def test_the_same_board_with_its_small_tag_is_landed_on():
    p, touch, _ = _fly_over(ids=(0, 1))
    assert touch is not None and touch[0], (touch, p.status.transitions)
    assert not p.law.tracker.filter.vetting.decoys
    assert p.law.confirm.confirmed


def test_the_drop_of_a_decoy_is_named_in_the_laws_verdicts_and_the_transition_to_lost(monkeypatch):
    said: list[str | None] = []
    real = DeckLaw.verdicts

    def verdicts(self, t, state, veh):
        v = real(self, t, state, veh)
        said.append(v.dropped)
        return v

    monkeypatch.setattr(DeckLaw, "verdicts", verdicts)
    _fly_over(ids=(0,))
    named = [s for s in said if s]
    assert named and "a decoy" in named[0], said[-5:]
    # the mission names it when the target is lost, instead of "target not seen"
    m = Mission(pilot_config("deck"))
    m.state = State.TRACK
    veh = clean_vehicle(VehicleState(armed=True, landed=False, altitude_m=3.0))
    m.decide(Facts(10.0, veh, None, None, dropped=named[0]))
    assert m.transitions[-1].reason == f"{named[0]}: target dropped"
    m.state = State.TRACK
    m.decide(Facts(11.0, veh, None, None))
    assert m.transitions[-1].reason.startswith("target not seen")
