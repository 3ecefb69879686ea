"""`tagland calibrate` on views rendered with a known, distorted camera; its YAML; its bad inputs."""

import cv2
import numpy as np
import pytest

from tagland.cli.main import main
from tagland.vision.calibrate import Pattern, ViewPicker, calibrate, find_pattern
from tagland.vision.calibration import load_calibration
from tests.vision.pattern_views import poses, render_view, true_camera

CHESS = Pattern("chessboard", 10, 7, 0.03)
CHESS_ARGS = ["--pattern", "chessboard", "--cols", "10", "--rows", "7", "--square", "0.03"]


def _views(pattern: Pattern, n: int, seed: int):
    cam = true_camera()
    rng = np.random.default_rng(seed)
    return [render_view(cam, pattern, R, t, rng) for R, t in poses(cam, pattern, n, seed)]


@pytest.fixture(scope="module")
def chess_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("chess")
    for i, img in enumerate(_views(CHESS, 12, seed=1)):
        cv2.imwrite(str(d / f"view{i:02d}.png"), img)
    return d


def _run(capsys, args):
    code = main(args)
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _assert_recovers(pattern: Pattern, images, true):
    picker = ViewPicker(pattern)
    for i, img in enumerate(images):
        picker.add(img, f"v{i}")
    result = calibrate(picker.views, picker.size)
    got = result.camera
    for name in ("fx", "fy", "cx", "cy"):
        assert abs(getattr(got, name) - getattr(true, name)) <= 0.01 * getattr(true, name), name
    # the distortion agrees with the truth within its own 3-sigma uncertainty
    err = np.abs(got.dist - true.dist)
    assert np.all(err <= 3.0 * result.std_dist), (got.dist, true.dist, result.std_dist)
    assert result.rms_px < 0.5
    return result


def test_chessboard_views_give_back_the_true_camera(chess_dir):
    images = [cv2.imread(str(p), cv2.IMREAD_GRAYSCALE) for p in sorted(chess_dir.glob("*.png"))]
    result = _assert_recovers(CHESS, images, true_camera())
    assert result.coverage >= 0.75


def test_cli_writes_yaml_that_calibration_flags_read(chess_dir, tmp_path, capsys):
    out = tmp_path / "camera.yaml"
    code, stdout, err = _run(capsys, ["calibrate", *map(str, sorted(chess_dir.glob("*.png"))), *CHESS_ARGS,
                                      "--out", str(out)])
    assert code == 0, err
    assert "RMS reprojection error" in stdout and "per-view RMS" in stdout and f"wrote {out}" in stdout
    cam = load_calibration(out)
    true = true_camera()
    assert (cam.width, cam.height) == (640, 480)
    assert np.allclose(cam.K, true.K, rtol=0.01, atol=0.01 * true.fx)
    assert cam.dist.shape == (5,)
    # the same file through a real --calibration flag
    code, _, err = _run(capsys, ["detect", "--calibration", str(out), str(next(chess_dir.glob("*.png")))])
    assert code == 0, err


def test_the_same_view_twice_is_kept_once(chess_dir, tmp_path, capsys):
    files = sorted(chess_dir.glob("*.png"))
    code, stdout, _ = _run(capsys, ["calibrate", *map(str, files), str(files[0]), *CHESS_ARGS,
                                    "--out", str(tmp_path / "c.yaml")])
    assert code == 0
    assert f"{len(files) + 1} frame(s) 640x480: 0 without the pattern, 1 near-duplicate(s), {len(files)} view(s) kept" \
        in stdout


def test_partial_coverage_is_warned_about(chess_dir):
    images = [cv2.imread(str(p), cv2.IMREAD_GRAYSCALE) for p in sorted(chess_dir.glob("*.png"))]
    picker = ViewPicker(CHESS)
    for i, img in enumerate(images):
        picker.add(img, f"v{i}")
    left = [v for v in picker.views if v.image_points[:, 0].max() < 400]
    assert len(left) >= 3
    result = calibrate(left, picker.size, min_views=3)
    assert result.coverage < 0.75 and any(u.endswith("-right") for u in result.uncovered)


def _one_error_line(code, err):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tagland: error: "), err
    return lines[0]


def test_no_pattern_is_one_line_and_no_file(tmp_path, capsys):
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((480, 640), 128, np.uint8))
    out = tmp_path / "c.yaml"
    line = _one_error_line(*_run(capsys, ["calibrate", str(blank), *CHESS_ARGS, "--out", str(out)])[::2])
    assert "found in none" in line and not out.exists()


def test_too_few_views_is_one_line_and_no_file(chess_dir, tmp_path, capsys):
    out = tmp_path / "c.yaml"
    files = sorted(chess_dir.glob("*.png"))[:3]
    line = _one_error_line(*_run(capsys, ["calibrate", *map(str, files), *CHESS_ARGS, "--out", str(out)])[::2])
    assert "only 3 usable view(s)" in line and not out.exists()
    assert list(tmp_path.iterdir()) == []  # no temporary file left either


@pytest.mark.parametrize("extra, expect", [
    (["--pattern", "charuco", "--cols", "5", "--rows", "4", "--square", "0.04"], "needs --marker"),
    (["--pattern", "charuco", "--cols", "5", "--rows", "4", "--square", "0.04", "--marker", "0.05"], "smaller"),
    (["--pattern", "circles", "--cols", "5", "--rows", "4", "--square", "0.04"], "chessboard or charuco"),
    (["--pattern", "chessboard", "--cols", "2", "--rows", "4", "--square", "0.04"], "at least 3 x 3"),
    (["--pattern", "chessboard", "--cols", "5", "--rows", "4", "--square", "0"], "must be > 0"),
])
def test_bad_pattern_flags(extra, expect, chess_dir, capsys):
    files = sorted(chess_dir.glob("*.png"))[:1]
    assert expect in _one_error_line(*_run(capsys, ["calibrate", *map(str, files), *extra])[::2])


def test_existing_out_is_not_overwritten(chess_dir, tmp_path, capsys):
    out = tmp_path / "camera.yaml"
    out.write_text("mine")
    files = sorted(chess_dir.glob("*.png"))
    line = _one_error_line(*_run(capsys, ["calibrate", *map(str, files), *CHESS_ARGS, "--out", str(out)])[::2])
    assert "exists" in line and out.read_text() == "mine"


def test_not_an_image_is_one_line(tmp_path, capsys):
    bad = tmp_path / "notes.png"
    bad.write_text("not an image")
    line = _one_error_line(*_run(capsys, ["calibrate", str(bad), *CHESS_ARGS, "--out", str(tmp_path / "c.yaml")])[::2])
    assert "notes.png" in line


@pytest.mark.slow
def test_charuco_views_give_back_the_true_camera():
    pattern = Pattern("charuco", 8, 6, 0.035, 0.026)
    _assert_recovers(pattern, _views(pattern, 12, seed=2), true_camera())


@pytest.mark.slow
def test_video_input(tmp_path, capsys):
    """A video of the moving board: consecutive frames are near-duplicates and are skipped."""
    frames = _views(CHESS, 9, seed=4)
    video = tmp_path / "board.avi"
    w = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10, (640, 480), isColor=False)
    for f in frames:
        for _ in range(3):  # each pose held for 3 frames
            w.write(f)
    w.release()
    code, stdout, err = _run(capsys, ["calibrate", str(video), *CHESS_ARGS, "--out", str(tmp_path / "c.yaml")])
    assert code == 0, err
    seen = sum(find_pattern(f, CHESS) is not None for f in frames)  # a steep, small view may not be
    assert seen >= 7
    assert f"27 frame(s) 640x480: {3 * (9 - seen)} without the pattern, {2 * seen} near-duplicate(s), " \
        f"{seen} view(s) kept" in stdout
