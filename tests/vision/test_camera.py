import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.errors import UserError
from tagland.vision.calibration import load_calibration
from tagland.vision.camera import CameraModel, default_camera


def test_default_camera_matches_the_lead_geometry():
    c = default_camera()
    assert (c.width, c.height) == (640, 480)
    assert c.fx == pytest.approx(320 / math.tan(1.0)) and c.fx == pytest.approx(205.46, abs=0.01)
    assert c.fy == c.fx and (c.cx, c.cy) == (319.5, 239.5)
    assert not c.has_distortion and c.hfov_rad == pytest.approx(2.0)


def test_project_signs_and_centre():
    c = default_camera()
    px = c.project(np.array([[0, 0, 5.0], [1, 0, 5.0], [0, 1, 5.0], [0, 0, -1.0]]))
    assert px[0] == pytest.approx([319.5, 239.5])
    assert px[1, 0] > 319.5 and px[2, 1] > 239.5  # x right, y down
    assert np.all(np.isnan(px[3]))  # behind the camera


@settings(max_examples=50, deadline=None)
@given(st.floats(-300, 900), st.floats(-200, 700), st.sampled_from([0.0, 0.05]))
def test_unproject_inverts_project(u, v, k1):
    c = CameraModel(640, 480, default_camera().K, [k1, 0, 0, 0, 0] if k1 else [])
    ray = c.unproject(np.array([[u, v]]))
    assert np.linalg.norm(ray) == pytest.approx(1.0)
    if k1 == 0.0:
        assert c.project(ray * 3.0)[0] == pytest.approx([u, v], abs=1e-6)
    elif 0 <= u < 640 and 0 <= v < 480:  # distortion models are only meant inside the image
        assert c.project(ray * 3.0)[0] == pytest.approx([u, v], abs=0.05)


def _write_opencv(path, K=None, dist=None, w=640, h=480):
    import cv2

    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", w)
    fs.write("image_height", h)
    if K is not None:
        fs.write("camera_matrix", K)
    if dist is not None:
        fs.write("distortion_coefficients", dist)
    fs.release()


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_load_opencv_calibration(tmp_path, suffix):
    K = np.array([[500.0, 0, 320], [0, 510.0, 240], [0, 0, 1]])
    d = np.array([[0.1], [-0.2], [0.001], [0.002], [0.05]])
    p = tmp_path / f"calib{suffix}"
    _write_opencv(p, K, d)
    c = load_calibration(p)
    assert np.allclose(c.K, K) and np.allclose(c.dist, d.ravel()) and (c.width, c.height) == (640, 480)


def test_load_ros_camera_info(tmp_path):
    p = tmp_path / "head_camera.yaml"
    p.write_text(
        "image_width: 1280\nimage_height: 720\ncamera_name: head_camera\n"
        "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [900.5, 0, 640.1, 0, 901.2, 360.3, 0, 0, 1]\n"
        "distortion_model: plumb_bob\n"
        "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.3, 0.1, 0.0, 0.0, 0.0]\n"
    )
    c = load_calibration(p)
    assert c.fx == 900.5 and c.cy == 360.3 and c.dist[0] == -0.3 and (c.width, c.height) == (1280, 720)


def test_calibration_without_camera_matrix_is_one_line_error(tmp_path):
    p = tmp_path / "nok.yaml"
    _write_opencv(p, None, np.zeros((5, 1)))
    with pytest.raises(UserError, match=r"nok\.yaml: no camera_matrix"):
        load_calibration(p)


@pytest.mark.parametrize(
    "text, problem",
    [
        ("::: [ not yaml", "not an OpenCV"),
        ("image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 2]\n", "9 values"),
        ("image_width: 640\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n",
         "no image_height"),
    ],
)
def test_bad_calibration_files(tmp_path, text, problem):
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    with pytest.raises(UserError, match=problem) as e:
        load_calibration(p)
    assert "bad.yaml" in str(e.value) and "\n" not in str(e.value)


def test_missing_calibration_file(tmp_path):
    with pytest.raises(UserError, match="no such file"):
        load_calibration(tmp_path / "missing.yaml")
    with pytest.raises(UserError, match="directory"):
        load_calibration(tmp_path)


def test_scaled_camera_keeps_the_field_of_view():
    c = default_camera().scaled(1280, 960)
    assert c.fx == pytest.approx(2 * default_camera().fx) and (c.cx, c.cy) == (639.5, 479.5)
    assert c.hfov_rad == pytest.approx(2.0)



def test_a_calibration_that_spins_opencvs_yaml_parser_is_refused_in_finite_time(tmp_path):
    """cv2.FileStorage never returned on this text (hypothesis drew it); the loader must refuse it in one line.
    Run in a child process with a time limit, so that a regression fails instead of hanging the suite."""
    import subprocess
    import sys

    p = tmp_path / "spin.yaml"
    p.write_bytes(b'  cols: 3\n""---\ndistortion_coefficients: !!opencv-matrix\n')
    code = ("import sys\nfrom tagland.errors import UserError\nfrom tagland.vision.calibration import load_calibration\n"
            f"try:\n    load_calibration({str(p)!r})\nexcept UserError as e:\n    print(e)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == f"{p}: not an OpenCV YAML/JSON or ROS camera_info file", r


def test_opencvs_own_yaml_headers_and_matrix_tags_still_load(tmp_path):
    """OpenCV 4 writes `%YAML 1.2`, OpenCV 3's calibration tools `%YAML:1.0` (not a YAML directive)."""
    p = tmp_path / "calib.yaml"
    _write_opencv(p, np.array([[500.0, 0, 320], [0, 510.0, 240], [0, 0, 1]]), np.zeros((5, 1)))
    text = p.read_text()
    assert text.startswith("%YAML 1.2") and "!!opencv-matrix" in text
    assert load_calibration(p).fx == 500.0
    p.write_text(text.replace("%YAML 1.2", "%YAML:1.0", 1))
    assert load_calibration(p).fx == 500.0
