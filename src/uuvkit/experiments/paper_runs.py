"""Run the paper's experiments into a folder and write their tables.

Shared by ``uuvkit experiment ...`` and ``uuvkit reproduce``; every run goes through
:func:`uuvkit.experiments.run_experiment` (parallel, distributed, resumable). Each function
returns its rows and records; the figures drawn from them are :mod:`uuvkit.report`'s
(:mod:`uuvkit.report.experiment_figures`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uuvkit.experiments import paper
from uuvkit.experiments.tables import write_table


@dataclass(frozen=True, kw_only=True)
class Execution:
    """Where and how runs execute (the runner's options).

    Attributes
    ----------
    workers
        Local processes (None: every core).
    scheduler
        Dask scheduler address, or None for local.
    seed
        Master seed every run's seed derives from.
    force
        Accept a folder holding a different parameter set.
    progress
        Show a progress display on a terminal.
    """

    workers: int | None = None
    scheduler: str | None = None
    seed: int = 0
    force: bool = False
    progress: bool = True

    def run(self, experiment: str, fn: Any, params: list[dict[str, Any]], out: Path) -> Any:
        from uuvkit.experiments import run_experiment

        return run_experiment(experiment, fn, params, out_dir=out, master_seed=self.seed,
                              workers=self.workers, scheduler=self.scheduler, force=self.force,
                              progress=self.progress)


def _runs_csv(result: Any, out: Path) -> None:
    from uuvkit.experiments import records_table, table_csv
    from uuvkit.io import atomic_write_text

    atomic_write_text(out / "runs.csv", table_csv(records_table(result.records)))


def run_table6(out: Path, *, runs: int, iterations: int, population: int | None,
               execution: Execution, algorithms: Sequence[str] = paper.ALGORITHMS,
               variant: str | None = None) -> dict[str, Any]:
    """Table 6 into ``out``; returns rows and records (Fig. 14 is drawn from the records).

    ``algorithms`` and the ICA ``variant`` (None: the paper's) choose the runs; the best ICA
    variant's runs of the report are this with ``algorithms=("ica",)``.
    """
    params = paper.table6_params(runs=runs, iterations=iterations, population=population,
                                 algorithms=algorithms, variant=variant)
    experiment = "table6" if variant is None else f"table6-ica-{variant}"
    result = execution.run(experiment, paper.table6_run, params, out)
    records = [r for r in result.records if r.get("status") == "ok"]
    _runs_csv(result, out)
    rows = paper.table6_rows(records)
    which = "" if variant is None else f" (ICA variant {variant!r})"
    write_table(rows, out, "table6", title=f"Table 6: path cost of each optimiser{which}",
                note=f"{runs} seeded runs of {iterations} iterations per environment and "
                     f"algorithm; PR = fraction of runs within {paper.PR_TOLERANCE:.0%} of the "
                     "best cost any algorithm of this table found in that environment.")
    return {"rows": rows, "records": records, "failed": result.failed, "variant": variant}


def run_table4(out: Path, *, evaluations: int, execution: Execution,
               anti_windup: bool = True) -> dict[str, Any]:
    """Table 4 into ``out``: tune every controller family (Fig. 13 is drawn from the
    records); ``anti_windup`` False tunes with the PID's plain integral."""
    from uuvkit.io import atomic_write_json

    params = [{"controller": c, "evaluations": evaluations, "anti_windup": anti_windup}
              for c in paper.CONTROLLERS]
    result = execution.run("table4", paper.table4_run, params, out)
    records = [r for r in result.records if r.get("status") == "ok"]
    _runs_csv(result, out)
    for r in records:
        atomic_write_json(out / "params" / f"{r['params']['controller']}.json",
                          r["result"]["document"])
    rows = paper.table4_rows(records)
    write_table(rows, out, "table4", title="Table 4: J before and after Nelder-Mead")
    return {"rows": rows, "records": records, "failed": result.failed,
            "params": {r["params"]["controller"]: r["result"]["document"]["params"]
                       for r in records}}


def run_table7(out: Path, *, knots: dict[str, Any], controller_params: dict[str, Any] | None,
               execution: Execution, settings: dict[str, Any] | None = None) -> dict[str, Any]:
    """Table 7 into ``out``: every controller on every environment's path (Figs. 15-21 are
    drawn from the records and the knots); ``settings`` as
    :func:`uuvkit.experiments.paper.table7_settings` gives them (None: its defaults)."""
    tracking = paper.table7_settings() if settings is None else dict(settings)
    params = [{"scene": env, "controller": c, "knots": knots[env],
               "controller_params": (controller_params or {}).get(c), **tracking}
              for env in knots for c in paper.CONTROLLERS]
    result = execution.run("table7", paper.table7_run, params, out)
    records = [r for r in result.records if r.get("status") == "ok"]
    _runs_csv(result, out)
    rows = paper.table7_rows(records)
    write_table(rows, out, "table7", title="Table 7: J of each controller on each path",
                note="J_first_second_share: the share of J accumulated in the first second "
                     "(a start transient); max_abs_thrust_N and saturated_fraction: the "
                     "largest jet force and the fraction of samples with a jet at its limit.")
    return {"rows": rows, "records": records, "failed": result.failed}
