"""`tagland sim --mavlink` bad input: one line, exit 2, nothing written."""

from __future__ import annotations

import socket

import pytest

from tagland.cli.main import main


def _run(capsys, argv):
    rc = main(["sim", *argv])
    return rc, capsys.readouterr().err.strip().splitlines()


@pytest.mark.parametrize("argv, words", [
    (["--mavlink", "udp:14540"], "--mavlink"),
    (["--mavlink", "udpout://:14540"], "needs a host"),
    (["--mavlink", "udp://127.0.0.1:14540", "--gcs", "qgc"], "--gcs"),
    (["--mavlink", "udp://127.0.0.1:14540", "--camera-url", "rtsp://127.0.0.1:8554/x"], "--camera-url"),
    (["--mavlink", "udp://127.0.0.1:14540", "--rover-gnss", "udpin://127.0.0.1:14600"], "--rover-gnss"),
    (["--mavlink", "udp://127.0.0.1:14540", "--rover-gnss", "udp://no-such-host.invalid:14600"], "does not resolve"),
    (["--rover-gnss", "udp://127.0.0.1:14600"], "only with --mavlink"),
])
def test_bad_urls(capsys, tmp_path, argv, words):
    rc, err = _run(capsys, [*argv, "--out", str(tmp_path / "run")])
    assert rc == 2 and len(err) == 1 and err[0].startswith("tagland: error:") and words in err[0]
    assert not (tmp_path / "run").exists()


def test_port_in_use(capsys, tmp_path):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        rc, err = _run(capsys, ["--mavlink", f"udpin://127.0.0.1:{s.getsockname()[1]}", "--out", str(tmp_path / "run")])
    assert rc == 2 and len(err) == 1 and "cannot open" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_camera_port_in_use(capsys, tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        rc, err = _run(capsys, ["--mavlink", "udp://127.0.0.1:14540", "--camera-url",
                                f"http://127.0.0.1:{s.getsockname()[1]}/camera.mjpg", "--out", str(tmp_path / "run")])
    assert rc == 2 and len(err) == 1 and "cannot listen" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_out_not_empty(capsys, tmp_path):
    (tmp_path / "keep").write_text("x")
    rc, err = _run(capsys, ["--mavlink", "udp://127.0.0.1:14540", "--out", str(tmp_path)])
    assert rc == 2 and len(err) == 1 and "--out" in err[0]
    assert [p.name for p in tmp_path.iterdir()] == ["keep"]
