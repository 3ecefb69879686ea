"""Decoy tags (`decoy_tags = N`): tag36h11 tags that are not the board, lying on the ground near the path.

Seeded: each lies 2-6 m to either side of where the rover is at a random time in the first 60 s
(or the flight, if shorter), at a random yaw, 0.15-0.5 m large. With N >= 2 the second one is a
copy of the board's largest tag (same id, same size) off the deck, the hardest case for a board
filter; the others carry ids that are not on the board. Neither the detector's board filter nor
the pilot may be fooled by them.
"""

from __future__ import annotations

import math

import numpy as np

from tagland.sim.render import GroundTag

TAG36H11_IDS = 587


def place_decoys(sc, path, board) -> tuple[GroundTag, ...]:
    if sc.decoy_tags == 0:
        return ()
    rng = np.random.default_rng([sc.seed, 0x4445434F])
    largest = max(board.tags, key=lambda t: t.size_m)
    others = [i for i in range(TAG36H11_IDS) if not board.has(i)]
    out = []
    for k in range(sc.decoy_tags):
        s = path.state(float(rng.uniform(0.0, min(60.0, sc.max_duration))))
        side = float(rng.uniform(2.0, 6.0)) * (1 if rng.random() < 0.5 else -1)
        n = s.north - side * math.sin(s.yaw)  # perpendicular to the rover's heading
        e = s.east + side * math.cos(s.yaw)
        yaw = float(rng.uniform(-math.pi, math.pi))
        if k == 1:
            out.append(GroundTag(largest.tag_id, largest.size_m, n, e, yaw))
        else:
            out.append(GroundTag(int(others[int(rng.integers(len(others)))]), float(rng.uniform(0.15, 0.5)), n, e, yaw))
    return tuple(out)
