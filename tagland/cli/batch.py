"""`tagland batch`: Monte Carlo landings, locally or on a Dask cluster, into OUT/ with a report.

    tagland batch --out runs/paper --trials 200
    tagland batch --out runs/speed --trials 10 --compare profile=linear,table \\
        --compare rover_speed=0.5,1,2,3,4,5 --set controller=paper
    tagland batch --out runs/wind --vary wind=0:5 --vary rover_path=circle,line --scheduler tcp://127.0.0.1:8786

Rerunning the same command with the same --out resumes (finished trials are skipped); a larger
--trials extends the batch.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any, Optional

import typer

# The trial function; None = the simulator (tagland.experiments.execution.simulate_trial). Tests
# put a fast stand-in here; it must be importable by worker processes (a module-level function).
TRIAL_FN = None


def register(app: typer.Typer) -> None:
    app.command("batch")(batch)


def _settings(config: Optional[Path], scenario: Optional[Path], flags: dict[str, Any]):
    from tagland.config import load_toml, validate
    from tagland.config.batch import BatchConfig
    from tagland.config.scenario import ScenarioConfig

    data: dict[str, Any] = load_toml(config) if config else {}
    source = str(config) if config else "flags"
    if scenario:
        from tagland.config.scenario_presets import scenario_source

        base, label = scenario_source(scenario)  # a file, or the name of a shipped preset
        validate(ScenarioConfig, base, label)  # its own errors name its own file
        data["scenario"] = {**base, **data.get("scenario", {})}
    data.update({k: v for k, v in flags.items() if v is not None})
    return validate(BatchConfig, data, source), source


def batch(
    out: Path = typer.Option(..., "--out", "-o", help="Batch directory: trials.csv, summary.json, report.html. Rerun to resume."),
    trials: Optional[int] = typer.Option(None, "--trials", "-n", help="Trials per compare arm [default: 200]."),
    seed: Optional[int] = typer.Option(None, "--seed", help="Base seed [default: 0]."),
    vary: list[str] = typer.Option([], "--vary", metavar="KEY=LO:HI|KEY=A,B", help="Sample a scenario key per trial: KEY=LO:HI (uniform) or KEY=A,B,C (choice). Repeatable."),
    set_: list[str] = typer.Option([], "--set", metavar="KEY=VALUE", help="Fix a scenario key: KEY=VALUE. Repeatable."),
    compare: list[str] = typer.Option([], "--compare", metavar="KEY=A,B", help="Arms side by side: KEY=A,B (e.g. profile=linear,table). Repeatable: cartesian product."),
    scenario: Optional[Path] = typer.Option(None, "--scenario", metavar="FILE.toml|NAME", help="Base scenario: a TOML file (the keys of `tagland sim`) or a preset: realistic, ship, highway, city, faults."),
    config: Optional[Path] = typer.Option(None, "--config", help="Batch TOML ([scenario], [vary], [compare], trials, ...)."),
    workers: Optional[int] = typer.Option(None, "--workers", "-j", help="Local worker processes [default: core count]."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler tcp://HOST:PORT (run there instead of locally)."),
    connect_timeout: Optional[float] = typer.Option(None, "--connect-timeout", help="Seconds to wait for the scheduler [default: 5]."),
    chunk_size: Optional[int] = typer.Option(None, "--chunk-size", help="Trials per task [default: adaptive, ~2 s of work]."),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Progress bar on stderr."),
) -> int:
    """Run Monte Carlo landings of the simulator and write OUT/trials.csv, OUT/summary.json, OUT/report.html."""
    from tagland.experiments import execution, metrics, report, store
    from tagland.experiments.plan import build_plan
    from tagland.output_dir import check_out_dir

    cfg, source = _settings(config, scenario, {
        "trials": trials, "seed": seed, "workers": workers, "scheduler": scheduler,
        "connect_timeout": connect_timeout, "chunk_size": chunk_size,
    })
    plan = build_plan(cfg, vary_flags=vary, compare_flags=compare, set_flags=set_, source=source)
    check_out_dir(out, resume=store.BATCH_JSON)  # before any worker starts (the store checks it again)
    if cfg.scheduler:
        execution.check_scheduler(cfg.scheduler)
    trial_fn = TRIAL_FN or execution.simulate_trial
    all_trials = plan.trials()
    t0 = time.monotonic()
    with execution.open_pool(cfg.workers, cfg.scheduler, cfg.connect_timeout) as pool, store.TrialStore(out, plan) as st:
        if st.repaired:
            print(f"tagland: warning: {st.repaired}", file=sys.stderr)
        if st.code_changed:
            print(f"tagland: warning: {out}: the tagland source changed since this batch began; "
                  "new trials may not be comparable with the ones already there", file=sys.stderr)
        todo = [t for t in all_trials if t.trial_id not in st.done]
        done_before = len(all_trials) - len(todo)
        counts = {"ok": 0, "n": 0}
        ids = {t.trial_id for t in all_trials}
        prior = [r for r in store.read_rows(out) if r["trial_id"] in ids]
        counts["n"] = len(prior)
        counts["ok"] = sum(1 for r in prior if r.get("outcome") == metrics.SUCCESS)
        bar = _Progress(len(all_trials), done_before, counts, enabled=progress)

        def on_result(trial, summary, error, wall, worker):
            row = store.make_row(trial, summary, error, plan, worker)
            if st.append(row):
                counts["n"] += 1
                counts["ok"] += row["outcome"] == metrics.SUCCESS
                bar.advance()

        try:  # `kill` stops like Ctrl-C (cluster schedulers send TERM): see tagland.stop_signals
            with bar:
                stats = execution.run_trials(todo, trial_fn, pool, on_result,
                                             execution.ChunkSizer(cfg.chunk_size, cfg.task_seconds))
        except KeyboardInterrupt:
            held = len({r["trial_id"] for r in store.read_rows(out)} & ids)
            print(f"tagland: interrupted: {out / store.TRIALS_CSV} holds {held}/{len(all_trials)} trials; "
                  "rerun the same command to resume", file=sys.stderr)
            raise typer.Exit(130)
        elapsed = time.monotonic() - t0
        executor = cfg.scheduler or f"local x{pool.slots}"  # (ask the cluster while it is still connected)

    rows = [r for r in store.read_rows(out) if r["trial_id"] in ids]
    arms = [a.label for a in plan.arms]
    series = {a.label: a.series for a in plan.arms}
    summary = metrics.batch_summary(rows, arms, series)
    run_info = {"run": {"elapsed_s": round(elapsed, 3), "trials_planned": len(all_trials),
                        "trials_run": stats.finished, "trials_skipped": done_before,
                        "lost": stats.lost, "executor": executor,
                        "fingerprint": plan.fingerprint()}}
    doc = report.write_summary(out, summary, plan.definition(), run_info)
    path = report.write_report(out, rows, doc, series)
    typer.echo(_headline(out, doc, elapsed, stats.finished) + f"; report {path}")
    if len(arms) > 1:
        for arm, a in doc["arms"].items():
            typer.echo(f"  {arm}: {_arm_line(a)}")
    if stats.lost:
        print(f"tagland: {len(stats.lost)} trials lost to dead workers ({', '.join(stats.lost[:5])}"
              f"{'...' if len(stats.lost) > 5 else ''}); rerun the same command to retry them", file=sys.stderr)
        return 1
    return 0


def _headline(out: Path, doc: dict[str, Any], elapsed: float, ran: int) -> str:
    lo, hi = doc["success_rate_ci95"]
    p95 = doc["touchdown_offset_m"]["p95"]
    rate = "-" if doc["success_rate"] is None else f"{100 * doc['success_rate']:.1f}% [{100 * lo:.1f}, {100 * hi:.1f}]"
    off = "-" if p95 is None else f"{p95:.3f} m"
    return f"{out}: {doc['trials']} trials ({ran} run now in {elapsed:.1f} s), success {rate}, offset p95 {off}"


def _arm_line(a: dict[str, Any]) -> str:
    if not a["trials"]:
        return "no trials"
    lo, hi = a["success_rate_ci95"]
    off, ttl = a["touchdown_offset_m"], a["time_to_land_s"]
    fmt = lambda x, f="{:.3f}": "-" if x is None else f.format(x)  # noqa: E731
    return (f"success {100 * a['success_rate']:.1f}% [{100 * lo:.1f}, {100 * hi:.1f}] ({a['successes']}/{a['trials']}), "
            f"offset median {fmt(off['median'])} p95 {fmt(off['p95'])} m, time to land median {fmt(ttl['median'], '{:.1f}')} s")


class _Progress:
    """rich progress bar on stderr: done/total, success rate so far, ETA. Silent when disabled."""

    def __init__(self, total: int, done: int, counts: dict[str, int], enabled: bool):
        self.counts = counts
        self.enabled = enabled and total > done
        if not self.enabled:
            return
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        self.progress = Progress(
            TextColumn("batch"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[rate]}"),
            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
            console=Console(stderr=True), transient=False,
        )
        self.task = self.progress.add_task("batch", total=total, completed=done, rate=self._rate())

    def _rate(self) -> str:
        n, ok = self.counts["n"], self.counts["ok"]
        return f"success {100 * ok / n:.1f}% ({ok}/{n})" if n else "success -"

    def advance(self) -> None:
        if self.enabled:
            self.progress.update(self.task, advance=1, rate=self._rate())

    def __enter__(self):
        if self.enabled:
            self.progress.start()
        return self

    def __exit__(self, *exc):
        if self.enabled:
            self.progress.stop()
