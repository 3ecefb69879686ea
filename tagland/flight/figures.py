"""The paper's figures from a flight's telemetry (PNG, matplotlib Agg), for every path.

- fig9_plan.png: trajectories of the vehicle and the rover (its real track, as driven) in plan
  view (east right, north up), with the decoy tags on the ground;
- fig10_height.png: vehicle height above ground and deck height (heave included) vs time, fault
  windows shaded;
- fig11_attitude.png: roll and pitch vs time, measured and commanded.
Where the telemetry has no truth (`tagland fly`) the vehicle is the autopilot's own estimate
(`ap_*` columns) and the rover, unknown to a companion, is left out.
"""

from __future__ import annotations

from pathlib import Path

# Each figure is laid out at the dpi it is saved at (laid out at matplotlib's default 100 dpi and saved at
# 110, every text was measured at both): 4 % fewer instructions for the three figures; margins moved a pixel.
DPI = 110


def write_figures(telem, out: Path, summary: dict) -> list[Path]:
    # Figures on their own Agg canvases, without pyplot: nothing global (no backend switch, no figure manager)
    # and nothing to close. matplotlib is imported here, after the flight, not with this module.
    from matplotlib.figure import Figure

    def col(name):
        return [float("nan") if v is None else v for v in telem.column(name)]

    truth = any(v is not None for v in telem.column("n"))
    own = "" if truth else "ap_"  # without truth: the autopilot's estimate
    n, e, d = col(own + "n"), col(own + "e"), col(own + "d")
    t = col("t")
    title = (f"{summary['outcome']}  offset {summary.get('touchdown_offset_m')} m  seed {summary['seed']}" if truth
             else f"{summary['outcome']}  (autopilot's estimate)")
    paths = []

    fig = Figure(figsize=(6, 6), dpi=DPI)
    ax = fig.subplots()
    if truth:
        ax.plot(col("rover_e"), col("rover_n"), color="tab:orange", label="rover (board centre)")
    ax.plot(e, n, color="tab:blue", label="vehicle")
    ax.plot(e[0], n[0], "o", color="tab:blue", ms=4)
    decoys = summary.get("decoys") or []
    if decoys:
        ax.plot([d["east"] for d in decoys], [d["north"] for d in decoys], "s", color="tab:red", ms=5, mfc="none",
                label="decoy tags")
    if summary.get("touchdown_time_s") is not None:
        i = min(range(len(t)), key=lambda j: abs(t[j] - summary["touchdown_time_s"]))
        ax.plot(e[i], n[i], "x", color="k", ms=8, label="touchdown")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"Fig. 9 - plan view\n{title}", fontsize=9)
    paths.append(_save(fig, out / "fig9_plan.png"))

    fig = Figure(figsize=(8, 4), dpi=DPI)
    ax = fig.subplots()
    ax.plot(t, [-x for x in d], label="vehicle height (m)")
    if truth:
        ax.plot(t, [-x for x in col("deck_down")], "--", label="deck top (m)")
    _mark_first_detection(ax, summary)
    for f in summary.get("faults") or []:
        if f.get("fired"):
            ax.axvspan(f["at_s"], f["ended_s"] if f.get("ended_s") is not None else t[-1], color="tab:red", alpha=0.12)
            ax.text(f["at_s"], ax.get_ylim()[1], f["kind"], fontsize=6, rotation=90, va="top")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("height above ground (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"Fig. 10 - height vs time\n{title}", fontsize=9)
    paths.append(_save(fig, out / "fig10_height.png"))

    fig = Figure(figsize=(8, 5), dpi=DPI)
    axs = fig.subplots(2, 1, sharex=True)
    for ax, name in zip(axs, ("roll", "pitch")):
        ax.plot(t, col(f"{own}{name}_deg"), label=f"{name} measured")
        ax.plot(t, col(f"sp_{name}_deg"), "--", label=f"{name} commanded (offboard)")
        _mark_first_detection(ax, summary)
        ax.set_ylabel(f"{name} (deg)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axs[-1].set_xlabel("time (s)")
    axs[0].set_title(f"Fig. 11 - roll and pitch vs time\n{title}", fontsize=9)
    paths.append(_save(fig, out / "fig11_attitude.png"))
    return paths


def _mark_first_detection(ax, summary) -> None:
    if summary.get("first_detection_s") is not None:
        ax.axvline(summary["first_detection_s"], color="gray", lw=0.8, ls=":")


def _save(fig, path: Path) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.layout_engine import TightLayoutEngine

    FigureCanvasAgg(fig)  # the figure's canvas from now on: the layout's renderer is the one that draws
    # Figure.tight_layout would leave a placeholder layout engine behind, for which savefig draws the whole
    # figure once more (without rendering) before the real draw: the layout is run once here instead.
    TightLayoutEngine().execute(fig)
    fig.savefig(path, dpi=DPI)
    return path
