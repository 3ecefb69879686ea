"""Deck motion: peaks as configured, seeded, and carried by the physics (the joints follow it)."""

import math

import mujoco
import numpy as np
import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.frames import R_to_euler
from tagland.sim.deck_motion import DeckMotion
from tagland.sim.mjcf import DECK_TOP_M
from tagland.sim.world import SimWorld

_S = np.diag([1.0, -1.0, -1.0])


def test_peaks_are_the_configured_amounts_and_seeded():
    m = DeckMotion(0.4, 6.0, 3.0, 7.0, 100.0, seed=2)
    ts = np.arange(0.0, 100.0, 0.01)
    a = [m.at(t) for t in ts]
    assert max(abs(x.heave) for x in a) == pytest.approx(0.4, rel=0.01)
    assert math.degrees(max(abs(x.roll) for x in a)) == pytest.approx(6.0, rel=0.01)
    assert math.degrees(max(abs(x.pitch) for x in a)) == pytest.approx(3.0, rel=0.01)
    heave = np.array([x.heave for x in a])
    assert np.gradient(heave, ts)[100:-100] == pytest.approx(np.array([x.heave_rate for x in a])[100:-100], abs=1e-3)
    assert DeckMotion(0.4, 6, 3, 7, 100, seed=2).at(33.3) == m.at(33.3)
    assert DeckMotion(0.4, 6, 3, 7, 100, seed=3).at(33.3) != m.at(33.3)
    still = DeckMotion(0, 0, 0, 7, 100).at(5.0)
    assert (still.heave, still.roll, still.pitch) == (0.0, 0.0, 0.0)


def test_the_physics_deck_heaves_and_tilts_as_commanded_with_the_right_signs():
    sc = ScenarioConfig(deck_heave_m=0.3, deck_roll_deg=8.0, deck_pitch_deg=5.0, deck_period_s=4.0, seed=1, max_duration=20)
    w = SimWorld(sc)
    board = w.model.geom("board").id
    worst = 0.0
    for _ in range(40):
        w.step_physics(25)
        tr = w.truth()
        mujoco.mj_kinematics(w.model, w.data)  # poses of the state now (mj_step leaves them one step behind)
        R_nwu = w.data.geom_xmat[board].reshape(3, 3)
        roll, pitch, yaw = R_to_euler(_S @ R_nwu @ _S)  # the board's geom frame in NED / FRD
        top = w.data.geom_xpos[board] * [1, -1, -1] + R_nwu.dot([0, 0, 0.005]) * [1, -1, -1]
        worst = max(worst, abs(roll - tr.deck.roll), abs(pitch - tr.deck.pitch), abs(yaw - tr.rover.yaw),
                    abs(top[2] - tr.deck_down), abs(top[0] - tr.rover.north), abs(top[1] - tr.rover.east))
        assert tr.deck_down == pytest.approx(-DECK_TOP_M - tr.deck.heave)
        R_ned = _S @ R_nwu @ _S  # world NED <- board (x forward, y right, z down)
        if abs(tr.deck.roll) > 0.02:  # rolled right side down: the right edge is lower (larger down)
            assert np.sign((R_ned @ [0, 0.5, 0])[2]) == np.sign(tr.deck.roll)
        if abs(tr.deck.pitch) > 0.02:  # bow up: the front edge is higher (smaller down)
            assert np.sign((R_ned @ [1.5, 0, 0])[2]) == -np.sign(tr.deck.pitch)
    assert worst < 5e-4  # rad / m
    pose = w.deck_pose()
    assert (pose[2], pose[4], pose[5]) == (tr.deck_down, tr.deck.roll, tr.deck.pitch)
