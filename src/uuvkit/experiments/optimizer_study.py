"""Is ICA really the best? A tuned, equal-budget, statistically tested optimiser study (issue 18).

Two experiments through the one runner (:func:`uuvkit.experiments.run_experiment`):

1. **Tuning** (``<out>/tuning``): one run per contender x cost. Each tunes the contender's
   parameters with optuna's seeded TPE sampler over its documented search space
   (:data:`CONTENDERS`), the same number of trials and the same evaluation budget per trial
   for every contender, on *training* seeds in every environment. A trial's score is the mean
   over the training instances of ``log(cost)`` (the log keeps one collision, +10^10 under the
   paper's cost, from drowning every other difference). The first trial is the library's
   default, so tuning never reports a setting worse than the default on the training set.
2. **Evaluation** (``<out>/evaluation``): every contender at its tuned setting on *held-out*
   seeds (disjoint from the training seeds) in every environment under both costs, one run per
   seed at the largest budget; the best-so-far history gives the result at every smaller
   budget. Seed ``i`` is the same for every contender (paired blocks).

Rows per environment x cost x budget x contender: best, mean, median, worst, PR (within 10 %
of the best any contender reached there), the fraction certified collision-free
(:func:`uuvkit.planning.result.check_path`), and the mean Friedman rank. Verdicts: Friedman
across contenders, Wilcoxon signed-rank on paired seeds of ICA against each PSO variant and
ABC with Holm's correction, and Vargha-Delaney A12 (:mod:`uuvkit.experiments.statistics`).

Run functions are top level (worker processes import them); the numbers do not depend on the
number of workers. The report section is :mod:`uuvkit.report.optimizer_study`'s.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.errors import InvalidInputError, ParameterError
from uuvkit.experiments import statistics as st

#: The paper's three environments (scene presets).
PAPER_ENVIRONMENTS = ("env1", "env2", "env3")
#: The generated example scenes of real water (``uuvkit scenes``): a seabed ridge (ESRI ASCII
#: grid) and a harbour (lat/lon NetCDF seabed, pilings and a hull as meshes).
EXAMPLE_ENVIRONMENTS = ("ridge-crossing", "harbour")
#: Every environment the study knows.
ENVIRONMENTS = PAPER_ENVIRONMENTS + EXAMPLE_ENVIRONMENTS
#: The default: the paper's three and the ridge crossing. The harbour's cost runs about 40x
#: slower per evaluation (meshes and a lat/lon seabed: ~30 k paths/s against ~1 M/s), which would
#: put the default study far past its 30-minute budget; ask for it with ``--environments``.
DEFAULT_ENVIRONMENTS = PAPER_ENVIRONMENTS + ("ridge-crossing",)
#: ``paper``: eq. 63-67 with the 10^10 collision penalty; ``graded``: robust mode's graded cost.
COSTS = ("paper", "graded")
#: The paper's claim is about these: ICA against PSO and ABC.
RIVALS = ("pso-inertia", "pso-constriction", "abc")
#: PR counts runs within this fraction of the best cost at that budget (as Table 6).
PR_TOLERANCE = 0.10
#: Family-wise significance level of the verdicts.
ALPHA = 0.05
#: Points of the anytime grid (log-spaced evaluations).
GRID_POINTS = 40
#: The format tag of the tuned-settings file.
TUNED_FORMAT = "uuvkit-tuned-optimizers"


@dataclass(frozen=True, kw_only=True)
class Parameter:
    """One tuned parameter and its search space.

    Attributes
    ----------
    name
        The name optuna sees (an options field, or a derived quantity such as
        ``imperialist_share``).
    kind
        ``"int"``, ``"float"`` or ``"categorical"``.
    low, high
        The range (int and float), inclusive.
    log
        Sample on a log scale.
    choices
        The values of a categorical parameter.
    default
        The value of the library's default options (the first, enqueued, trial).
    why
        Why this range.
    """

    name: str
    kind: str
    low: float = 0.0
    high: float = 0.0
    log: bool = False
    choices: tuple[str, ...] = ()
    default: Any = None
    why: str = ""

    def suggest(self, trial: Any) -> Any:
        """Draw this parameter from an optuna trial."""
        if self.kind == "int":
            return trial.suggest_int(self.name, int(self.low), int(self.high), log=self.log)
        if self.kind == "float":
            return trial.suggest_float(self.name, self.low, self.high, log=self.log)
        return trial.suggest_categorical(self.name, list(self.choices))

    def describe(self) -> str:
        """The search space in words."""
        if self.kind == "categorical":
            return "{" + ", ".join(self.choices) + "}"
        scale = " (log)" if self.log else ""
        return f"[{self.low:g}, {self.high:g}]{scale}"


def _ica_base(name: str) -> Callable[[], Any]:
    def build() -> Any:
        from uuvkit.optimize import ICAOptions

        return ICAOptions.variant(name)

    return build


def _ica_apply(base: Any, values: Mapping[str, Any]) -> Any:
    countries = int(values.get("countries", base.countries))
    share = float(values.get("imperialist_share", base.imperialists / base.countries))
    imperialists = int(min(countries - 1, max(1, round(share * countries))))
    fields = {k: v for k, v in values.items() if k not in ("countries", "imperialist_share")}
    return replace(base, countries=countries, imperialists=imperialists, **fields)


def _plain_apply(base: Any, values: Mapping[str, Any]) -> Any:
    return replace(base, **dict(values))


_POP = "population: evaluations per iteration; 10-200 spans small fast swarms to the paper's 100"
_ICA_SPACE = (
    Parameter(name="countries", kind="int", low=20, high=200, log=True, default=100, why=_POP),
    Parameter(name="imperialist_share", kind="float", low=0.03, high=0.3, default=0.1,
              why="N_imp / N_pop: from 3 % (Atashpaz-Gargari's 8 of 200) to 30 %"),
    Parameter(name="beta", kind="float", low=1.0, high=4.0, default=2.0,
              why="assimilation, eq. 75: the paper asks beta > 1"),
    Parameter(name="gamma", kind="float", low=0.0, high=1.2, default=math.pi / 4,
              why="deviation angle, eq. 75, rad: 0 to about 70 degrees"),
    Parameter(name="zeta", kind="float", low=0.0, high=0.5, default=0.1,
              why="colonies' weight in the empire's cost, eq. 76: 'smaller than one'"),
)
_REVOLUTION = Parameter(name="revolution_rate", kind="float", low=0.0, high=0.6, default=0.3,
                        why="share of colonies re-drawn each decade (original code: 0.3)")
_PSO_COMMON = (
    Parameter(name="particles", kind="int", low=10, high=200, log=True, default=100, why=_POP),
    Parameter(name="velocity_clamp", kind="float", low=0.02, high=0.5, log=True, default=0.2,
              why="largest speed per dimension, fraction of the bounds' range"),
)


def _pso_space(own: tuple[Parameter, ...], *, low: float, default: float,
               source: str) -> tuple[Parameter, ...]:
    """PSO's space: particles, the variant's own parameters, c1 and c2 in ``[low, 2.5]``,
    the velocity clamp."""
    c1, c2 = (Parameter(name=name, kind="float", low=low, high=2.5, default=default,
                        why=f"{symbol} ({source}: {default:g})")
              for name, symbol in (("cognitive", "c1"), ("social", "c2")))
    return (_PSO_COMMON[0], *own, c1, c2, _PSO_COMMON[1])


@dataclass(frozen=True, kw_only=True)
class Contender:
    """One algorithm at one family of settings, with its search space.

    Attributes
    ----------
    name
        The contender's name in tables (``"ica-paper"``, ``"pso-inertia"``, ...).
    algorithm
        Its registry name in :data:`uuvkit.optimize.ALGORITHMS`.
    title
        In words.
    space
        The tuned parameters (:class:`Parameter`).
    base
        Builds the untuned options.
    apply
        ``apply(base, values) -> options``: the options of one set of tuned values.
    """

    name: str
    algorithm: str
    title: str
    space: tuple[Parameter, ...]
    base: Callable[[], Any]
    apply: Callable[[Any, Mapping[str, Any]], Any] = _plain_apply

    def options(self, values: Mapping[str, Any] | None = None) -> Any:
        """The options for tuned ``values`` (None: the untuned defaults)."""
        base = self.base()
        return base if not values else self.apply(base, values)

    def defaults(self) -> dict[str, Any]:
        """The default value of each tuned parameter (the first trial)."""
        return {p.name: p.default for p in self.space}


def _options_of(cls_path: str, **fields: Any) -> Callable[[], Any]:
    def build() -> Any:
        from uuvkit import optimize

        return getattr(optimize, cls_path)(**fields)

    return build


#: Every contender of the study by name: the paper's ICA and its variants, PSO in both forms,
#: ABC, CMA-ES and DE, each with its documented search space.
CONTENDERS: dict[str, Contender] = {c.name: c for c in (
    Contender(name="ica-paper", algorithm="ica", title="ICA as the paper writes it (eq. 71-81)",
              space=_ICA_SPACE, base=_ica_base("paper"), apply=_ica_apply),
    Contender(name="ica-rank", algorithm="ica", title="ICA, rank normalisation of eq. 72/77",
              space=_ICA_SPACE, base=_ica_base("rank"), apply=_ica_apply),
    Contender(name="ica-log", algorithm="ica", title="ICA, log normalisation of eq. 72/77",
              space=_ICA_SPACE, base=_ica_base("log"), apply=_ica_apply),
    Contender(name="ica-revolution", algorithm="ica", title="ICA with the original revolution",
              space=(*_ICA_SPACE, _REVOLUTION), base=_ica_base("revolution"),
              apply=_ica_apply),
    Contender(name="ica-original", algorithm="ica", title="ICA, Atashpaz-Gargari's code",
              space=(*_ICA_SPACE[:4], _REVOLUTION,
                     Parameter(name="competition_probability", kind="float", low=0.05, high=1.0,
                               default=0.11, why="original code: 0.11; the paper: 1")),
              base=_ica_base("original"), apply=_ica_apply),
    Contender(name="pso-inertia", algorithm="pso", title="PSO, inertia weight (Shi-Eberhart)",
              space=_pso_space((
                  Parameter(name="inertia_start", kind="float", low=0.4, high=1.2,
                            default=0.9, why="first inertia weight (classic 0.9)"),
                  Parameter(name="inertia_end", kind="float", low=0.0, high=0.8,
                            default=0.4, why="last inertia weight (classic 0.4)")),
                  low=0.5, default=2.0, source="classic"),
              base=_options_of("PSOOptions", variant="inertia")),
    Contender(name="pso-constriction", algorithm="pso", title="PSO, constriction (Clerc)",
              space=_pso_space((
                  Parameter(name="constriction", kind="float", low=0.4, high=0.95,
                            default=0.7298, why="chi (Clerc: 0.7298)"),),
                  low=1.0, default=2.05, source="Clerc"),
              base=_options_of("PSOOptions", variant="constriction")),
    Contender(name="abc", algorithm="abc", title="artificial bee colony (Karaboga)",
              space=(Parameter(name="food_sources", kind="int", low=5, high=100, log=True,
                               default=50, why="SN = employed = onlooker bees"),
                     Parameter(name="limit", kind="int", low=5, high=1000, log=True,
                               default=750, why="abandonment limit (Karaboga-Akay: SN d)")),
              base=_options_of("ABCOptions")),
    Contender(name="cmaes", algorithm="cmaes", title="IPOP-CMA-ES (baseline)",
              space=(Parameter(name="population_size", kind="int", low=6, high=120, log=True,
                               default=12, why="lambda (cma's default 4 + 3 ln d = 12)"),
                     Parameter(name="sigma0", kind="float", low=0.05, high=0.6, default=0.3,
                               why="initial step, fraction of the range")),
              base=_options_of("CMAESOptions")),
    Contender(name="de", algorithm="de", title="differential evolution (baseline)",
              space=(Parameter(name="population", kind="int", low=10, high=150, log=True,
                               default=100, why=_POP),
                     Parameter(name="strategy", kind="categorical",
                               choices=("best1bin", "rand1bin", "currenttobest1bin",
                                        "randtobest1bin"), default="best1bin",
                               why="scipy's common strategies"),
                     Parameter(name="mutation", kind="float", low=0.2, high=1.2, default=0.75,
                               why="F (default: dithered in [0.5, 1]; the first trial: 0.75)"),
                     Parameter(name="recombination", kind="float", low=0.05, high=1.0,
                               default=0.7, why="CR (scipy: 0.7)")),
              base=_options_of("DEOptions")),
)}


def contender(name: str) -> Contender:
    """The contender ``name``; a ParameterError naming the choices if there is none."""
    if name not in CONTENDERS:
        raise ParameterError(f"unknown contender {name!r}; choose one of "
                             f"{', '.join(CONTENDERS)}", field="contenders")
    return CONTENDERS[name]


# --------------------------------------------------------------------------- sizes
@dataclass(frozen=True, kw_only=True)
class StudySize:
    """How big the study is.

    Attributes
    ----------
    runs
        Held-out seeds per environment x cost x contender.
    budgets
        Evaluation budgets the results are read at (ascending); one run of the largest.
    tuning_trials
        TPE trials per contender and cost.
    tuning_evaluations
        Evaluation budget of each training run of a trial.
    training_seeds
        Training seeds per environment in each trial.
    environments, costs, contenders
        What to run.
    """

    runs: int = 10
    budgets: tuple[int, ...] = (5_000, 20_000, 100_000)
    tuning_trials: int = 20
    tuning_evaluations: int = 10_000
    training_seeds: int = 1
    environments: tuple[str, ...] = DEFAULT_ENVIRONMENTS
    costs: tuple[str, ...] = COSTS
    contenders: tuple[str, ...] = tuple(CONTENDERS)

    def __post_init__(self) -> None:
        for name in ("runs", "tuning_trials", "tuning_evaluations", "training_seeds"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ParameterError(f"must be an integer >= 1, got {value!r}", field=name)
        if not self.budgets or any(int(b) < 1 for b in self.budgets):
            raise ParameterError(f"must be integers >= 1, got {self.budgets!r}",
                                 field="budgets")
        object.__setattr__(self, "budgets", tuple(sorted({int(b) for b in self.budgets})))
        for name in self.contenders:
            contender(name)
        for cost in self.costs:
            if cost not in COSTS:
                raise ParameterError(f"unknown cost {cost!r}; choose one of "
                                     f"{', '.join(COSTS)}", field="costs")
        for env in self.environments:
            if env not in ENVIRONMENTS:
                raise ParameterError(f"unknown environment {env!r}; choose one of "
                                     f"{', '.join(ENVIRONMENTS)}", field="environments")

    @classmethod
    def quick(cls, **overrides: Any) -> StudySize:
        """The ``--quick`` size: a few minutes on 2 cores."""
        values: dict[str, Any] = {"runs": 5, "budgets": (1_000, 3_000, 10_000),
                                  "tuning_trials": 6, "tuning_evaluations": 2_000}
        values.update(overrides)
        return cls(**values)


def seeds(master_seed: int, count: int, *, training: bool) -> list[int]:
    """``count`` seeds of the training (``training=True``) or held-out set; the two sets of
    one master seed are disjoint (held-out seeds equal to a training seed are skipped)."""
    def draw(which: int, n: int) -> list[int]:
        state = np.random.SeedSequence([int(master_seed), which]).generate_state(n, np.uint32)
        return [int(s) for s in state]

    train = draw(0, count if training else 64)
    if training:
        return train
    taken = set(train)
    out: list[int] = []
    extra = count
    while len(out) < count:
        out = [s for s in draw(1, extra) if s not in taken][:count]
        extra += 8
    return out


# --------------------------------------------------------------------------- objectives
@functools.lru_cache(maxsize=16)
def objective(env: str, cost: str) -> tuple[Any, tuple[Any, Any], Any]:
    """``(fun, bounds, scene)`` of one environment under one cost (cached per process)."""
    from uuvkit.planning import PaperCost
    from uuvkit.planning.graded import GradedCost, PlanningField
    from uuvkit.scene import resolve_scene

    scene = resolve_scene(env)  # a preset or a generated example scene
    paper = PaperCost(scene, n_control_points=5)
    if cost == "paper":
        return paper, paper.bounds, scene
    if cost == "graded":
        return (GradedCost(field=PlanningField(scene, 0.0), n_control_points=5), paper.bounds,
                scene)
    raise ParameterError(f"unknown cost {cost!r}; choose one of {', '.join(COSTS)}",
                         field="cost")


def run_once(env: str, cost: str, algorithm: str, options: Any, evaluations: int,
             seed: int, callback: Any = None) -> Any:
    """One optimiser run of ``evaluations`` evaluations; its OptimizeResult."""
    from uuvkit.optimize import Budget, lookup

    fun, bounds, _ = objective(env, cost)
    return lookup(algorithm).run(fun, bounds, options=options,
                                 budget=Budget(max_evaluations=int(evaluations)), seed=seed,
                                 callback=callback)


# --------------------------------------------------------------------------- tuning
def tuning_params(size: StudySize, master_seed: int) -> list[dict[str, Any]]:
    """One tuning run per cost x contender (the training seeds stored in the parameters)."""
    training = seeds(master_seed, size.training_seeds, training=True)
    return [{"contender": name, "cost": cost, "trials": size.tuning_trials,
             "evaluations": size.tuning_evaluations, "environments": list(size.environments),
             "training_seeds": training}
            for cost in size.costs for name in size.contenders]


def tune(name: str | Contender, score: Callable[[Any], float], *, trials: int,
         seed: int) -> dict[str, Any]:
    """Tune contender ``name`` (a name of :data:`CONTENDERS` or a :class:`Contender`) with
    optuna's seeded TPE sampler: ``score(options)`` is minimised over ``trials`` trials, the
    first being the defaults.

    Returns ``values`` (the best trial's parameters), ``options`` (the options they give, a
    dict), ``score``, ``default_score`` and ``scores`` (per trial, in order).
    """
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    entry = name if isinstance(name, Contender) else contender(name)
    sampler = optuna.samplers.TPESampler(seed=int(seed) % 2**32,
                                         n_startup_trials=max(1, min(10, trials // 3)))
    study = optuna.create_study(direction="minimize", sampler=sampler)
    study.enqueue_trial(entry.defaults())

    def run_trial(trial: Any) -> float:
        values = {p.name: p.suggest(trial) for p in entry.space}
        return float(score(entry.options(values)))

    study.optimize(run_trial, n_trials=int(trials), n_jobs=1, show_progress_bar=False)
    best = study.best_trial
    return {"values": dict(best.params), "options": asdict(entry.options(best.params)),
            "score": _number(best.value), "default_score": _number(study.trials[0].value),
            "scores": [_number(t.value) for t in study.trials]}


def tuning_run(params: Mapping[str, Any], seed: int, index: int) -> dict[str, Any]:
    """Tune one contender under one cost on the training seeds of every environment."""
    entry = contender(params["contender"])

    def score(options: Any) -> float:
        logs = [math.log(run_once(env, params["cost"], entry.algorithm, options,
                                  params["evaluations"], s).fun)
                for env in params["environments"] for s in params["training_seeds"]]
        return float(np.mean(logs))

    return tune(entry.name, score, trials=int(params["trials"]), seed=seed)


def tuned_document(records: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The tuned-settings file from the tuning records: every contender's options per cost,
    and per cost and algorithm the contender ``uuvkit plan --tuned`` uses (the one with the
    lowest training score)."""
    settings: dict[str, dict[str, Any]] = {}
    chosen: dict[str, dict[str, str]] = {}
    scores: dict[tuple[str, str], float] = {}
    for r in records:
        if r.get("status") != "ok":
            continue
        p, res = r["params"], r["result"]
        entry = contender(p["contender"])
        settings.setdefault(p["cost"], {})[entry.name] = {
            "algorithm": entry.algorithm, "options": res["options"], "values": res["values"],
            "training_score": res["score"], "default_training_score": res["default_score"]}
        key = (p["cost"], entry.algorithm)
        if key not in scores or res["score"] < scores[key]:
            scores[key] = res["score"]
            chosen.setdefault(p["cost"], {})[entry.algorithm] = entry.name
    return {"format": TUNED_FORMAT, "version": 1, "settings": settings, "chosen": chosen}


def tuned_options(document: Mapping[str, Any], algorithm: str, cost: str = "paper",
                  name: str | None = None) -> Any:
    """The options object of a tuned-settings document for ``algorithm`` under ``cost``
    (``name``: that contender; None: the document's choice for the algorithm).

    Raises
    ------
    InvalidInputError
        Not a tuned-settings document, or nothing tuned for that algorithm and cost.
    """
    from uuvkit.optimize import lookup

    if not isinstance(document, Mapping) or document.get("format") != TUNED_FORMAT:
        raise InvalidInputError(f"not a tuned-settings file (format {TUNED_FORMAT!r})",
                                field="tuned")
    settings = document.get("settings", {}).get(cost, {})
    if name is None:
        name = document.get("chosen", {}).get(cost, {}).get(algorithm)
    if name is None or name not in settings:
        raise InvalidInputError(f"holds no tuned setting of {algorithm} for the {cost} cost",
                                field="tuned")
    entry = settings[name]
    if entry["algorithm"] != algorithm:
        raise InvalidInputError(f"{name} is tuned for {entry['algorithm']}, not {algorithm}",
                                field="tuned")
    options = dict(entry["options"])
    if isinstance(options.get("mutation"), list):
        options["mutation"] = tuple(options["mutation"])
    return lookup(algorithm).options(**options)


def load_tuned(path: str | Path, algorithm: str, cost: str = "paper") -> Any:
    """:func:`tuned_options` of the tuned-settings file at ``path``."""
    from uuvkit.io import read_json

    return tuned_options(read_json(path), algorithm, cost)


# --------------------------------------------------------------------------- evaluation
def grid(budgets: Sequence[int]) -> list[int]:
    """The anytime grid: :data:`GRID_POINTS` log-spaced evaluation counts up to the largest
    budget, with every budget on it."""
    top = max(budgets)
    points = np.unique(np.round(np.geomspace(min(100, top), top, GRID_POINTS)).astype(int))
    return sorted({*points.tolist(), *(int(b) for b in budgets)})


def evaluation_params(size: StudySize, master_seed: int,
                      tuned: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One run per environment x cost x contender x held-out seed, with the tuned options."""
    held_out = seeds(master_seed, size.runs, training=False)
    out = []
    for env in size.environments:
        for cost in size.costs:
            for name in size.contenders:
                options = tuned["settings"][cost][name]["options"]
                for block, s in enumerate(held_out):
                    out.append({"environment": env, "cost": cost, "contender": name,
                                "algorithm": contender(name).algorithm, "options": options,
                                "budgets": list(size.budgets), "block": block, "seed": s})
    return out


def evaluation_run(params: Mapping[str, Any], seed: int, index: int) -> dict[str, Any]:
    """One contender on one held-out seed: the result at each budget (cost, certified
    collision-free) and the best-so-far on the anytime grid. The seed is the stored
    held-out seed (the same for every contender of a block), not the runner's."""
    from uuvkit.optimize import lookup
    from uuvkit.planning.result import check_path

    budgets = [int(b) for b in params["budgets"]]
    options = dict(params["options"])
    if isinstance(options.get("mutation"), list):
        options["mutation"] = tuple(options["mutation"])
    algorithm = params["algorithm"]
    at: dict[int, tuple[int, Any]] = {}

    def watch(progress: Any) -> None:
        for b in budgets:
            if progress.nfev <= b:
                at[b] = (progress.nfev, progress.x)

    result = run_once(params["environment"], params["cost"], algorithm,
                      lookup(algorithm).options(**options), max(budgets), int(params["seed"]),
                      callback=watch)
    fun, _, scene = objective(params["environment"], params["cost"])
    at[max(budgets)] = (result.nfev, result.x)
    per_budget = []
    for b in budgets:
        if b not in at:
            per_budget.append({"budget": b, "cost": math.nan, "collision_free": False,
                               "nfev": 0})
            continue
        nfev, x = at[b]
        knots = np.vstack([scene.start, np.asarray(x).reshape(-1, 3), scene.goal])
        per_budget.append({"budget": b, "cost": float(fun(np.asarray(x)[None])[0]),
                           "collision_free": check_path(scene, knots).collision_free,
                           "nfev": int(nfev)})
    curve = st.best_so_far_at(result.nfev_history, result.history, grid(budgets))
    return {"budgets": per_budget, "grid": grid(budgets), "curve": curve.tolist(),
            "fun": result.fun, "nfev": result.nfev, "wall_time_s": result.wall_time_s}


# --------------------------------------------------------------------------- tables
def _number(value: Any) -> float:
    """A stored number (None: a non-finite value JSON could not hold) as a float."""
    return math.nan if value is None else float(value)


def _cells(records: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str], list[Any]]:
    cells: dict[tuple[str, str], list[Any]] = {}
    for r in records:
        if r.get("status") == "ok":
            cells.setdefault((r["params"]["environment"], r["params"]["cost"]), []).append(r)
    return cells


def paired_costs(records: Sequence[Mapping[str, Any]], env: str, cost: str,
                 budget: int) -> dict[str, np.ndarray]:
    """Contender -> costs at ``budget`` over the blocks every contender finished, in block
    order (the paired samples of the tests)."""
    by: dict[str, dict[int, float]] = {}
    for r in records:
        p = r["params"]
        if r.get("status") != "ok" or p["environment"] != env or p["cost"] != cost:
            continue
        entry = next(x for x in r["result"]["budgets"] if x["budget"] == budget)
        by.setdefault(p["contender"], {})[int(p["block"])] = _number(entry["cost"])
    common = sorted(set.intersection(*(set(v) for v in by.values()))) if by else []
    out = {}
    for name in [c for c in CONTENDERS if c in by]:
        values = np.array([by[name][b] for b in common], dtype=float)
        if values.size and np.isfinite(values).all():
            out[name] = values
    return out


def result_rows(records: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per environment x cost x budget x contender: runs, best, mean, median, worst, PR,
    collision-free fraction and mean Friedman rank."""
    rows = []
    for (env, cost), rs in _cells(records).items():
        budgets = sorted({x["budget"] for r in rs for x in r["result"]["budgets"]})
        for budget in budgets:
            paired = paired_costs(rs, env, cost, budget)
            ranks = st.friedman(paired).mean_ranks if len(paired) >= 3 and \
                len(next(iter(paired.values()))) >= 2 else {}
            every = [_number(x["cost"]) for r in rs for x in r["result"]["budgets"]
                     if x["budget"] == budget and math.isfinite(_number(x["cost"]))]
            if not every:
                continue
            best_any = min(every)
            for name in [c for c in CONTENDERS if any(r["params"]["contender"] == c
                                                      for r in rs)]:
                entries = [x for r in rs if r["params"]["contender"] == name
                           for x in r["result"]["budgets"] if x["budget"] == budget]
                costs = np.array([_number(x["cost"]) for x in entries], dtype=float)
                finite = costs[np.isfinite(costs)]
                if not finite.size:
                    continue
                rows.append({"environment": env, "cost": cost, "budget": budget,
                             "contender": name, "runs": len(entries), **st.summary(finite),
                             "PR": float(np.mean(costs <= best_any + PR_TOLERANCE
                                                 * abs(best_any))),
                             "collision_free": float(np.mean([x["collision_free"]
                                                              for x in entries])),
                             "mean_rank": ranks.get(name, math.nan)})
    return rows


def ica_champion(tuned: Mapping[str, Any], cost: str,
                 contenders: Sequence[str]) -> str | None:
    """The ICA contender the study pits against PSO and ABC under ``cost``: the tuned-settings
    file's choice for ICA (lowest training score: chosen on training seeds, not the test)."""
    name = tuned.get("chosen", {}).get(cost, {}).get("ica")
    if name in contenders:
        return str(name)
    return next((c for c in contenders if c.startswith("ica")), None)


def verdict_rows(records: Sequence[Mapping[str, Any]], tuned: Mapping[str, Any], *,
                 alpha: float = ALPHA) -> list[dict[str, Any]]:
    """Per environment x cost x budget: Friedman's p-value across contenders, and for the
    paper's ICA and the tuned-best ICA variant against each of :data:`RIVALS`, the
    Holm-corrected Wilcoxon p-value and A12 (probability that ICA's cost is lower), with the
    verdict: ``ICA beats PSO and ABC`` only if every such comparison favours ICA."""
    rows = []
    for (env, cost), rs in _cells(records).items():
        budgets = sorted({x["budget"] for r in rs for x in r["result"]["budgets"]})
        for budget in budgets:
            paired = paired_costs(rs, env, cost, budget)
            n = len(next(iter(paired.values()))) if paired else 0
            fried = st.friedman(paired) if len(paired) >= 3 and n >= 2 else None
            champion = ica_champion(tuned, cost, list(paired))
            icas = [c for c in dict.fromkeys(("ica-paper", champion)) if c in paired]
            rivals = [c for c in RIVALS if c in paired]
            pairs = [(i, r) for i in icas for r in rivals]
            comparisons = st.compare_pairs(paired, pairs, alpha=alpha) if pairs and n >= 2 \
                else []
            for ica in icas:
                mine = [c for c in comparisons if c.first == ica]
                wins = [c.second for c in mine if c.significant and c.better == ica]
                loses = [c.second for c in mine if c.significant and c.better == c.second]
                beats = bool(mine) and len(wins) == len(mine)
                row: dict[str, Any] = {
                    "environment": env, "cost": cost, "budget": budget, "ica": ica,
                    "blocks": n, "friedman_p": fried.pvalue if fried else math.nan,
                    "verdict": "ICA beats PSO and ABC" if beats
                    else _verdict(wins, loses, [c.second for c in mine]),
                    "beats_all": beats}
                for c in mine:
                    row[f"p_holm_{c.second}"] = c.pvalue_holm
                    row[f"A12_{c.second}"] = c.a12
                rows.append(row)
    return rows


def _verdict(wins: Sequence[str], loses: Sequence[str], rivals: Sequence[str]) -> str:
    """``ICA beats X; loses to Y; no significant difference to Z`` (parts left out if empty)."""
    ties = [r for r in rivals if r not in wins and r not in loses]
    if not wins and not loses:
        return "no significant difference"
    parts = [f"{word} {', '.join(names)}" for word, names in
             (("beats", wins), ("loses to", loses), ("no significant difference to", ties))
             if names]
    return "ICA " + "; ".join(parts)


# --------------------------------------------------------------------------- the study
def run_optimizer_study(out: Path, *, size: StudySize, execution: Any) -> dict[str, Any]:
    """Tune, evaluate and test into ``out``: ``tuning/``, ``tuned.json``, ``evaluation/``,
    ``results.csv``/``.md`` and ``verdicts.csv``/``.md``.

    ``execution`` is a :class:`uuvkit.experiments.paper_runs.Execution` (workers, scheduler,
    master seed, force). Returns ``size``, ``tuned`` (the file's content), ``rows``,
    ``verdicts``, ``records`` (evaluation), ``tuning`` (tuning records) and ``failed``.
    """
    from uuvkit.experiments.tables import write_table
    from uuvkit.io import atomic_write_json

    out = Path(out)
    tuning = execution.run("optimizers-tuning", tuning_run,
                           tuning_params(size, execution.seed), out / "tuning")
    tuned = tuned_document(tuning.records)
    missing = [(p["cost"], p["contender"]) for p in tuning_params(size, execution.seed)
               if p["contender"] not in tuned["settings"].get(p["cost"], {})]
    if missing:
        from uuvkit.errors import UuvkitError

        raise UuvkitError(f"tuning failed for {missing[0][1]} under the {missing[0][0]} cost; "
                          "see its record in tuning/runs", source=str(out / "tuning"))
    atomic_write_json(out / "tuned.json", tuned)
    evaluation = execution.run("optimizers", evaluation_run,
                               evaluation_params(size, execution.seed, tuned),
                               out / "evaluation")
    records = [r for r in evaluation.records if r.get("status") == "ok"]
    rows = result_rows(records)
    verdicts = verdict_rows(records, tuned)
    write_table(rows, out, "results", title="Tuned optimisers at equal budgets",
                note=f"{size.runs} held-out seeds; PR: within {PR_TOLERANCE:.0%} of the best "
                     "cost any contender reached at that budget.")
    write_table(verdicts, out, "verdicts", title="Does ICA beat PSO and ABC?",
                note=f"Wilcoxon signed-rank on paired seeds, Holm-corrected at {ALPHA}; "
                     "A12 = P(ICA's cost < rival's).")
    return {"size": asdict(size), "seed": execution.seed, "tuned": tuned, "rows": rows,
            "verdicts": verdicts, "records": records,
            "tuning": [r for r in tuning.records if r.get("status") == "ok"],
            "failed": tuning.failed + evaluation.failed}


def anytime_curves(records: Sequence[Mapping[str, Any]], env: str, cost: str,
                   targets: int = 20) -> dict[str, Any]:
    """The anytime ECDF of each contender in one environment x cost: ``grid`` (evaluations),
    ``targets`` (log-spaced between the best and the median first-grid-point cost of all
    runs) and ``ecdf`` by contender."""
    rs = [r for r in records if r.get("status") == "ok" and r["params"]["environment"] == env
          and r["params"]["cost"] == cost]
    if not rs:
        return {"grid": [], "targets": [], "ecdf": {}}
    points = rs[0]["result"]["grid"]
    curves = {name: np.array([r["result"]["curve"] for r in rs
                              if r["params"]["contender"] == name], dtype=float)
              for name in CONTENDERS if any(r["params"]["contender"] == name for r in rs)}
    every = np.concatenate([c.reshape(-1) for c in curves.values()])
    finite = every[np.isfinite(every)]
    start = np.concatenate([c[:, 0] for c in curves.values()])
    start = start[np.isfinite(start)]
    worst = float(np.median(start)) if start.size else float(finite.max())
    goals = st.log_targets(float(finite.min()), max(worst, float(finite.min())), targets)
    return {"grid": points, "targets": goals.tolist(),
            "ecdf": {n: st.ecdf_of_targets(c, goals).tolist() for n, c in curves.items()}}
