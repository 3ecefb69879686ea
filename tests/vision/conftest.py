"""Shared vision test fixtures: the default camera, board and one renderer (textures are cached)."""

import numpy as np
import pytest

from tagland.sim.render import PlanarRenderer, nadir_rotation
from tagland.vision.board import default_board
from tagland.vision.camera import default_camera


@pytest.fixture(scope="session")
def camera():
    return default_camera()


@pytest.fixture(scope="session")
def board():
    return default_board()


@pytest.fixture(scope="session")
def renderer(camera, board):
    return PlanarRenderer(camera, board, ground_seed=3)


@pytest.fixture(scope="session")
def nadir(renderer):
    """nadir(height, ...) -> frame; see `nadir_frame`."""
    return lambda height, **kw: nadir_frame(renderer, height, **kw)


def nadir_frame(renderer, height, north=0.0, east=0.0, deck_yaw=0.0, cam_yaw=0.0, deck_down=-0.5, **kw):
    """A nadir frame from `height` m above the deck top, camera at (north, east) relative to the deck."""
    cam = np.array([north, east, deck_down - height])
    return renderer.render(cam, nadir_rotation(cam_yaw), (0.0, 0.0, deck_down, deck_yaw), **kw)
