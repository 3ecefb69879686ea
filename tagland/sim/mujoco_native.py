"""MuJoCo's own `mj_step`, callable from compiled code (sim/kernels.py `run_steps`), and the two counters
of an MjData that such a loop must watch between steps.

The Python bindings' `mujoco.mj_step(model, data)` calls the C function `mj_step(const mjModel*, mjData*)`
of the libmujoco they ship, on the structs at `model._address` and `data._address`. Here the same
function of the same library (the file beside the bindings, already loaded by them: dlopen returns
the loaded copy) is taken as a ctypes function, which numba calls from a compiled loop with the same
two pointers. The floats are the same to the byte (tests/sim/test_chunked_steps.py).

What the loop reads between steps, without Python:
- `warning_counts(data)`: the warning counters (`data.warning.number`, a view the bindings give);
- `ncon_view(data)`: mjData's `ncon`, which the bindings give only as a Python int. mjdata.h
  puts it right after `timer[mjNTIMER]`; the view is checked against `data.ncon` when built.

One difference from the bindings: they turn a MuJoCo fatal error (mju_error) inside mj_step into a
Python exception; inside the compiled loop it ends the process. MuJoCo raises none for this model
in flight (its arena holds the few contacts the gear can make).
"""

from __future__ import annotations

import ctypes
import functools
import os

import mujoco
import numpy as np

MJ_STEP = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p)


@functools.lru_cache(maxsize=1)
def mj_step_function():
    """libmujoco's mj_step as a ctypes function of (model address, data address)."""
    lib = ctypes.CDLL(os.path.join(os.path.dirname(mujoco.__file__), f"libmujoco.so.{mujoco.__version__}"))
    return MJ_STEP(ctypes.cast(lib.mj_step, ctypes.c_void_p).value)


def ncon_view(data: mujoco.MjData) -> np.ndarray:
    """A one-element int32 view of data's `ncon` (mjdata.h: the int right after `timer[mjNTIMER]`)."""
    dur = data.timer.duration
    addr = dur.__array_interface__["data"][0] + len(dur) * dur.strides[0]
    view = np.ctypeslib.as_array((ctypes.c_int32 * 1).from_address(addr))
    if int(view[0]) != data.ncon:
        raise AssertionError(f"mjData's ncon is not after timer[] in this MuJoCo ({mujoco.__version__})")
    return view


def warning_counts(data: mujoco.MjData) -> np.ndarray:
    """data.warning's counters (int32, indexed by mjtWarning), a view into the MjData."""
    return data.warning.number
