"""CPU time per stage of a simulated flight, for `tagland bench sim`: the loop itself is untouched.

A `StageClock` wraps named functions or methods (patched in place for the duration of a `with`
block) so that every call adds its CPU time (the calling thread's `time.thread_time`) to its
stage. Time is exclusive: a wrapped call made inside another (the flight controller inside a
physics step) counts for its own stage only and is taken out of the enclosing one. CPU spent
by other threads of the process (x264's encoder threads) is what the process used beyond the
calling thread: `helper_threads_s`.
"""

from __future__ import annotations

import functools
import importlib
import time
from contextlib import contextmanager
from typing import Iterator


class StageClock:
    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self._stack: list[float] = []  # per open wrapped call: CPU time of the wrapped calls inside it
        self.total_s = 0.0
        self.helper_threads_s = 0.0
        self.unmatched: list[str] = []

    def _wrap(self, stage: str, fn):
        clock = time.thread_time
        stack = self._stack
        seconds, calls = self.seconds, self.calls
        seconds.setdefault(stage, 0.0)
        calls.setdefault(stage, 0)

        @functools.wraps(fn)
        def timed(*args, **kwargs):
            stack.append(0.0)
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                spent = clock() - t0
                inner = stack.pop()
                seconds[stage] += spent - inner
                calls[stage] += 1
                if stack:
                    stack[-1] += spent

        return timed

    @contextmanager
    def patched(self, targets: dict[str, str]) -> Iterator["StageClock"]:
        """targets: {"module:attr" or "module:Class.attr": stage}. A target that does not exist (a
        module, class or function renamed) is skipped and listed in `unmatched`."""
        undo = []
        try:
            for target, stage in targets.items():
                mod_name, _, path = target.partition(":")
                *parents, attr = path.split(".")
                try:
                    owner = importlib.import_module(mod_name)
                    for p in parents:
                        owner = getattr(owner, p)
                except (ImportError, AttributeError):
                    owner = None
                original = None if owner is None else (
                    owner.__dict__.get(attr) if isinstance(owner, type) else getattr(owner, attr, None))
                if original is None:
                    self.unmatched.append(target)
                    continue
                setattr(owner, attr, self._wrap(stage, original))
                undo.append((owner, attr, original))
            p0, t0 = time.process_time(), time.thread_time()
            yield self
            self.total_s = time.process_time() - p0
            self.helper_threads_s = self.total_s - (time.thread_time() - t0)
        finally:
            for owner, attr, original in reversed(undo):
                setattr(owner, attr, original)
