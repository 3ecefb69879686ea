"""What the simulator keeps between flights to start fast: the ground textures on disk, one
AprilTag detector per setting. Neither may change a single pixel or detection."""

import numpy as np
import pytest

from tagland.sim import render
from tagland.sim.render import cached_ground_texture, ground_texture


def test_cached_ground_texture_is_the_texture_and_is_read_back(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    fresh = ground_texture(5, 64)
    assert np.array_equal(cached_ground_texture(5, 64), fresh)
    files = list((tmp_path / "tagland").iterdir())
    assert len(files) == 1 and files[0].suffix == ".npy"  # no temporary file left behind
    monkeypatch.setattr(render, "ground_texture", lambda *a: pytest.fail("rebuilt instead of read"))
    assert np.array_equal(cached_ground_texture(5, 64), fresh)


def test_a_damaged_cache_file_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    cached_ground_texture(6, 64)
    (f,) = (tmp_path / "tagland").iterdir()
    f.write_bytes(b"not an array")
    assert np.array_equal(cached_ground_texture(6, 64), ground_texture(6, 64))
    assert np.array_equal(np.load(f), ground_texture(6, 64))


def test_an_unwritable_cache_still_gives_the_texture(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))  # a file where the directory should be
    assert np.array_equal(cached_ground_texture(7, 64), ground_texture(7, 64))


def test_shared_detector_finds_what_a_dedicated_one_finds_at_each_decimation(renderer, board):
    from pyapriltags import Detector

    from tagland.sim.render import nadir_rotation
    from tagland.vision.detector import TagDetector

    img = renderer.render([0.3, -0.2, -4.5], nadir_rotation(0.2), (0.0, 0.0, -0.4, 0.5))
    for dec in (2.0, 1.0, 3.0, 1.0):  # alternating: each call sets its own decimation
        ours = TagDetector(board, decimate=dec).detect_raw(img)
        theirs = Detector(families="tag36h11", quad_decimate=dec, quad_sigma=0.0, refine_edges=1,
                          decode_sharpening=0.25).detect(img)
        assert ours and sorted(d.tag_id for d in ours) == sorted(r.tag_id for r in theirs)
        for d in ours:
            r = next(r for r in theirs if r.tag_id == d.tag_id)
            assert np.allclose(np.sort(d.corners.ravel()), np.sort(np.asarray(r.corners).ravel() - 0.5))


def _built_levels(board):
    from tagland.vision.tag_images import board_texture

    top = board_texture(board, render.BOARD_TOP_PX_PER_M)
    return render._mips(top, render.BOARD_TOP_PX_PER_M, render.BOARD_MAX_LEVEL_PX_PER_M, render.BOARD_MIN_LEVEL_PX_PER_M)


def _same_levels(a, b) -> bool:
    return len(a) == len(b) and all(p == q and x.shape == y.shape and x.tobytes() == y.tobytes()
                                    for (p, x), (q, y) in zip(a, b))


def test_the_board_levels_are_kept_on_disk_and_read_back_to_the_byte(tmp_path, monkeypatch, board):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    render._board_levels.cache_clear()
    try:
        built = render._board_levels(board)
        assert _same_levels(built, _built_levels(board))
        (f,) = (tmp_path / "tagland").iterdir()  # one file, no temporary one left behind
        render._board_levels.cache_clear()
        monkeypatch.setattr(render, "board_texture", lambda *a: pytest.fail("rebuilt instead of read"))
        assert _same_levels(render._board_levels(board), built)
    finally:
        render._board_levels.cache_clear()


def test_damaged_board_levels_are_rebuilt_and_another_board_has_its_own(tmp_path, monkeypatch, board):
    import dataclasses

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    render._board_levels.cache_clear()
    try:
        render._board_levels(board)
        (f,) = (tmp_path / "tagland").iterdir()
        f.write_bytes(f.read_bytes()[:1000])  # cut short
        render._board_levels.cache_clear()
        assert _same_levels(render._board_levels(board), _built_levels(board))
        wider = dataclasses.replace(board, width_m=board.width_m + 0.5)
        assert _same_levels(render._board_levels(wider), _built_levels(wider))
        assert len(list((tmp_path / "tagland").iterdir())) == 2
    finally:
        render._board_levels.cache_clear()
