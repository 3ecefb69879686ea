"""`tagland grid`: the matrix law's command for every cell (paper Figure 4) and its curves (Figure 5).

    tagland grid                          # text table, rows j (top = ahead), columns i
    tagland grid --profile table --json   # {"size", "profile", "max_tilt_deg", "cells": [{"i", "j", "pitch_deg", "roll_deg"}]}
    tagland grid --size 7 --max-tilt 20 --png grid.png

Angles in degrees, body FRD: positive pitch = nose up, positive roll = right wing down; i is the
column (image x), j the row (image y).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer


def register(app: typer.Typer) -> None:
    app.command("grid")(grid)


def grid(
    profile: str = typer.Option("linear", "--profile", help="linear (eq. 9-10) or table (Figure 4)."),
    size: int = typer.Option(11, "--size", help="N of the N x N matrix (paper: 11)."),
    max_tilt: float = typer.Option(30.0, "--max-tilt", help="Command at the edge cell, degrees (paper: 30)."),
    center_rule: str = typer.Option("odd", "--center-rule", help="odd (middle cell is the centre) or between (even N)."),
    as_json: bool = typer.Option(False, "--json", help="Print the table as JSON."),
    png: Optional[Path] = typer.Option(None, "--png", help="Draw the table and the curves into this PNG file."),
) -> None:
    """Print (or draw) the pitch/roll command of every cell of the image matrix."""
    from tagland.config import validate
    from tagland.config.pilot import GridLawConfig
    from tagland.control.matrix_law import command_table
    from tagland.errors import UserError

    if as_json and png is not None:
        raise UserError("--json and --png: choose one")
    cfg = validate(GridLawConfig, {"profile": profile, "size": size, "max_tilt_deg": max_tilt,
                                   "center_rule": center_rule}, "flags")
    kw = dict(size=cfg.size, profile=cfg.profile, max_tilt_deg=cfg.max_tilt_deg, center_rule=cfg.center_rule)
    cells = [{**c, "pitch_deg": round(c["pitch_deg"], 9), "roll_deg": round(c["roll_deg"], 9)}
             for c in command_table(**kw)]
    if as_json:
        typer.echo(json.dumps({"size": cfg.size, "profile": cfg.profile, "max_tilt_deg": cfg.max_tilt_deg,
                               "cells": cells}))
    elif png is not None:
        _draw(png, cfg, cells)
        typer.echo(f"wrote {png}")
    else:
        typer.echo(_text(cfg, cells))


def _text(cfg, cells) -> str:
    n = cfg.size
    by = {(c["i"], c["j"]): c for c in cells}
    head = f"{cfg.profile} profile, {n}x{n}, max tilt {cfg.max_tilt_deg:g} deg: (pitch, roll) per cell, deg"
    lines = [head, "pitch > 0 nose up, roll > 0 right wing down; row 0 = image top = ahead", ""]
    lines.append("j\\i " + "".join(f"{i:>13d}" for i in range(n)))
    for j in range(n):
        row = "".join(f"  ({by[i, j]['pitch_deg']:+5.1f},{by[i, j]['roll_deg']:+5.1f})" for i in range(n))
        lines.append(f"{j:>3d} {row}")
    return "\n".join(lines)


def _draw(path: Path, cfg, cells) -> None:
    from tagland.output_dir import write_file_atomic

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from tagland.control.matrix_law import axis_command

    n = cfg.size
    pitch = np.array([[c["pitch_deg"] for c in cells[j * n:(j + 1) * n]] for j in range(n)])
    roll = np.array([[c["roll_deg"] for c in cells[j * n:(j + 1) * n]] for j in range(n)])
    fig, (ax_t, ax_c) = plt.subplots(1, 2, figsize=(14, 6.5), gridspec_kw={"width_ratios": [1.25, 1]})
    # Figure 4: the table; colour = tilt magnitude
    mag = np.hypot(pitch, roll)
    im = ax_t.imshow(mag, cmap="viridis", vmin=0, vmax=cfg.max_tilt_deg * np.sqrt(2), origin="upper")
    if n <= 21:
        fs = max(4.0, 11.0 - 0.45 * n)
        for j in range(n):
            for i in range(n):
                ax_t.text(i, j, f"{pitch[j, i]:+.0f}\n{roll[j, i]:+.0f}", ha="center", va="center", fontsize=fs,
                          color="white" if mag[j, i] < cfg.max_tilt_deg else "black")
    ax_t.set_xlabel("column i (image x, right = body right)")
    ax_t.set_ylabel("row j (image y, top = body forward)")
    ax_t.set_title(f"{cfg.profile}: pitch (top) / roll (bottom), deg")
    fig.colorbar(im, ax=ax_t, label="tilt magnitude, deg")
    # Figure 5: the curves, this profile solid, the other dashed
    k = np.arange(n)
    for prof, style in [(cfg.profile, "-"), ("table" if cfg.profile == "linear" else "linear", ":")]:
        vals = [axis_command(int(x), size=n, profile=prof, max_tilt_deg=cfg.max_tilt_deg,
                             center_rule=cfg.center_rule) for x in k]
        ax_c.plot(k, vals, style, marker="o", label=f"roll vs column i ({prof})")
        ax_c.plot(k, vals, style, marker="s", alpha=0.6, label=f"pitch vs row j ({prof})")
    ax_c.axhline(0, color="grey", lw=0.5)
    ax_c.set_xlabel("row / column number")
    ax_c.set_ylabel("command, deg (pitch > 0 nose up, roll > 0 right wing down)")
    ax_c.set_title("Pitch and roll against row and column number")
    ax_c.legend(fontsize=8)
    ax_c.grid(alpha=0.3)
    fig.tight_layout()
    try:
        write_file_atomic(path, lambda tmp: fig.savefig(tmp, format="png", dpi=110))
    finally:
        plt.close(fig)
