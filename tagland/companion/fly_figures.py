"""Figures of a `tagland fly` flight from its telemetry.csv, like the simulator's Figures 9-11
(the rover's track is unknown to a companion, so the plan view shows the vehicle alone)."""

from __future__ import annotations

import csv
from pathlib import Path


def _col(rows, name):
    out = []
    for r in rows:
        v = r.get(name, "")
        out.append(float(v) if v not in ("", None) else float("nan"))
    return out


def write_fly_figures(csv_path: Path, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = list(csv.DictReader(open(csv_path, newline="")))
    if not rows:
        return []
    t = _col(rows, "t")
    paths = []
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot(_col(rows, "ap_e"), _col(rows, "ap_n"), lw=1.2, label="vehicle (autopilot estimate)")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize=8)
    ax.set_title("plan view")
    paths.append(_save(fig, out / "fig9_plan.png", plt))
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t, _col(rows, "ap_altitude_m"), lw=1.2)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("height above home (m)")
    ax.set_title("height vs time")
    paths.append(_save(fig, out / "fig10_height.png", plt))
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for ax, name in zip(axes, ("roll", "pitch")):
        ax.plot(t, _col(rows, f"ap_{name}_deg"), lw=1.0, label="measured (autopilot)")
        ax.plot(t, _col(rows, f"sp_{name}_deg"), lw=1.0, ls="--", label="commanded (offboard)")
        ax.set_ylabel(f"{name} (deg)")
        ax.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    paths.append(_save(fig, out / "fig11_attitude.png", plt))
    return paths


def _save(fig, path: Path, plt) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
