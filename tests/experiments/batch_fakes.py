"""Stand-in trial functions for the batch machinery's tests (module-level: worker processes import them).

They answer like `tagland.sim.runner.simulate` does (a summary dict), deterministically from the
scenario, in milliseconds: success gets less likely with rover speed, offsets grow with it.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np


def quick(scenario: dict) -> dict:
    rng = np.random.default_rng(scenario["seed"])
    speed = float(scenario.get("rover_speed", 1.0))
    bonus = 0.1 if scenario.get("profile") == "table" else 0.0
    landed = rng.uniform() < min(1.0, 1.1 - 0.15 * speed + bonus)
    offset = abs(rng.normal(0.1 + 0.05 * speed, 0.05))
    angle = rng.uniform(0, 2 * np.pi)
    return {
        "outcome": "landed" if landed else "missed",
        "landed_on_deck": bool(landed),
        "touchdown_offset_m": float(offset if landed else offset + 1.5),
        "touchdown_deck_x_m": float(offset * np.cos(angle)),
        "touchdown_deck_y_m": float(offset * np.sin(angle)),
        "time_to_land_s": float(15 + 5 * rng.uniform()) if landed else None,
        "flight_time_s": 30.0,
        "max_tilt_deg": 20.0,
        "sim_time_s": 30.0,
        "wall_time_s": 0.001,
        "real_time_factor": 30000.0,
        "seed": scenario["seed"],
    }


def slow(scenario: dict) -> dict:
    """`quick`, taking ~max_duration/1000 s of wall time (so a test can kill a run in the middle)."""
    time.sleep(float(scenario.get("max_duration", 150.0)) / 1000.0)
    return quick(scenario)


def raising(scenario: dict) -> dict:
    if scenario["seed"] % 3 == 0:
        raise RuntimeError("simulated bug\nsecond line")
    return quick(scenario)


def dies_once(scenario: dict) -> dict:
    """Kills its worker process on the first trial it sees with start_east == 7 (once per marker dir)."""
    marker = Path(os.environ["BATCH_FAKES_MARKER"])
    if scenario.get("start_east") == 7.0 and not marker.exists():
        marker.write_text("died")
        os._exit(3)
    return quick(scenario)


def dies_always(scenario: dict) -> dict:
    """Kills its worker process on every trial with start_east == 7 (a deterministic crasher)."""
    if scenario.get("start_east") == 7.0:
        os._exit(3)
    return quick(scenario)
