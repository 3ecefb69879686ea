"""SIGINT, SIGTERM and SIGHUP stop a tagland command as Ctrl-C does, and never inside an import.

Python runs a signal handler between any two bytecodes. A KeyboardInterrupt raised while a module
imports can surface as `ImportError: initialization failed` from a C extension's init (MuJoCo's,
with a traceback), or escape an extension's internal `PyRun_String` and set CPython's "unhandled
KeyboardInterrupt" flag, so that the process kills itself with SIGINT at exit whatever it returned.
So a stop that arrives during an import, or while numba compiles, is held and delivered again a
moment later, and one that arrives outside the command's own `try` is held for it; only inside
`armed()` does a stop become a KeyboardInterrupt, which the command's clean-up (staged outputs
removed, a flight left in HOLD, a batch's trials kept) then handles.
"""

from __future__ import annotations

import contextlib
import enum
import signal
import sys
import threading
import time

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
RETRY_S = 0.02  # how soon a held stop is delivered again


class Phase(enum.Enum):
    LOADING = "loading"  # the entry point's modules load: nothing has started, a stop just exits
    BETWEEN = "between"  # main() runs but is outside the command's try: hold the stop
    ARMED = "armed"  # inside the command's try: a stop is a KeyboardInterrupt


_phase = Phase.BETWEEN
_held: set[int] = set()  # stops not yet acted on
_lock = threading.Lock()  # a re-delivery never races restore()
_raised: int | None = None  # a stop raised as KeyboardInterrupt, until the command's try is left


def _quiet_unraisable(hook):
    def quiet(u) -> None:
        if isinstance(u.exc_value, KeyboardInterrupt) and _raised is not None:
            return  # our stop, dropped where it was raised (a ctypes callback): check() raises it again
        hook(u)
    return quiet


sys.unraisablehook = _quiet_unraisable(sys.unraisablehook)


def check() -> None:
    """Raise again a stop whose KeyboardInterrupt was dropped. A handler that runs inside a ctypes callback (numba's
    compiler calls llvmlite's object cache through one, for seconds in a clean checkout) has its exception printed
    as "Exception ignored" and dropped, and the command ran on to the end. Long loops call this at safe points."""
    global _raised
    if _raised is not None and _phase is Phase.ARMED:
        _raised = None
        raise KeyboardInterrupt


_COMPILER_DIRS = ("/numba/", "/llvmlite/")  # as installed: site-packages/numba/..., site-packages/llvmlite/...


def _in_import_or_compile(frame) -> bool:
    """Inside an import, or inside numba's compiler (Python code all the way down to llvmlite's ctypes
    calls and callbacks): a KeyboardInterrupt raised there is dropped by a ctypes callback, printed as
    "Exception ignored" by a half-built object's __del__ (llvmlite's PassBuilder), or leaves the compiler
    broken. A compiled function's own calls run no Python frame of numba's, so only compiling (or
    loading from the cache) holds a stop, for as long as it lasts (~13 s once in a clean checkout)."""
    while frame is not None:
        name = frame.f_code.co_filename
        if name.startswith("<frozen importlib.") or name.endswith(("importlib/_bootstrap.py", "importlib/_bootstrap_external.py")):
            return True
        if any(d in name for d in _COMPILER_DIRS):
            return True
        frame = frame.f_back
    return False


def _deliver_again_soon(signum: int) -> None:
    main = threading.main_thread().ident

    def again():
        time.sleep(RETRY_S)
        with _lock:
            if signum in _held:  # (restore() or armed() may have taken it)
                _held.discard(signum)
                signal.pthread_kill(main, signum)  # to the main thread, so its signal mask still applies

    threading.Thread(target=again, name="tagland-stop", daemon=True).start()


def stop(signum: int, frame) -> None:
    """The handler for the three stop signals."""
    if _in_import_or_compile(frame):
        if signum not in _held:
            _held.add(signum)
            _deliver_again_soon(signum)
        return
    if _phase is Phase.BETWEEN:
        _held.add(signum)  # armed() raises it on entry, restore() hands it to the caller
        return
    if _phase is Phase.LOADING:
        raise SystemExit(128 + signum)
    sigint = signal.getsignal(signal.SIGINT)
    if signum != signal.SIGINT and callable(sigint) and sigint not in (stop, signal.default_int_handler):
        sigint(signal.SIGINT, frame)  # asyncio's handler (see asyncio_sigint): it cancels the flight
        return
    global _raised
    _raised = signum
    raise KeyboardInterrupt


def install(phase: Phase) -> dict:
    """Take over the stop signals still at their defaults (a host such as pytest keeps its own);
    returns what `restore` needs."""
    global _phase
    _phase = phase
    previous = {}
    if threading.current_thread() is threading.main_thread():
        for sig in STOP_SIGNALS:
            if signal.getsignal(sig) in (signal.SIG_DFL, signal.default_int_handler, None):
                previous[sig] = signal.signal(sig, stop)
    return previous


def restore(previous: dict) -> int | None:
    """Put back what `install` took over; returns a stop still held (the caller ends with it)."""
    global _phase
    with _lock:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        _phase = Phase.BETWEEN
        held = min(_held) if _held else None
        _held.clear()
    return held


@contextlib.contextmanager
def armed():
    """The command's own try: a stop inside it raises KeyboardInterrupt."""
    global _phase, _raised
    before, _phase, _raised = _phase, Phase.ARMED, None
    try:
        with _lock:
            came_before = bool(_held)
            _held.clear()
        if came_before:  # a stop just before the try: act on it now, at a known place
            raise KeyboardInterrupt
        yield
    finally:
        _phase, _raised = before, None


@contextlib.contextmanager
def asyncio_sigint():
    """Give SIGINT back to Python's default for `asyncio.run`, which then installs its own handler
    (the first Ctrl-C cancels the main task, so the flight leaves offboard through its clean-up)."""
    ours = threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGINT) is stop
    if ours:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        if ours:
            signal.signal(signal.SIGINT, stop)
