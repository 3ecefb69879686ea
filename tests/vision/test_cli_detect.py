"""`tagland detect` through the real CLI: the reference photos, videos, and every bad input."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from tagland.cli.main import main

PHOTOS = Path(__file__).resolve().parents[2] / ".." / "shared" / "fixtures" / "apriltag_photos"


def _reference(txt: Path):
    """Reference detections (AprilTag's own corner order and pixel convention) -> ours."""
    out = []
    for line in txt.read_text().splitlines():
        nums = [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", line)]
        if len(nums) == 9:
            c = np.array(nums[1:]).reshape(4, 2)
            out.append((int(nums[0]), c[[3, 2, 1, 0]] - 0.5))  # BL,BR,TR,TL -> TL,TR,BR,BL; -0.5 px
    return out


def _run(capsys, args):
    code = main(args)
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def test_reference_photos_match_the_reference_library(capsys):
    photos = sorted(PHOTOS.glob("*.jpg"))
    assert len(photos) == 3
    code, out, err = _run(capsys, ["detect", "--json", "--decimate", "1", "--no-refine-edges", "--decode-sharpening",
                                  "0.25", *map(str, photos)])  # the reference test's settings
    assert code == 0 and err == ""
    frames = {Path(o["source"]).name: o for o in map(json.loads, out.splitlines())}
    total = matched = extra = 0
    for photo in photos:
        frame = frames[photo.name]
        assert (frame["frame"], frame["width"], frame["height"]) == (0, 799, 533)
        ref = _reference(photo.with_suffix(".txt"))
        got = [(d["id"], np.array(d["corners"])) for d in frame["detections"]]
        used = set()
        for rid, rc in ref:
            total += 1
            for k, (gid, gc) in enumerate(got):
                if k not in used and gid == rid and np.max(np.abs(gc - rc)) <= 1.0:
                    used.add(k)
                    matched += 1
                    break
        extra += len(got) - len(used)
        for d in frame["detections"]:
            assert d["pixel_width"] > 0 and len(d["cell"]) == 2 and all(0 <= v < 11 for v in d["cell"])
    assert total == 47
    print(f"reference photos: {matched} of {total} matched, {extra} extra")
    assert matched >= 46 and extra == 0, (matched, extra)


def _rendered_video(path: Path, renderer, n=3):
    import cv2

    from tagland.sim.render import nadir_rotation

    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10, (640, 480))
    for k in range(n):
        g = renderer.render([0.1 * k, 0.0, -3.5], nadir_rotation(0.0), (0.0, 0.0, -0.5, 0.0))
        w.write(cv2.cvtColor(g, cv2.COLOR_GRAY2BGR))
    w.release()


def test_video_frames_and_board_filter(capsys, tmp_path, renderer):
    vid = tmp_path / "clip.avi"
    _rendered_video(vid, renderer)
    board = tmp_path / "only1.toml"
    board.write_text("[[tags]]\nid = 1\nsize_m = 0.15\ncenter = [0.45, 0.0]\n")
    code, out, _ = _run(capsys, ["detect", "--json", "--decimate", "1", str(vid)])
    lines = [json.loads(s) for s in out.splitlines()]
    assert code == 0 and [o["frame"] for o in lines] == [0, 1, 2]
    assert all(sorted(d["id"] for d in o["detections"]) == [0, 1] for o in lines)
    code, out, _ = _run(capsys, ["detect", "--json", "--decimate", "1", "--board", str(board), str(vid)])
    assert code == 0 and all([d["id"] for d in json.loads(s)["detections"]] == [1] for s in out.splitlines())


def test_bad_inputs_one_line_each_others_still_processed(capsys, tmp_path):
    good = PHOTOS / "34139872896_defdb2f8d9_c.jpg"
    truncated = tmp_path / "truncated.jpg"
    truncated.write_bytes(good.read_bytes()[: len(good.read_bytes()) // 2])
    text_png = tmp_path / "notes.png"
    text_png.write_text("this is not a picture\n")
    folder = tmp_path / "a_directory"
    folder.mkdir()
    bad_video = tmp_path / "broken.mp4"
    bad_video.write_bytes(b"\x00\x00\x00\x18ftypmp42" + b"garbage" * 50)
    missing = tmp_path / "missing.jpg"
    out_dir = tmp_path / "annotated"
    bads = [truncated, text_png, folder, bad_video, missing]
    code, out, err = _run(capsys, ["detect", "--json", "--decimate", "1", "--annotate", str(out_dir), str(truncated), str(text_png),
                                   str(good), str(folder), str(bad_video), str(missing)])
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == len(bads)
    for bad, line in zip(bads, lines):
        assert line.startswith(f"tagland: error: {bad}: "), line
    assert "truncated" in lines[0] and "not an image" in lines[1] and "directory" in lines[2]
    assert "will not open" in lines[3] and "no such file" in lines[4]
    (frame,) = [json.loads(s) for s in out.splitlines()]
    assert frame["source"] == str(good) and len(frame["detections"]) == 10
    assert sorted(p.name for p in out_dir.iterdir()) == ["34139872896_defdb2f8d9_c.png"]  # nothing for bad ones


def test_bad_calibration_and_board_files_exit_2_one_line(capsys, tmp_path):
    good = str(PHOTOS / "34139872896_defdb2f8d9_c.jpg")
    calib = tmp_path / "calib.yaml"
    calib.write_text("%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n")
    board = tmp_path / "board.toml"
    board.write_text('family = "tag16h5"\n')
    for args, where, problem in [(["--calibration", str(calib)], calib, "no camera_matrix"),
                                 (["--board", str(board)], board, "unknown tag family")]:
        code, out, err = _run(capsys, ["detect", *args, good])
        assert code == 2 and out == ""
        assert err.count("\n") == 1 and err.startswith(f"tagland: error: {where}: ") and problem in err


def test_console_script_exit_status_and_no_library_noise(tmp_path):
    """A real process: OpenCV's/FFmpeg's own warnings must not add lines to the one-line errors."""
    text_png = tmp_path / "t.png"
    text_png.write_text("hello")
    bad_video = tmp_path / "v.mp4"
    bad_video.write_bytes(b"garbage")
    r = subprocess.run([sys.executable, "-m", "tagland.cli.main", "detect", str(text_png), str(bad_video), "/dev/video99"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.splitlines() == [f"tagland: error: {text_png}: not an image (the content is not PNG or any image format)",
                                     f"tagland: error: {bad_video}: video will not open",
                                     "tagland: error: /dev/video99: camera will not open"]


def test_annotate_writes_overlay(capsys, tmp_path):
    src = tmp_path / "photo.jpg"
    shutil.copy(PHOTOS / "34139872896_defdb2f8d9_c.jpg", src)
    code, out, _ = _run(capsys, ["detect", "--annotate", str(tmp_path / "ann"), str(src)])
    import cv2

    img = cv2.imread(str(tmp_path / "ann" / "photo.png"))
    assert code == 0 and img.shape == (533, 799, 3) and "id 0" in out
