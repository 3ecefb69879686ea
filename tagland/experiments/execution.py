"""Run trials on an Executor: local processes by default, or a Dask cluster via its get_executor().

Trials travel in tasks (chunks). The chunk size adapts to the measured trial time so that a task
holds about `task_seconds` of work: per-task overhead (ms on Dask) stops mattering for short
trials, and long trials still go one per task, so an interrupted run loses at most the trials in
the tasks that are running. At most two tasks per worker slot are queued at a time, so Ctrl-C
cancels the rest cleanly and the chunk size can still adapt. A trial that raises is a result
(outcome `error`); a task whose worker dies loses its trials, which are retried once, one per
task, at the end of the run (one at a time on a local pool, so the trial that killed the worker
cannot take others with it).
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import math
import multiprocessing
import os
import re
import signal
import socket
import threading
import time
from collections import deque
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator

from tagland.errors import UserError
from tagland.experiments.plan import Trial

TrialFn = Callable[[dict[str, Any]], dict[str, Any]]
# (trial, summary or None, error message or None, wall seconds, worker_name() of the process that ran it)
Result = tuple[Trial, "dict[str, Any] | None", "str | None", float, str]

SCHEDULER_RE = re.compile(r"^(tcp|tls|inproc)://[^\s/]+$")


def simulate_trial(scenario: dict[str, Any]) -> dict[str, Any]:
    """The real trial: one closed-loop flight in the embedded simulator."""
    from tagland.config.base import validate
    from tagland.config.scenario import ScenarioConfig
    from tagland.sim.runner import simulate

    return simulate(validate(ScenarioConfig, scenario, "trial scenario"), None, video=False)


def worker_name() -> str:
    """HOST:PID of this process: which machine and process flew a trial (trials.csv's worker column), so the
    trials of one worker that fail or run slow point at the machine to look at."""
    return f"{socket.gethostname()}:{os.getpid()}"


def run_chunk(trial_fn: TrialFn, chunk: list[Trial]) -> list[Result]:
    """Worker side: run the trials of one task in order; an exception becomes that trial's error."""
    out, worker = [], worker_name()
    for trial in chunk:
        t0 = time.perf_counter()
        try:
            summary, error = trial_fn(dict(trial.scenario)), None
        except Exception as exc:  # a bug in the trial, not in the batch: record it and go on
            summary, error = None, " ".join(f"{type(exc).__name__}: {exc}".split())[:500]
        out.append((trial, summary, error, time.perf_counter() - t0, worker))
    return out


def _init_local_worker(parent_pid: int) -> None:
    # The parent owns Ctrl-C (it cancels and terminates us); one thread per process since the
    # processes already fill the cores.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_exit_with_parent, args=(parent_pid,), daemon=True, name="parent-watch").start()
    try:
        import cv2

        cv2.setNumThreads(1)
    except ImportError:  # pragma: no cover
        pass


def _exit_with_parent(parent_pid: int) -> None:
    """A killed batch (kill -9) must not leave its workers behind, blocked on a queue forever."""
    while os.getppid() == parent_pid:
        time.sleep(0.5)
    os._exit(0)


class LocalPool:
    """ProcessPoolExecutor (spawn: the parent has threads) that can be rebuilt after a worker dies."""

    shared_fate = True  # one dead worker breaks the whole pool, and every task running in it

    def __init__(self, workers: int):
        self.slots = workers
        self._new()

    def _new(self) -> None:
        self.executor = cf.ProcessPoolExecutor(
            max_workers=self.slots, mp_context=multiprocessing.get_context("spawn"), initializer=_init_local_worker,
            initargs=(os.getpid(),),
        )

    def submit(self, fn: Callable, *args: Any) -> cf.Future:
        return self.executor.submit(fn, *args)

    def restart(self) -> None:
        self.close()
        self._new()

    def close(self) -> None:
        procs = list((getattr(self.executor, "_processes", None) or {}).values())  # no public API before 3.14
        manager = getattr(self.executor, "_executor_manager_thread", None)
        self.executor.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(timeout=5)
        # Let the executor's manager thread close its pipes now, with its workers gone: left running,
        # it races the interpreter's exit hook, which on CPython 3.11 can write to a pipe the thread
        # just closed and print an "OSError: Bad file descriptor" traceback after a Ctrl-C.
        if manager is not None:
            manager.join(timeout=5)


class DaskPool:
    """A dask.distributed Client's concurrent.futures executor; slots = the cluster's worker threads."""

    shared_fate = False  # a dead worker's tasks are rescheduled by the scheduler; others go on

    def __init__(self, address: str, connect_timeout: float):
        from distributed import Client

        quiet = [logging.getLogger(n) for n in ("distributed", "tornado")]
        levels = [lg.level for lg in quiet]
        for lg in quiet:  # dask logs every failed connection attempt; we report it as one line
            lg.setLevel(logging.CRITICAL)
        try:
            self.client = Client(address, timeout=connect_timeout, set_as_default=False)
        except Exception as exc:
            raise UserError(f"--scheduler {address}: cannot connect within {connect_timeout:g} s ({_one_line(exc)})") from None
        finally:
            for lg, lv in zip(quiet, levels):
                lg.setLevel(lv)
        try:
            self.client.wait_for_workers(1, timeout=connect_timeout)
        except Exception:
            self.client.close()
            raise UserError(f"--scheduler {address}: no worker joined within {connect_timeout:g} s") from None
        self.executor = self.client.get_executor(pure=False)
        self._slots_at = 0.0
        self._slots = 1

    @property
    def slots(self) -> int:
        if time.monotonic() - self._slots_at > 5.0:  # workers come and go
            self._slots = max(1, sum(self.client.nthreads().values()))
            self._slots_at = time.monotonic()
        return self._slots

    def submit(self, fn: Callable, *args: Any) -> cf.Future:
        return self.executor.submit(fn, *args)

    def restart(self) -> None:  # the scheduler reschedules work of dead workers itself
        pass

    def close(self) -> None:
        self.executor.shutdown(wait=False)
        self.client.close()


def _one_line(exc: BaseException) -> str:
    return " ".join(f"{type(exc).__name__}: {exc}".split())[:300]


def check_scheduler(address: str) -> str:
    if not SCHEDULER_RE.match(address):
        raise UserError(f"--scheduler {address!r}: expected tcp://HOST:PORT")
    return address


@contextmanager
def open_pool(workers: int | None, scheduler: str | None, connect_timeout: float) -> Iterator[LocalPool | DaskPool]:
    pool = DaskPool(check_scheduler(scheduler), connect_timeout) if scheduler else LocalPool(workers or os.cpu_count() or 1)
    try:
        yield pool
    finally:
        pool.close()


@dataclass
class ChunkSizer:
    """Trials per task: fixed, or about task_seconds of work from the mean trial time seen so far."""

    fixed: int | None = None
    task_seconds: float = 2.0
    _seconds: float = 0.0
    _count: int = 0

    def observe(self, wall_s: float) -> None:
        self._seconds += wall_s
        self._count += 1

    def next(self, remaining: int, slots: int) -> int:
        if self.fixed:
            return self.fixed
        if not self._count:
            return 1  # first tasks measure
        per_trial = max(self._seconds / self._count, 1e-6)
        want = max(1, int(self.task_seconds / per_trial))
        fair = max(1, math.ceil(remaining / (2 * slots)))  # keep every slot busy to the end
        return min(want, fair)


@dataclass
class RunStats:
    finished: int = 0
    lost: list[str] = field(default_factory=list)  # trial ids whose worker died twice
    worker_deaths: int = 0


def run_trials(
    trials: list[Trial],
    trial_fn: TrialFn,
    pool: LocalPool | DaskPool,
    on_result: Callable[[Trial, "dict[str, Any] | None", "str | None", float, str], None],
    sizer: ChunkSizer | None = None,
) -> RunStats:
    """Run every trial once; call `on_result(trial, summary, error, wall, worker)` in the calling thread as each
    task's trials come back."""
    sizer = sizer or ChunkSizer()
    stats = RunStats()
    pending: deque[tuple[Trial, int]] = deque((t, 0) for t in trials)
    retry: list[tuple[Trial, int]] = []
    inflight: dict[cf.Future, list[tuple[Trial, int]]] = {}

    def harvest(fut: cf.Future, chunk: list[tuple[Trial, int]]) -> None:
        try:
            results = fut.result()
        except Exception:  # worker died (BrokenProcessPool, KilledWorker, lost connection...)
            stats.worker_deaths += 1
            for trial, attempt in chunk:
                if attempt == 0:
                    retry.append((trial, 1))
                else:
                    stats.lost.append(trial.trial_id)
            return
        for trial, summary, error, wall, worker in results:
            sizer.observe(wall)
            stats.finished += 1
            on_result(trial, summary, error, wall, worker)

    try:
        while pending or inflight or retry:
            if not pending and not inflight:
                pending.extend(retry)
                retry.clear()
            slots = pool.slots
            # Retries of a pool whose workers share their fate run alone, so a trial that kills its
            # worker every time cannot take an innocent retry down with it.
            limit = 1 if pool.shared_fate and pending and pending[0][1] else 2 * slots
            broken = False
            while pending and len(inflight) < limit:
                size = 1 if pending[0][1] else sizer.next(len(pending), slots)
                chunk = [pending.popleft() for _ in range(min(size, len(pending)))]
                try:
                    inflight[pool.submit(run_chunk, trial_fn, [t for t, _ in chunk])] = chunk
                except cf.process.BrokenProcessPool:  # a worker died since the last wait
                    pending.extendleft(reversed(chunk))
                    broken = True
                    break
            done, _ = cf.wait(list(inflight), timeout=0 if broken else 1.0, return_when=cf.FIRST_COMPLETED)
            for fut in done:
                broken |= isinstance(fut.exception(), cf.process.BrokenProcessPool)
                harvest(fut, inflight.pop(fut))
            if broken:  # a dead local worker breaks the whole pool: every task in it is gone
                for fut, chunk in list(inflight.items()):
                    ok = fut.done() and not fut.cancelled() and fut.exception() is None
                    harvest(fut if ok else _failed(), chunk)
                inflight.clear()
                pool.restart()
    except BaseException:
        # Ctrl-C or an error in on_result: keep what already came back, drop what is running.
        for fut, chunk in list(inflight.items()):
            if fut.done() and not fut.cancelled() and fut.exception() is None:
                harvest(fut, chunk)
        raise
    return stats


def _failed() -> cf.Future:
    fut: cf.Future = cf.Future()
    fut.set_exception(cf.process.BrokenProcessPool("worker died"))
    return fut
