"""Suite-wide settings and fixtures: under CI, hypothesis explores a fixed sequence of examples (reproducible runs)."""

import os
import signal

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

# The tests play a user at a terminal, where Ctrl-C arrives. A host that started pytest with SIGINT
# ignored (`cmd &` in a non-interactive script) passes SIG_IGN on to every child process, and the Ctrl-C
# tests would then measure the host, not tagland (which keeps an inherited SIG_IGN, as nohup expects).
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="module")
def video(tmp_path_factory):
    """A 1 s, 64x48 MJPG clip: a camera source `fly` can open (the fly and fuzz tests)."""
    import cv2
    import numpy as np

    path = tmp_path_factory.mktemp("cam") / "clip.avi"
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (64, 48))
    for i in range(30):
        w.write(np.full((48, 64, 3), i * 5, np.uint8))
    w.release()
    assert path.stat().st_size > 0
    return str(path)


@pytest.fixture
def cli_error(capsys):
    """Run `tagland ARGV` in-process and check the bad-input contract: exit 2 and one line
    `tagland: error: ...` naming each needle. Returns that line."""
    from tagland.cli.main import main

    def run(argv, *needles):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("tagland: error:"), err
        for n in needles:
            assert n in err[0], err[0]
        return err[0]
    return run
