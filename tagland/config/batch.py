"""A Monte Carlo batch: how many trials, which scenario keys vary, which arms are compared, where it runs.

A batch file (`tagland batch --config FILE.toml`) looks like this; every key is optional and the
`tagland batch` flags of the same name override it:

    trials = 200            # trials per compare arm
    seed = 0                # base seed: trial k of every arm gets the same sampled scenario and seed
    workers = 2             # local worker processes (default: the core count)
    # scheduler = "tcp://127.0.0.1:8786"   # run on a Dask cluster instead

    [scenario]              # fixed scenario keys (same keys as `tagland sim --scenario`)
    max_duration = 120

    [vary]                  # sampled per trial
    rover_speed = {min = 0.5, max = 5.0}    # uniform in [min, max)
    rover_path = ["circle", "line"]         # uniform choice

    [compare]               # arms, side by side (cartesian product of the keys)
    profile = ["linear", "table"]

Validation of the keys against the scenario happens in `tagland.experiments.distributions`,
which knows the scenario's fields; this module holds the shape of the file and the run settings.
"""

from __future__ import annotations

from typing import Union

from pydantic import Field

from tagland.config.base import StrictModel

Scalar = Union[bool, int, float, str]


class UniformRange(StrictModel):
    """A uniform range [min, max) for a numeric scenario key (integers: [min, max] inclusive)."""

    min: float
    max: float


class BatchConfig(StrictModel):
    trials: int = Field(200, ge=1, le=1_000_000, description="Trials per compare arm (paper: a handful; here 200).")
    seed: int = Field(0, ge=0, description="Base seed; trial k's scenario sample and simulator seed derive from (seed, k).")
    workers: int | None = Field(
        None, ge=1, le=1024, description="Local worker processes; None = os.cpu_count(). Ignored with a scheduler."
    )
    scheduler: str | None = Field(None, description="Dask scheduler address tcp://HOST:PORT; None = run locally.")
    connect_timeout: float = Field(5.0, gt=0.0, le=300.0, description="Seconds to wait for the Dask scheduler.")
    chunk_size: int | None = Field(
        None,
        ge=1,
        le=10_000,
        description="Trials per task; None = adaptive, so that a task holds about `task_seconds` of work.",
    )
    task_seconds: float = Field(
        2.0,
        gt=0.0,
        le=600.0,
        description="Target wall time of one task when chunk_size is adaptive: long enough that the "
        "per-task overhead (~ms) does not matter, short enough that an interrupted run loses little.",
    )
    scenario: dict[str, Union[Scalar, list[dict[str, Scalar]]]] = Field(
        default_factory=dict, description="Fixed scenario keys (`faults` is a list of tables).")
    vary: dict[str, Union[UniformRange, list[Scalar], Scalar]] = Field(
        default_factory=dict, description="Per-trial sampled keys: {min, max} range, [choices], or a constant."
    )
    compare: dict[str, list[Scalar]] = Field(default_factory=dict, description="Arms compared side by side.")
