"""`uuvkit reproduce`: the paper end to end (Tables 4, 6, 7; Figs. 13-21) into one folder.

Steps, each an experiment of the one runner in its own subfolder (so a rerun reuses them):
``table4/`` tunes the three controllers; ``table6/`` runs ICA, PSO and ABC in the three
environments; ``ica-variant/`` runs the best ICA variant (:meth:`uuvkit.optimize.ICAOptions.best`)
at the same budget, which the report shows beside the verdicts on ICA (the verdicts use the
paper's ICA); the best ICA run of each environment is its path (Fig. 15); ``table7/`` tracks
each path with each tuned controller; ``optimizers/`` is the optimiser study of
:mod:`uuvkit.experiments.optimizer_study` at a reduced size (tuned contenders, held-out seeds,
tests), whose section "Does ICA beat PSO and ABC?" the report carries (the full-size study is
``uuvkit experiment optimizers``). The report is built from these folders alone.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from uuvkit.experiments import paper
from uuvkit.experiments.optimizer_study import StudySize
from uuvkit.experiments.paper_runs import Execution, run_table4, run_table6, run_table7
from uuvkit.guidance.path import DEFAULT_SPEED
from uuvkit.optimize import BEST_ICA_VARIANT


@dataclass(frozen=True, kw_only=True)
class ReproduceSettings:
    """Sizes of the reproduction.

    Attributes
    ----------
    runs
        Seeded runs per environment and optimiser (Table 6; the paper's 25).
    iterations
        Optimiser iterations per run (the paper's 1000).
    evaluations
        Nelder-Mead evaluations per controller (Table 4; the paper's 1000).
    robustness_runs
        Draws of the Monte-Carlo robustness study (current, model error, sensor noise) on the
        env-2 path; the paper has none: this tests its claim that the IT2FLC is more robust.
    quick
        True for the ``--quick`` sizes.
    population
        Population of every optimiser (ICA countries, PSO particles, ABC twice the food
        sources); None: each one's default (100).
    speed
        Cruise speed V_d of Table 7's tracking, m/s (the paper's 0.2).
    ica_variant
        The ICA variant run beside the paper's (a name of :data:`uuvkit.optimize.ICA_VARIANTS`;
        default :data:`uuvkit.optimize.BEST_ICA_VARIANT`), or None for none.
    optimizer_study
        Run the optimiser study (at :func:`study_size`) and report it; False: leave it out.
    anti_windup
        Hold the PID's integral while the thrusters are at their limits (conditional
        integration, docs/controllers.md) in Table 4's tuning, Table 7's tracking and the
        robustness study; False: the plain integral (how the verdicts were before it:
        docs/reproduction.md lists what changes). The optimiser runs do not simulate.
    """

    runs: int = 25
    iterations: int = 1000
    evaluations: int = 1000
    robustness_runs: int = 50
    quick: bool = False
    population: int | None = None
    speed: float = DEFAULT_SPEED
    ica_variant: str | None = BEST_ICA_VARIANT
    optimizer_study: bool = True
    anti_windup: bool = True

    def __post_init__(self) -> None:
        from uuvkit import validation
        from uuvkit.errors import ParameterError

        validation.boolean(self.anti_windup, "anti_windup", ParameterError)

    def study_size(self) -> StudySize:
        """The optimiser study's size in a reproduction: ``StudySize.quick()`` (5 held-out
        seeds, budgets 1k/3k/10k, 6 TPE trials), or smaller still for ``--quick``."""
        if not self.quick:
            return StudySize.quick()
        return StudySize.quick(runs=3, budgets=(1_000, 3_000), tuning_trials=3,
                               tuning_evaluations=1_000)

    @classmethod
    def quick_settings(cls, runs: int | None = None, *,
                       anti_windup: bool = True) -> ReproduceSettings:
        """The ``--quick`` sizes: the same pipeline, small enough for 2 minutes on 2 cores."""
        return cls(runs=runs or 5, iterations=300, evaluations=150, robustness_runs=10,
                   quick=True, anti_windup=anti_windup)


def reproduce(out: Path, settings: ReproduceSettings, execution: Execution,
              *, log: Any = print) -> dict[str, Any]:
    """Run every experiment of the paper into ``out`` and return what the report needs."""
    started = time.perf_counter()
    timings: dict[str, float] = {}

    def step(name: str, fn: Any, **kwargs: Any) -> Any:
        log(f"[{name}] ...")
        t0 = time.perf_counter()
        result = fn(out / name, execution=execution, **kwargs)
        timings[name] = time.perf_counter() - t0
        log(f"[{name}] done in {timings[name]:.1f} s")
        return result

    table4 = step("table4", run_table4, evaluations=settings.evaluations,
                  anti_windup=settings.anti_windup)
    table6 = step("table6", run_table6, runs=settings.runs, iterations=settings.iterations,
                  population=settings.population)
    variant = None
    if settings.ica_variant is not None:
        variant = step("ica-variant", run_table6, runs=settings.runs,
                       iterations=settings.iterations, population=settings.population,
                       algorithms=("ica",), variant=settings.ica_variant)
    knots = {env: paper.best_knots(table6["records"], env) for env in paper.ENVIRONMENTS}
    table7 = step("table7", run_table7, knots=knots, controller_params=table4["params"],
                  settings=paper.table7_settings(speed=settings.speed,
                                                 anti_windup=settings.anti_windup))
    study = None
    if settings.optimizer_study:
        from uuvkit.experiments.optimizer_study import run_optimizer_study

        study = step("optimizers", run_optimizer_study, size=settings.study_size())
    robustness = None
    if settings.robustness_runs > 0:
        from uuvkit.experiments.robustness import RobustnessSetup, run_robustness

        robustness = step("robustness", run_robustness,
                          setup=RobustnessSetup(runs=settings.robustness_runs,
                                                anti_windup=settings.anti_windup),
                          knots=knots["two-cylinders"])
    return {"settings": asdict(settings), "execution": asdict(execution),
            "table4": table4, "table6": table6, "ica_variant": variant, "table7": table7,
            "knots": knots,
            "robustness": robustness, "optimizer_study": study,
            "timings": timings, "wall_time_s": time.perf_counter() - started}
