"""Libraries that write onto the process's stderr (OpenCV, libpng, FFmpeg) are captured here, so
that a bad input stays the one `tagland: error:` line and a good one prints nothing of theirs."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile


class Captured:
    text = ""  # what the libraries wrote while captured


@contextlib.contextmanager
def quiet_stderr():
    """Capture C-level stderr (file descriptor 2) for the duration; `.text` holds it afterwards."""
    got = Captured()
    sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:  # no usable fd 2: nothing to capture
        yield got
        return
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield got
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            got.text = sink.read(4096).decode("utf-8", "replace")
