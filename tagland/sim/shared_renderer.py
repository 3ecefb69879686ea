"""The planar renderers of a process: one for each ground pattern, built once and shared by its flights."""

from __future__ import annotations

import functools

GROUND_PATTERNS = 16  # the seed picks one of this many ground textures (built once per process)


def renderer_for_seed(seed: int):
    """The PlanarRenderer of the default camera and board on the seed's ground pattern."""
    return _renderer(seed % GROUND_PATTERNS)


@functools.lru_cache(maxsize=GROUND_PATTERNS)
def _renderer(ground_seed: int):
    """Building its ground texture takes ~0.5 s, so a process running many flights (Monte Carlo) reuses it: one for
    each ground pattern (~13 MB each; with fewer, a batch's consecutive seeds rebuilt one every trial). Rendering
    is stateless."""
    from tagland.sim.render import PlanarRenderer
    from tagland.vision.board import default_board
    from tagland.vision.camera import default_camera

    return PlanarRenderer(default_camera(), default_board(), ground_seed=ground_seed)
