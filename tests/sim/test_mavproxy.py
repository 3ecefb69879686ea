"""A real ground station out of the box: MAVProxy on UDP 14550 against `tagland sim --mavlink URL`
with no other flag. It connects with no warning, no "fence breach" and no FTP timeout, reads the
parameters (PX4's names), lists PX4's modes and arms."""

from __future__ import annotations

import re
import socket
import subprocess
import sys
import threading
import time

import pytest

from tests.companion.fake_vehicle import free_udp_port

GCS_PORT = 14550


def _port_free(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


class _Lines:
    """A subprocess's stdout, line by line, collected in a thread."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.lines: list[str] = []
        self._t = threading.Thread(target=self._read, args=(proc,), daemon=True)
        self._t.start()

    def _read(self, proc) -> None:
        for line in proc.stdout:
            self.lines.append(line.rstrip("\n"))

    def wait(self, pattern: str, timeout: float, since: int = 0) -> re.Match:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for line in self.lines[since:]:
                m = re.search(pattern, line)
                if m:
                    return m
            time.sleep(0.1)
        raise AssertionError(f"MAVProxy never printed /{pattern}/; it printed:\n" + "\n".join(self.lines[-40:]))


@pytest.mark.slow
def test_mavproxy_connects_reads_parameters_sees_px4_modes_and_arms(tmp_path):
    if not _port_free(GCS_PORT):
        pytest.skip(f"UDP {GCS_PORT} on loopback is in use (a ground station is running)")
    sim = subprocess.Popen([sys.executable, "-m", "tagland.cli.main", "sim", "--mavlink",
                            f"udp://127.0.0.1:{free_udp_port()}", "--max-duration", "90", "--out", str(tmp_path / "out")],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    mp = subprocess.Popen([sys.executable, "-m", "MAVProxy.mavproxy", f"--master=udpin:127.0.0.1:{GCS_PORT}",
                           "--no-state"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, cwd=tmp_path)
    out = _Lines(mp)

    def say(cmd: str) -> int:
        mark = len(out.lines)
        mp.stdin.write(cmd + "\n")
        mp.stdin.flush()
        return mark

    try:
        out.wait(r"online system 1", 60)
        n = int(out.wait(r"Received (\d+) parameters", 30).group(1))
        assert n >= 20
        mark = say("param show MPC_XY_P")
        assert float(out.wait(r"MPC_XY_P\s+([0-9.]+)", 10, mark).group(1)) == pytest.approx(0.95, abs=1e-6)
        mark = say("mode")
        modes = out.wait(r"Available modes:\s*(.*)", 10, mark).group(1)
        assert {"LOITER", "OFFBOARD", "LAND", "TAKEOFF", "POSCTL"} <= {m.strip() for m in modes.split(",")}
        mark = say("arm throttle")
        out.wait(r"COMPONENT_ARM_DISARM: ACCEPTED", 10, mark)
        out.wait(r"^ARMED", 10, mark)
        time.sleep(3.0)  # what a GCS would still complain about after the first seconds
    finally:
        for proc in (mp, sim):
            proc.terminate()
        for proc in (mp, sim):
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
    text = "\n".join(out.lines)
    for bad in ("fence breach", "timed out", "timeout", "warning", "error", "failed", "unknown"):
        assert bad not in text.lower(), f"MAVProxy printed {bad!r}:\n{text}"
