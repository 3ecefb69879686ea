"""Bad input to `tagland fly` exits 2 with one line, before anything is armed."""

from __future__ import annotations

import socket

import pytest

from tagland.cli.main import main
from tests.companion.fake_vehicle import ServedFake, free_udp_port


def _run(capsys, argv):
    rc = main(["fly", *argv])
    err = capsys.readouterr().err.strip().splitlines()
    return rc, err


def _free_tcp_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("url", ["foo", "udp:/x", "udpin://127.0.0.1:99999", "udpout://:14540", "http://1.2.3.4:5"])
def test_unparseable_url(capsys, video, url):
    rc, err = _run(capsys, ["--connect", url, "--camera", video])
    assert rc == 2 and len(err) == 1 and err[0].startswith("tagland: error: --connect")


def test_nothing_answering_within_the_timeout(capsys, video):
    rc, err = _run(capsys, ["--connect", f"udpin://127.0.0.1:{free_udp_port()}", "--camera", video,
                            "--connect-timeout", "1"])
    assert rc == 2 and len(err) == 1 and "no autopilot answered within 1 s" in err[0]


def test_port_already_taken(capsys, video):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        rc, err = _run(capsys, ["--connect", f"udpin://127.0.0.1:{s.getsockname()[1]}", "--camera", video,
                                "--connect-timeout", "1"])
    assert rc == 2 and len(err) == 1 and "--connect" in err[0]


def _bad_cameras(tmp_path):
    text = tmp_path / "notes.mp4"
    text.write_text("this is not a video\n")
    return {
        "missing": (str(tmp_path / "nope.mp4"), "no such"),
        "directory": (str(tmp_path), "directory"),
        "text file": (str(text), "cannot open"),
        "dead url": (f"http://127.0.0.1:{_free_tcp_port()}/camera.mjpg", "nothing serving it for 3 s"),
        "bad scheme": ("ftp://127.0.0.1/x", "unsupported URL scheme"),
    }


@pytest.mark.parametrize("case", ["missing", "directory", "text file", "dead url", "bad scheme"])
def test_camera_that_does_not_open_arms_nothing(capsys, tmp_path, case):
    spec, words = _bad_cameras(tmp_path)[case]
    port = free_udp_port()
    with ServedFake(port) as vehicle:  # a vehicle is there and would answer
        rc, err = _run(capsys, ["--connect", f"udpin://127.0.0.1:{port}", "--camera", spec, "--camera-timeout", "3"])
        assert vehicle.ap.calls == [] and not vehicle.ap.armed
    assert rc == 2 and len(err) == 1 and err[0].startswith("tagland: error: --camera") and words in err[0]


def test_out_dir_not_empty(capsys, tmp_path, video):
    (tmp_path / "x").write_text("keep me")
    rc, err = _run(capsys, ["--connect", f"udpin://127.0.0.1:{free_udp_port()}", "--camera", video,
                            "--out", str(tmp_path)])
    assert rc == 2 and len(err) == 1 and "--out" in err[0]
    assert [p.name for p in tmp_path.iterdir()] == ["x"]


def test_bad_flag_values(capsys, video):
    rc, err = _run(capsys, ["--connect", "udpin://127.0.0.1:14540", "--camera", video, "--on-interrupt", "dance"])
    assert rc == 2 and len(err) == 1 and "on_interrupt" in err[0]


@pytest.mark.parametrize("camera, words", [
    ("dead url", "nothing serving it"),
    ("57", "cannot open as a camera device"),  # no such device: OpenCV's backends log their own line
])
def test_a_camera_that_will_not_open_is_one_line_on_the_real_stderr(camera, words):
    import subprocess
    import sys

    spec = f"http://127.0.0.1:{_free_tcp_port()}/camera.mjpg" if camera == "dead url" else camera
    r = subprocess.run([sys.executable, "-m", "tagland.cli.main", "fly", "--connect", "udpin://127.0.0.1:14540",
                        "--camera", spec, "--camera-timeout", "1"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [r.stderr.strip()] and words in r.stderr, r.stderr


def test_connect_url_spellings():
    from tagland.companion.mavsdk_link import check_connect_url

    assert check_connect_url("udp://:14540") == "udpin://0.0.0.0:14540"  # MAVSDK's deprecated listening form
    assert check_connect_url("udpin://127.0.0.1:14540") == "udpin://127.0.0.1:14540"
    assert check_connect_url("tcp://10.0.0.2:5760") == "tcpout://10.0.0.2:5760"
    assert check_connect_url("serial:///dev/ttyACM0:57600") == "serial:///dev/ttyACM0:57600"
