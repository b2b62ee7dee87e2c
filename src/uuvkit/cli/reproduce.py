"""`uuvkit reproduce`: the whole paper in one command, with an HTML report."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

import click

from uuvkit.cli.options import execution_options, make_execution, out_option, positive_int


@click.command("reproduce")
@click.option("--quick", is_flag=True, help="The same pipeline with fewer runs and evaluations "
              "(about 2 minutes on 2 cores).")
@click.option("--runs", type=int, default=None,
              help="Runs per environment and optimiser (default 25; 5 with --quick).")
@click.option("--anti-windup/--no-anti-windup", default=True, show_default=True,
              help="Hold the PID's integral while the thrusters are at their limits "
                   "(docs/controllers.md); --no-anti-windup: the plain integral, to compare "
                   "the verdicts (docs/reproduction.md).")
@execution_options
@out_option("results/reproduce")
def reproduce(quick: bool, runs: int | None, anti_windup: bool, workers: int | None,
              scheduler: str | None, seed: int, force: bool, out: Path) -> None:
    """Tune, plan and track as the paper does, then write report.html and report.md."""
    from uuvkit.experiments.reproduce import ReproduceSettings
    from uuvkit.experiments.reproduce import reproduce as run_all
    from uuvkit.io import check_output_dir, prepare_output_dir
    from uuvkit.report.paper_report import build_report

    positive_int("--runs", runs)
    check_output_dir(out, "reproduce", force=force)
    settings = ReproduceSettings.quick_settings(runs, anti_windup=anti_windup) if quick \
        else ReproduceSettings(runs=runs or 25, anti_windup=anti_windup)
    execution = make_execution(workers, scheduler, seed, force)
    prepare_output_dir(out, "reproduce", force=force)
    results = run_all(out, settings, execution, log=lambda m: click.echo(m, err=True))
    command = "uuvkit " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] \
        else "uuvkit reproduce"
    report = build_report(results, out, command=command)
    counts = report.verdict_counts()
    click.echo("claims: " + ", ".join(f"{n} {getattr(v, 'value', v)}" for v, n in counts.items()))
    click.echo(f"written: {out / 'report.html'}, {out / 'report.md'} "
               f"({results['wall_time_s']:.0f} s)")
