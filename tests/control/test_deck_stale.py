"""Low over the deck with no frame coming: the deck pilot climbs back to the balk height instead of holding.

City tuning trial 13 (world presets, base seed 3000): the frames stopped at 0.5 m, the law held the height at rate 0
on the stale estimate, the vehicle sank at its 27-29 deg lean and the body met the deck. The point mass does not
sink at a lean, so the check here is the law's: the rate it asks once the frames stop below the final height.
"""

from __future__ import annotations

from tagland.config.pilot import pilot_config
from tagland.control.mission import State
from tagland.control.pilot import Pilot

from ._pointmass import World
from .test_deck_pilot import _no_corners, fly


def test_frames_lost_below_the_final_height_climb_to_the_balk_height_without_a_touchdown():
    # no commit ever (the touchdown must be within 1 um of the centre): the descent settles below the final height
    cfg = pilot_config("deck", overrides={"estimator": {"camera_offset_frd_m": (0.0, 0.0, 0.0)},
                                          "deck": {"commit_radius_m": 1e-6}})
    pilot = Pilot(cfg)
    final_h, balk_h = cfg.descent.final_height_m, cfg.deck.balk_height_m
    cut: list[float] = []  # the time the frames stopped
    heights: list[tuple[float, float, State]] = []

    def frames(world, t):
        if cut or -world.p[2] - 0.3 < final_h - 0.05:
            cut.append(t)
            return ()
        return _no_corners(world, t)

    touch = fly(pilot, World(speed=1.0, drag=0.5), duration=40.0, detections=frames,
                seen=lambda t, h: heights.append((t, h, pilot.status.state)))
    assert cut, "the descent never came below the final height"
    t0 = cut[0]
    # until the search takes over (it climbs to its own altitude): TRACK, the go-around, LOST
    after = [(t, h, s) for t, h, s in heights if t >= t0 and t <= t0 + 4.0 and s is not State.SEARCH]
    assert touch is None or touch[2] > t0 + 4.0, touch
    assert all(s is not State.FINAL for _, _, s in after)
    assert max(h for _, h, _ in after) > 0.5 * (final_h + balk_h), after[-1]  # climbed, not held (0.86 m held)
