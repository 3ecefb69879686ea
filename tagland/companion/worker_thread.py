"""fly's background threads (the vision worker, the watchdog, the target-hint listener): one way
to run a daemon thread and stop it."""

from __future__ import annotations

import threading


class WorkerThread:
    """A daemon thread running `_run` until `_stop` is set; `stop()` sets it and joins, never from
    the thread itself (the watchdog's own thread may end the flight)."""

    def __init__(self, name: str) -> None:
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)

    def _run(self) -> None:
        raise NotImplementedError

    def start(self):
        self._thread.start()
        return self

    def stop(self, timeout_s: float = 3.0) -> None:
        self._stop.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout=timeout_s)
