"""OUT/summary.json and OUT/report.html (self-contained: plots embedded as PNG data URIs).

Plots, every compare arm side by side: touchdown offset CDF, success rate vs rover speed (95 %
Wilson bars), touchdown offset (median, p95) vs rover speed, landing points on the board (deck frame: x forward along the board, y right;
drawn with forward up), time to land. Both files are written to a temp name and renamed.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from tagland import __version__

# Default board (lead's decision, see notes): 3 m x 1 m, tag 0 0.50 m at (0, 0), tag 1 0.15 m at (+0.45, 0).
BOARD_LENGTH_M, BOARD_WIDTH_M = 3.0, 1.0
TAGS_M = [((0.0, 0.0), 0.50), ((0.45, 0.0), 0.15)]
OFFSET_LIMIT_M = 0.5  # the paper's "< 0.5 m in every trial"
# Summary keys the simulator may use for the touchdown point in the deck frame (x forward, y right).
DECK_POINT_KEYS = [
    ("touchdown_deck_x_m", "touchdown_deck_y_m"),
    ("touchdown_board_x_m", "touchdown_board_y_m"),
    ("touchdown_x_deck_m", "touchdown_y_deck_m"),
]
DECK_POINT_VECTOR_KEYS = ["touchdown_offset_deck_xy_m", "touchdown_deck_xy_m", "touchdown_deck_m", "touchdown_board_xy_m", "touchdown_deck_xy"]
OUTCOME_COLOURS = {"landed": "tab:green", "missed": "tab:orange", "crashed": "tab:red", "aborted": "tab:purple",
                   "timeout": "tab:gray", "error": "black"}


def deck_point(summary: dict[str, Any]) -> tuple[float, float] | None:
    """Touchdown point (x forward, y right) on the deck, metres, if the simulator reported one."""
    for kx, ky in DECK_POINT_KEYS:
        if isinstance(summary.get(kx), (int, float)) and isinstance(summary.get(ky), (int, float)):
            return float(summary[kx]), float(summary[ky])
    for k in DECK_POINT_VECTOR_KEYS:
        v = summary.get(k)
        if isinstance(v, (list, tuple)) and len(v) >= 2 and all(isinstance(c, (int, float)) for c in v[:2]):
            return float(v[0]), float(v[1])
    return None


def write_atomic(path: Path, text: str) -> None:
    from tagland.output_dir import write_text_atomic

    write_text_atomic(path, text)


def write_summary(out: Path, summary: dict[str, Any], definition: dict[str, Any], extra: dict[str, Any]) -> dict[str, Any]:
    doc = {
        **summary,
        "batch": definition,
        "tagland_version": __version__,
        "generated_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        **extra,
    }
    write_atomic(out / "summary.json", json.dumps(doc, indent=2, sort_keys=False, default=str) + "\n")
    return doc


# --- plots -----------------------------------------------------------------------------------

def _png(fig) -> str:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _legend(ax, **kw) -> None:
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**{"fontsize": 8, **kw})


def _series_rows(rows: list[dict[str, Any]], series: dict[str, str]) -> dict[str, list[dict[str, Any]]]:
    curves = list(dict.fromkeys(series.values()))
    return {c: [r for r in rows if series.get(r.get("arm")) == c] for c in curves}


def plot_offset_cdf(per_arm: dict[str, list[dict[str, Any]]]) -> str:
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6, 4))
    for arm, rs in per_arm.items():
        xs = np.sort([r["touchdown_offset_m"] for r in rs if isinstance(r.get("touchdown_offset_m"), (int, float))])
        if xs.size:
            ax.step(xs, np.arange(1, xs.size + 1) / xs.size, where="post", label=f"{arm} (n={xs.size})")
    ax.axvline(OFFSET_LIMIT_M, color="k", ls="--", lw=0.8, label=f"{OFFSET_LIMIT_M} m")
    ax.set(xlabel="touchdown offset from board centre [m]", ylabel="fraction of touchdowns", title="Touchdown offset CDF",
           ylim=(0, 1.02))
    ax.grid(alpha=0.3)
    _legend(ax)
    return _png(fig)


def plot_success_vs_speed(by_speed: dict[str, list[dict[str, Any]]]) -> str:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    n_arms = max(1, len(by_speed))
    for k, (arm, groups) in enumerate(by_speed.items()):
        if not groups:
            continue
        dx = (k - (n_arms - 1) / 2) * 0.04  # spread arms a little so their error bars do not hide each other
        v = [g["rover_speed"] + dx for g in groups]
        p = [g["success_rate"] for g in groups]
        err = [[g["success_rate"] - g["success_rate_ci95"][0] for g in groups],
               [g["success_rate_ci95"][1] - g["success_rate"] for g in groups]]
        ax.errorbar(v, p, yerr=err, marker="o", capsize=3, label=arm)
    ax.set(xlabel="rover speed [m/s]", ylabel="success rate (95% Wilson)", title="Success rate vs rover speed",
           ylim=(-0.02, 1.02))
    ax.grid(alpha=0.3)
    _legend(ax)
    return _png(fig)


def plot_offset_vs_speed(by_speed: dict[str, list[dict[str, Any]]]) -> str:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for arm, groups in by_speed.items():
        pts = [(g["rover_speed"], g["touchdown_offset_m"]["median"], g["touchdown_offset_m"]["p95"]) for g in groups
               if g["touchdown_offset_m"]["median"] is not None]
        if pts:
            line, = ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=f"{arm} median")
            ax.plot([p[0] for p in pts], [p[2] for p in pts], marker="v", ls="--", color=line.get_color(),
                    label=f"{arm} p95")
    ax.axhline(OFFSET_LIMIT_M, color="k", ls=":", lw=0.8)
    ax.set(xlabel="rover speed [m/s]", ylabel="touchdown offset [m]", title="Touchdown offset vs rover speed",
           ylim=(0, None))
    ax.grid(alpha=0.3)
    _legend(ax)
    return _png(fig)


def plot_landing_points(per_arm: dict[str, list[dict[str, Any]]]) -> tuple[str, int]:
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    arms = list(per_arm)
    cols = min(4, len(arms))
    nrows = math.ceil(len(arms) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(3.2 * cols, 4.2 * nrows), squeeze=False)
    plotted = 0
    for ax, arm in zip(axes.flat, arms):
        # Forward (deck +x) up, right (deck +y) to the right: the board as seen from above.
        ax.add_patch(Rectangle((-BOARD_WIDTH_M / 2, -BOARD_LENGTH_M / 2), BOARD_WIDTH_M, BOARD_LENGTH_M,
                               fill=False, ec="k", lw=1.2))
        for (tx, ty), size in TAGS_M:
            ax.add_patch(Rectangle((ty - size / 2, tx - size / 2), size, size, fc="0.85", ec="0.4", lw=0.6))
        ax.add_patch(plt.Circle((0, 0), OFFSET_LIMIT_M, fill=False, ls="--", ec="0.3", lw=0.8))
        for outcome, colour in OUTCOME_COLOURS.items():
            pts = [deck_point(r.get("summary") or {}) for r in per_arm[arm] if r.get("outcome") == outcome]
            pts = [p for p in pts if p is not None]
            if pts:
                ax.scatter([p[1] for p in pts], [p[0] for p in pts], s=12, c=colour, label=f"{outcome} ({len(pts)})",
                           zorder=3)
                plotted += len(pts)
        pts = [p for p in (deck_point(r.get("summary") or {}) for r in per_arm[arm]) if p is not None]
        reach = min(6.0, max([2.0] + [abs(c) + 0.2 for p in pts for c in p]))  # misses far off the deck stay in view
        ax.set(xlim=(-reach * 0.75, reach * 0.75), ylim=(-reach, reach), aspect="equal", title=arm,
               xlabel="deck y (right) [m]", ylabel="deck x (forward) [m]")
        ax.grid(alpha=0.3)
        _legend(ax, fontsize=7, loc="best")
    for ax in list(axes.flat)[len(arms):]:
        ax.set_visible(False)
    fig.suptitle("Touchdown points on the board")
    return _png(fig), plotted


def plot_time_to_land(per_arm: dict[str, list[dict[str, Any]]]) -> str:
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6, 4))
    for arm, rs in per_arm.items():
        xs = np.sort([r["time_to_land_s"] for r in rs
                      if r.get("outcome") == "landed" and isinstance(r.get("time_to_land_s"), (int, float))])
        if xs.size:
            ax.step(xs, np.arange(1, xs.size + 1) / xs.size, where="post", label=f"{arm} (n={xs.size})")
    ax.set(xlabel="time to land [s]", ylabel="fraction of landings", title="Time to land (successful trials)",
           ylim=(0, 1.02))
    ax.grid(alpha=0.3)
    _legend(ax)
    return _png(fig)


# --- HTML ------------------------------------------------------------------------------------

def _f(x: Any, fmt: str = "{:.3f}") -> str:
    return "–" if x is None else fmt.format(x)


def _rate(s: dict[str, Any]) -> str:
    if not s["trials"]:
        return "–"
    lo, hi = s["success_rate_ci95"]
    return f"{100 * s['success_rate']:.1f}% [{100 * lo:.1f}, {100 * hi:.1f}] ({s['successes']}/{s['trials']})"


def arms_table(arms: dict[str, dict[str, Any]]) -> str:
    names = list(arms)
    lines = [
        ("trials", lambda s: str(s["trials"])),
        ("success rate [95% CI]", _rate),
        ("offset median [m]", lambda s: _f(s["touchdown_offset_m"]["median"])),
        ("offset p95 [m]", lambda s: _f(s["touchdown_offset_m"]["p95"])),
        ("offset max [m]", lambda s: _f(s["touchdown_offset_m"]["max"])),
        ("time to land median [s]", lambda s: _f(s["time_to_land_s"]["median"], "{:.1f}")),
        ("time to land p95 [s]", lambda s: _f(s["time_to_land_s"]["p95"], "{:.1f}")),
        ("outcomes", lambda s: ", ".join(f"{k} {v}" for k, v in s["outcomes"].items())),
        ("wall time per trial, median [s]", lambda s: _f(s["wall_time_s"]["median"], "{:.1f}")),
    ]
    if len(names) > 4:  # many arms (e.g. a speed grid): one row per arm reads better than 12 columns
        head = "".join(f"<th>{label}</th>" for label, _ in lines)
        body = "".join(
            f"<tr><th>{html.escape(n)}</th>" + "".join(f"<td>{html.escape(fn(arms[n]))}</td>" for _, fn in lines) + "</tr>"
            for n in names
        )
        return f"<table><tr><th>arm</th>{head}</tr>{body}</table>"
    head = "".join(f"<th>{html.escape(n)}</th>" for n in names)
    body = "".join(
        f"<tr><th>{label}</th>" + "".join(f"<td>{html.escape(fn(arms[n]))}</td>" for n in names) + "</tr>"
        for label, fn in lines
    )
    return f"<table><tr><th></th>{head}</tr>{body}</table>"


def speed_table(by_speed: dict[str, list[dict[str, Any]]]) -> str:
    speeds = sorted({g["rover_speed"] for gs in by_speed.values() for g in gs})
    head = "".join(f"<th>{html.escape(a)}<br>success [95% CI]</th><th>offset median / p95 [m]</th>" for a in by_speed)
    rows = []
    for v in speeds:
        cells = []
        for groups in by_speed.values():
            g = next((g for g in groups if g["rover_speed"] == v), None)
            if g is None:
                cells.append("<td>–</td><td>–</td>")
            else:
                off = g["touchdown_offset_m"]
                cells.append(f"<td>{html.escape(_rate(g))}</td><td>{_f(off['median'])} / {_f(off['p95'])}</td>")
        rows.append(f"<tr><th>{v:g}</th>{''.join(cells)}</tr>")
    return f"<table><tr><th>rover speed [m/s]</th>{head}</tr>{''.join(rows)}</table>"


CSS = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #ccc;padding:4px 8px;text-align:left}
th{background:#f4f4f4}img{max-width:100%;margin:0.5em 0}pre{background:#f8f8f8;padding:0.5em;overflow-x:auto}
.plots{display:flex;flex-wrap:wrap;gap:1em}"""


def write_report(out: Path, rows: list[dict[str, Any]], doc: dict[str, Any], series: dict[str, str]) -> Path:
    """Render OUT/report.html from the rows and the summary document; returns its path.

    `series` maps each arm to its curve (see metrics.batch_summary); plots draw one line per curve.
    """
    import matplotlib

    matplotlib.use("Agg")
    per_arm = _series_rows(rows, series)
    landing_png, n_points = plot_landing_points(per_arm)
    images = [
        ("Touchdown offset CDF", plot_offset_cdf(per_arm)),
        ("Success rate vs rover speed", plot_success_vs_speed(doc["by_speed"])),
        ("Touchdown offset vs rover speed", plot_offset_vs_speed(doc["by_speed"])),
        ("Touchdown points on the board", landing_png),
        ("Time to land", plot_time_to_land(per_arm)),
    ]
    note = "" if n_points else "<p><em>The simulator's summaries carry no deck-frame touchdown point, so no points are drawn.</em></p>"
    imgs = "".join(f'<img alt="{html.escape(t)}" src="data:image/png;base64,{b}">' for t, b in images)
    definition = html.escape(json.dumps(doc.get("batch", {}), indent=2, default=str))
    text = f"""<!doctype html><html><head><meta charset="utf-8"><title>tagland batch report</title>
<style>{CSS}</style></head><body>
<h1>tagland batch report</h1>
<p>{doc['trials']} trials, success {html.escape(_rate(doc))}. tagland {html.escape(__version__)},
generated {html.escape(doc.get('generated_utc', ''))}. Success = landed on the deck; the offset is over every
touchdown (on the deck or not); time to land is over successes.</p>
<h2>Arms side by side</h2>{arms_table(doc['arms'])}
<h2>By rover speed</h2>{speed_table(doc['by_speed'])}
<h2>Plots</h2>{note}<div class="plots">{imgs}</div>
<h2>Batch definition</h2><pre>{definition}</pre>
<p>Every trial: <a href="trials.csv">trials.csv</a>; figures: <a href="summary.json">summary.json</a>.</p>
</body></html>
"""
    path = out / "report.html"
    write_atomic(path, text)
    return path
