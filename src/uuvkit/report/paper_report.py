"""The reproduction report: the paper's numbers beside ours, its claims with verdicts, our
choices, the figures and interactive 3-D views.

Everything here reads the results of :func:`uuvkit.experiments.reproduce.reproduce`; nothing
is computed again except the verdicts.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.experiments import paper
from uuvkit.report.document import Verdict
from uuvkit.scene import scene_to_mapping

_ENV_LABEL = {env: f"env {i}" for i, env in enumerate(paper.ENVIRONMENTS, start=1)}
#: "About N iterations": converged by 1.5 N counts as reproduced.
CONVERGENCE_SLACK = 1.5
#: "Settled after about 2 s": position error below SETTLE_ERROR_M for good by 3 s.
SETTLE_TIME_S, SETTLE_ERROR_M = 3.0, 0.05
#: "Nearly straight": the env-1 path within 1 % of the straight line's 9.5 m.
STRAIGHT_TOLERANCE = 0.01


def _row(rows: Sequence[Mapping[str, Any]], **match: Any) -> Mapping[str, Any] | None:
    for row in rows:
        if all(row.get(k) == v for k, v in match.items()):
            return row
    return None


def _finite(values: Any) -> bool:
    try:
        return bool(np.all(np.isfinite(np.asarray(list(values), dtype=float))))
    except (TypeError, ValueError):  # None among them
        return False


#: A claim function's outcome: verdict (True / False / None for no data, or
#: ``Verdict.TIE``), evidence, note.
Outcome = tuple[bool | Verdict | None, dict[str, Any], str]
#: A claim decided by a relative difference below this is a tie (0.5 %), not reproduced or
#: not: run-to-run noise of a few runs is larger.
TIE_BAND = 0.005


def compare(a: float, b: float, band: float = TIE_BAND) -> str:
    """``"lower"``, ``"higher"`` or ``"tie"``: ``a`` against ``b``, a tie when they differ by
    less than ``band`` of the larger magnitude."""
    scale = max(abs(a), abs(b))
    if scale == 0.0 or abs(a - b) < band * scale:
        return "tie"
    return "lower" if a < b else "higher"


def banded(outcomes: Sequence[str]) -> bool | Verdict:
    """One verdict from comparisons that should all be ``"lower"`` (or ``"ok"``): False if
    any went the wrong way, a tie if none did but one is within the band, else True."""
    if any(o in ("higher", "no") for o in outcomes):
        return False
    if "tie" in outcomes:
        return Verdict.TIE
    return True


def variant_label(variant: str) -> str:
    """How the report names the best ICA variant beside a verdict."""
    return f"best ICA variant (ICAOptions.best() = {variant!r})"


def _alternative(outcome: Outcome | None, variant: str | None,
                 main: Outcome | None = None) -> Any:
    """``(label, verdict, evidence, note)`` for :meth:`Report.add_claim`; numbers and a note
    equal to the main outcome's (the same PSO and ABC runs) are left out."""
    if outcome is None or variant is None:
        return None
    verdict, evidence, note = outcome
    if main is not None:
        evidence = {k: v for k, v in evidence.items() if main[1].get(k, _MISSING) != v}
        note = "" if note == main[2] else note
    return (variant_label(variant), verdict, evidence, note)


_MISSING = object()


# --------------------------------------------------------------------------- Table 6
def table6_statement(env: str) -> str:
    """The Table 6 claim for one environment, in words."""
    return (f"ICA has the lowest best and mean cost and the highest PR in {_ENV_LABEL[env]} "
            f"({env})")


def _mean_to_compare(row: Mapping[str, Any]) -> float:
    """A row's mean over its collision-free runs; +inf when every run collided (it found no
    path, which loses to any that did); NaN when unknown."""
    mean = row["mean"]
    if isinstance(mean, float) and math.isnan(mean) and row.get("colliding_runs", 0) and \
            row.get("colliding_runs") == row.get("runs", -1):
        return math.inf
    return float(mean)


def _compare_means(a: float, b: float) -> str:
    if math.isinf(a) or math.isinf(b):
        return "tie" if a == b else ("lower" if a < b else "higher")
    return compare(a, b)


def table6_verdict(rows: Sequence[Mapping[str, Any]], env: str) -> Outcome:
    """Whether ICA's row of ``env`` has a best and a mean cost no higher than PSO's and ABC's
    and a PR no lower (ties count for ICA). No data (None) when a row is missing or a deciding
    value is not finite."""
    got = {a: _row(rows, environment=env, algorithm=a) for a in ("ica", "pso", "abc")}
    present = {a: r for a, r in got.items() if r is not None}
    missing = [a for a in got if a not in present]
    if missing:
        return None, {}, f"no data: no {' and '.join(missing)} runs in {env}"
    ica, others = present["ica"], [present["pso"], present["abc"]]
    evidence: dict[str, Any] = {f"{r['algorithm']} {m}": r[m] for r in (ica, *others)
                                for m in ("best", "mean", "PR")}
    means = {r["algorithm"]: _mean_to_compare(r) for r in (ica, *others)}
    if not _finite([evidence[f"{r['algorithm']} {m}"] for r in (ica, *others)
                    for m in ("best", "PR")]) or any(math.isnan(v) for v in means.values()) \
            or all(math.isinf(v) for v in means.values()):
        return None, evidence, "no data: a deciding value is not finite (NaN)"
    for o, paper_gain in zip(others, paper.PAPER_TABLE6_MEAN_GAIN[env], strict=True):
        if math.isfinite(means["ica"]) and math.isfinite(means[o["algorithm"]]):
            evidence[f"ICA mean below {o['algorithm']} (ours, %)"] = 100 * (
                1 - ica["mean"] / o["mean"])
        evidence[f"ICA mean below {o['algorithm']} (paper, %)"] = paper_gain
    for r in (ica, *others):
        if "colliding_runs" in r:
            evidence[f"{r['algorithm']} colliding runs (left out of the mean)"] = \
                r["colliding_runs"]
    outcomes: dict[str, list[str]] = {
        "best": [compare(ica["best"], o["best"]) for o in others],
        "mean": [_compare_means(means["ica"], means[o["algorithm"]]) for o in others]}
    outcomes["PR"] = ["lower" if ica["PR"] >= o["PR"] else "higher" for o in others]
    def word(v: list[str]) -> str:
        verdict = banded(v)
        return "tie" if verdict is Verdict.TIE else "yes" if verdict else "no"

    return (banded([o for v in outcomes.values() for o in v]), evidence,
            "; ".join(f"{m}: {word(v)}" for m, v in outcomes.items())
            + f" (against PSO and ABC; costs within {TIE_BAND:.1%} are a tie, an equal PR "
              "counts for ICA; means over the collision-free runs)")


def table6_claims(report: Any, rows: Sequence[Mapping[str, Any]], *,
                  variant_rows: Sequence[Mapping[str, Any]] | None = None,
                  variant: str | None = None) -> None:
    """ICA beats PSO and ABC on best, mean and PR in every environment (Table 6 text).

    ``variant_rows`` are Table 6 rows with the ``variant`` ICA's runs in place of the paper's
    (PR against the same PSO and ABC runs); their verdict is shown beside each one.
    """
    for env in paper.ENVIRONMENTS:
        main = table6_verdict(rows, env)
        other = None if variant_rows is None else table6_verdict(variant_rows, env)
        report.add_claim(table6_statement(env), *main[:2], reference="Table 6, section 5",
                         note=main[2], alternative=_alternative(other, variant, main))


# --------------------------------------------------------------------------- Fig. 14
def convergence_verdict(records: Sequence[Mapping[str, Any]], env: str) -> Outcome:
    """Whether the best run of each of ICA, PSO and ABC in ``env`` gets within 0.1 % of its
    final cost by :data:`CONVERGENCE_SLACK` x the paper's iterations
    (:func:`uuvkit.experiments.paper.iterations_to_converge`). No data when an algorithm has
    no run in ``env`` or a history is not finite at its end."""
    from uuvkit.errors import InvalidInputError

    curves = paper.convergence_curves(records, env)
    missing = [a for a in paper.ALGORITHMS if a not in curves]
    if missing:
        return None, {}, f"no data: no {' and '.join(missing)} runs in {env}"
    limit = paper.PAPER_CONVERGENCE[env]
    try:
        reached = {alg: paper.iterations_to_converge(curves[alg]["best"])
                   for alg in paper.ALGORITHMS}
    except InvalidInputError as exc:
        return None, {}, f"no data: {exc}"
    return (all(n <= CONVERGENCE_SLACK * limit for n in reached.values()),
            {f"{alg} best run: iterations to within 0.1 % of its final cost": n
             for alg, n in reached.items()},
            f"reproduced when every best run gets there by {CONVERGENCE_SLACK:g} x {limit}")


def convergence_claims(report: Any, records: Sequence[Mapping[str, Any]], *,
                       variant_records: Sequence[Mapping[str, Any]] | None = None,
                       variant: str | None = None) -> None:
    """All three methods converge within about 100 / 150 / 250 iterations (Fig. 14); beside
    each, the same test with the ``variant`` ICA's runs (``variant_records``, ICA only) in
    place of the paper's."""
    others = [r for r in records if r["params"]["algorithm"] != "ica"]
    for env in paper.ENVIRONMENTS:
        main = convergence_verdict(records, env)
        other = (None if variant_records is None
                 else convergence_verdict([*variant_records, *others], env))
        report.add_claim(
            f"All three methods converge within about {paper.PAPER_CONVERGENCE[env]} "
            f"iterations in {_ENV_LABEL[env]}", *main[:2],
            reference="section 5, Fig. 14", note=main[2],
            alternative=_alternative(other, variant, main))


# --------------------------------------------------------------------------- Fig. 15a
def straight_line_m(env: str = "open-water") -> float:
    """Distance from the start to the goal of a preset scene, m."""
    from uuvkit.scene import preset

    scene = preset(env)
    return float(np.linalg.norm(np.asarray(scene.goal, dtype=float)
                                - np.asarray(scene.start, dtype=float)))


def path_verdict(table6_rows: Sequence[Mapping[str, Any]], knots: Mapping[str, Any]) -> Outcome:
    """Whether the env-1 path (the best ICA run's, ``knots["open-water"]``) is within
    :data:`STRAIGHT_TOLERANCE` of the straight line from start to goal; the ICA row of
    ``table6_rows`` adds the mean length and collision-free fraction over all its runs."""
    from uuvkit.planning.spline import SplinePath

    straight = straight_line_m("open-water")
    if "open-water" not in knots:
        return None, {}, "no data: no env-1 path"
    length = SplinePath(np.asarray(knots["open-water"], dtype=float)).length
    evidence: dict[str, Any] = {"best ICA path length (m)": length, "straight line (m)": straight}
    row = _row(table6_rows, environment="open-water", algorithm="ica")
    if row is not None:
        evidence["mean ICA path length over its runs (m)"] = row["mean_length_m"]
        evidence["collision-free ICA runs (fraction)"] = row["collision_free_fraction"]
    return (length <= straight * (1 + STRAIGHT_TOLERANCE), evidence,
            f"reproduced when within {STRAIGHT_TOLERANCE:.0%} of {straight:.4g} m")


def path_claims(report: Any, table6_rows: Sequence[Mapping[str, Any]],
                knots: Mapping[str, Any], *,
                variant_rows: Sequence[Mapping[str, Any]] | None = None,
                variant_knots: Mapping[str, Any] | None = None,
                variant: str | None = None) -> None:
    """The env-1 path is nearly the straight line (Fig. 15a); beside it, the ``variant``
    ICA's best path (``variant_knots``, ``variant_rows``)."""
    main = path_verdict(table6_rows, knots)
    other = (None if variant_knots is None
             else path_verdict(variant_rows or [], variant_knots))
    report.add_claim("The env-1 path is almost the straight line from start to goal",
                     *main[:2], reference="Fig. 15a", note=main[2],
                     alternative=_alternative(other, variant, main))


# --------------------------------------------------------------------------- Table 7
def settling_time(series: Mapping[str, Any], threshold: float = SETTLE_ERROR_M) -> float:
    """First sample time from which the position error stays below ``threshold`` (m) to the
    end of the run, s: 0 if it never reaches it, ``inf`` if it is not below at the last
    sample (it never settles)."""
    t = np.asarray(series["t"], dtype=float)
    err = np.linalg.norm(np.asarray(series["desired"], dtype=float)[:, :3]
                         - np.asarray(series["states"], dtype=float)[:, :3], axis=1)
    above = np.nonzero(~(err < threshold))[0]  # NaN counts as above
    if above.size == 0:
        return 0.0
    if above[-1] == t.size - 1:
        return math.inf
    return float(t[above[-1] + 1])


def ordering_verdict(rows: Sequence[Mapping[str, Any]], env: str, metric: str) -> Outcome:
    """Whether IT2FLC < T1FLC < PID in ``metric`` (strictly: a tie is not reproduced) in
    ``env``. No data when a controller's row is missing or a value is not finite. For J,
    the evidence adds the paper's J, each one's share from the first second and J after
    it, and the note says whether the ordering holds without the first second."""
    got = {c: _row(rows, environment=env, controller=c) for c in paper.CONTROLLERS}
    present = {c: r for c, r in got.items() if r is not None}
    missing = [c for c in got if c not in present]
    if missing:
        return None, {}, f"no data: no {' and '.join(missing)} run in {env}"
    values = {c: r[metric] for c, r in present.items()}
    label = _METRIC_LABEL.get(metric, metric)
    evidence: dict[str, Any] = {f"{c} {label}": v for c, v in values.items()}
    if not _finite(values.values()):
        return None, evidence, "no data: a deciding value is not finite (NaN)"
    steps = [compare(values["it2"], values["t1"]), compare(values["t1"], values["pid"])]
    ok = banded(steps)
    note = (f"IT2FLC vs T1FLC: {steps[0]}, T1FLC vs PID: {steps[1]} (a tie: within "
            f"{TIE_BAND:.1%})")
    if metric == "J":
        i = paper.ENVIRONMENTS.index(env) if env in paper.ENVIRONMENTS else None
        if i is not None:
            evidence.update({f"{c} J (paper)": paper.PAPER_TABLE7[c][i]
                             for c in paper.CONTROLLERS})
        shares = {c: r.get("J_first_second_share") for c, r in present.items()}
        firsts = {c: r.get("J_first_second") for c, r in present.items()}
        if _finite(shares.values()) and _finite(firsts.values()):
            later = {c: values[c] - firsts[c] for c in paper.CONTROLLERS}
            evidence.update({f"{c} share of J from the first second": shares[c]
                             for c in paper.CONTROLLERS})
            evidence.update({f"{c} J after the first second": later[c]
                             for c in paper.CONTROLLERS})
            holds = later["it2"] < later["t1"] < later["pid"]
            note += ("; the ordering " + ("also holds" if holds else "does not hold")
                     + " without the first second" + ("" if holds == (ok is True) else
                                                      ": the start transient decides it"))
    return ok, evidence, note


_METRIC_LABEL = {"J": "J", "mean_abs_thrust_N": "force (mean |thrust|, N)"}


def table7_claims(report: Any, rows: Sequence[Mapping[str, Any]],
                  records: Sequence[Mapping[str, Any]]) -> None:
    """IT2FLC < T1FLC < PID in J and in force, and settling in about 2 s (Table 7, Figs. 16-21)."""
    for metric, label, where in (("J", "J", "Table 7"),
                                 ("mean_abs_thrust_N", "force (mean |thrust|)", "Figs. 17-21")):
        for env in paper.ENVIRONMENTS:
            verdict, evidence, note = ordering_verdict(rows, env, metric)
            report.add_claim(f"IT2FLC < T1FLC < PID in {label} in {_ENV_LABEL[env]}", verdict,
                             evidence, reference=where, note=note)
    verdict, evidence, note = settling_verdict(records)
    report.add_claim("Control signals settle after about 2 s", verdict, evidence,
                     reference="section 5, Figs. 16, 18, 20", note=note)


def settling_verdict(records: Sequence[Mapping[str, Any]]) -> Outcome:
    """Whether every Table 7 run's position error is below :data:`SETTLE_ERROR_M` for good by
    :data:`SETTLE_TIME_S` (:func:`settling_time`); no data without runs."""
    times = {}
    for r in records:
        if r.get("status") == "ok":
            name = f"{_ENV_LABEL.get(r['params']['scene'], r['params']['scene'])} " \
                   f"{r['params']['controller']}"
            times[name] = settling_time(r["result"]["series"])
    note = (f"settled: position error below {SETTLE_ERROR_M * 100:g} cm for good; reproduced "
            f"when by {SETTLE_TIME_S:g} s")
    if not times:
        return None, {}, "no data: no tracking runs"
    return (all(t <= SETTLE_TIME_S for t in times.values()),
            {f"{k}: settling time (s)": v for k, v in times.items()}, note)


# --------------------------------------------------------------------------- Table 4
def table4_claims(report: Any, rows: Sequence[Mapping[str, Any]]) -> None:
    """Tuning lowers J for every family; T1FLC and IT2FLC end far below PID (Table 4).

    A family without a row, or with a J that is not finite, has no data; the ordering needs
    all three and is strict (a tie is not reproduced).
    """
    by = {r["controller"]: r for r in rows}
    for name in paper.CONTROLLERS:
        statement = f"Nelder-Mead lowers J of the {name} controller"
        row = by.get(name)
        if row is None:
            report.add_claim(statement, None, reference="Table 4, Fig. 13",
                             note=f"no data: no tuning run of {name}")
            continue
        evidence = {"initial J": row["initial_J"], "optimal J": row["optimal_J"],
                    "reduction (%)": row["reduction_pct"],
                    "paper reduction (%)": row["paper_reduction_pct"]}
        finite = _finite([row["initial_J"], row["optimal_J"]])
        report.add_claim(statement, row["optimal_J"] < row["initial_J"] if finite else None,
                         evidence, reference="Table 4, Fig. 13",
                         note="" if finite else "no data: a J is not finite (NaN)")
    statement = "Optimal J: IT2FLC < T1FLC < PID (paper: 70 % and 68 % below PID)"
    if not set(paper.CONTROLLERS) <= set(by):
        missing = [c for c in paper.CONTROLLERS if c not in by]
        report.add_claim(statement, None, reference="Table 4",
                         note=f"no data: no tuning run of {' and '.join(missing)}")
        return
    optimal = {c: by[c]["optimal_J"] for c in paper.CONTROLLERS}
    if not _finite(optimal.values()):
        report.add_claim(statement, None, {f"{c} optimal J": v for c, v in optimal.items()},
                         reference="Table 4", note="no data: a J is not finite (NaN)")
        return
    evidence = {f"{c} optimal J below PID's (%)": 100 * (1 - optimal[c] / optimal["pid"])
                for c in ("t1", "it2")}
    evidence.update({"t1 (paper, %)": 68.0, "it2 (paper, %)": 70.0})
    report.add_claim(statement, optimal["it2"] < optimal["t1"] < optimal["pid"], evidence,
                     reference="Table 4")


# --------------------------------------------------------------------------- choices
def _ica_text(options: Any) -> str:
    revolution = ("no revolution" if options.revolution_rate == 0 else
                  f"revolution {options.revolution_rate:g} damped by "
                  f"{options.revolution_damping:g} per decade")
    return (f"{options.countries} countries, {options.imperialists} imperialists, beta "
            f"{options.beta:g}, gamma {options.gamma:.4f} rad, zeta {options.zeta:g}, "
            f"normalisation {options.normalisation}, power margin {options.power_margin:g}, "
            f"competition probability {options.competition_probability:g}, uniting threshold "
            f"{options.uniting_threshold:g}, {revolution}")


def _first_params(records: Sequence[Mapping[str, Any]], **match: Any) -> Mapping[str, Any] | None:
    for r in records:
        if all(r["params"].get(k) == v for k, v in match.items()):
            params: Mapping[str, Any] = r["params"]
            return params
    return None


def add_choices(report: Any, results: Mapping[str, Any]) -> None:
    """Every choice we made where the paper is silent, with the value the run used: read from
    the stored parameters of its records (Table 6's options, Table 4's tuning setup, Table 7's
    tracking settings and vehicle), never from the library's defaults."""
    from uuvkit.scene import preset

    records6 = (results.get("table6") or {}).get("records", [])
    envs = paper._ordered({r["params"]["scene"] for r in records6}, paper.ENVIRONMENTS)
    bounds = {env: (list(preset(env).bounds_min), list(preset(env).bounds_max)) for env in envs}
    for group in _grouped(bounds):
        lo, hi = bounds[group[0]]
        where = ("all environments" if len(group) == len(bounds)
                 else ", ".join(_ENV_LABEL.get(e, e) for e in group))
        report.add_choice(f"search bounds of the control points ({where})",
                          f"min {lo}, max {hi} m",
                          "The paper gives none; the box holds every path of Fig. 15 and the "
                          "detours around the env-3 disk below y = -7 m and z = -18.5 m.")
    runs: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for r in records6:
        runs.setdefault((r["params"]["scene"], r["params"]["algorithm"]), []).append(r)
    if runs:
        first = records6[0]["params"]
        sizes = sorted({len(v) for v in runs.values()})
        report.add_choice("runs and iterations (Table 6)",
                          f"{'/'.join(map(str, sizes))} runs x {first['iterations']} iterations "
                          "per environment and algorithm",
                          "The paper's 25 runs of 1000 iterations, unless this run was smaller.")
    ica = _first_params(records6, algorithm="ica")
    if ica is not None:
        report.add_choice("ICA parameters (Table 5 is lost)",
                          _ica_text(paper.stored_options(ica)),
                          "The paper's operators (eq. 71-81) as written, with the usual "
                          "defaults; these decide the verdicts (docs/optimizers.md).")
    variant_records = (results.get("ica_variant") or {}).get("records", [])
    if variant_records:
        params = variant_records[0]["params"]
        report.add_choice(f"ICA variant shown beside the ICA verdicts: {params['variant']!r}",
                          _ica_text(paper.stored_options(params)),
                          "ICAOptions.best(): the variant that kept the imperialistic "
                          "competition alive under the 10^10 penalty and did best in env 2 and "
                          "env 3 (docs/optimizers.md); run at the same budget and shown beside "
                          "each ICA verdict, which it does not change.")
    pso = _first_params(records6, algorithm="pso")
    if pso is not None:
        o = paper.stored_options(pso)
        c1, c2 = o.coefficients()
        weight = (f"inertia {o.inertia_start:g} -> {o.inertia_end:g}" if o.variant == "inertia"
                  else f"constriction chi = {o.constriction:g}")
        report.add_choice("PSO parameters", f"{o.particles} particles, {weight}, c1 = {c1:g}, "
                          f"c2 = {c2:g}, velocity clamp {o.velocity_clamp:g} of the range",
                          "Kennedy and Eberhart's PSO with a linearly decreasing inertia weight."
                          if o.variant == "inertia" else "Clerc's constriction PSO.")
    abc = _first_params(records6, algorithm="abc")
    if abc is not None:
        o = paper.stored_options(abc)
        d = 3 * int(abc.get("control_points", paper.DEFAULT_CONTROL_POINTS))
        limit = (f"limit SN x d = {o.trial_limit(d)}" if o.limit is None
                 else f"limit {o.trial_limit(d)}")
        report.add_choice("ABC parameters", f"{o.food_sources} food sources "
                          f"({2 * o.food_sources} bees), {limit}",
                          "Karaboga's ABC; about the same evaluations per iteration as ICA.")
    if records6:
        first = records6[0]["params"]
        samples = first.get("samples", paper.DEFAULT_SAMPLES)
        points = first.get("control_points", paper.DEFAULT_CONTROL_POINTS)
        report.add_choice("samples of the path cost (nop) and control points (n)",
                          f"{samples} and {points}",
                          "The paper's n = 5; nop is not stated (eq. 65 needs one).")
    report.add_choice("PR tolerance", f"{paper.PR_TOLERANCE:.0%} of the best cost of the "
                      "environment over all algorithms", "Our reading of section 5.")
    records4 = (results.get("table4") or {}).get("records", [])
    setups = [r["result"].get("document", {}).get("setup") for r in records4]
    if setups and setups[0] is not None:
        for key, value in setups[0].items():
            report.add_choice(f"tuning: {key}", value, "The paper gives neither P, Q, T_s nor "
                              "the reference; see uuvkit.simulation.tuning and "
                              "uuvkit.guidance.tuning.")
    records7 = (results.get("table7") or {}).get("records", [])
    if records7:
        _tracking_choices(report, {**paper.table7_settings(), **records7[0]["params"]})


def _tracking_choices(report: Any, params: Mapping[str, Any]) -> None:
    from uuvkit import vehicle

    sample_time, substeps = float(params["sample_time"]), int(params["substeps"])
    report.add_choice("controller sample time and integrator",
                      f"{1 / sample_time:g} Hz (T_c = {sample_time:g} s), zero-order hold, "
                      f"RK4 with dt = {sample_time / substeps:g} s",
                      "Not stated in the paper (Simulink); halving the step changes J by "
                      "< 0.5 % (tested).")
    speed = float(params["speed"])
    report.add_choice("cruise speed V_d", f"{speed:g} m/s",
                      "The paper's value (section 5)." if speed == 0.2 else
                      "The paper's is 0.2 m/s (section 5); this run's setting.")
    report.add_choice("largest yaw rate of the guidance", f"{float(params['max_yaw_rate']):g} "
                      "rad/s (a rate limiter on yaw_d)",
                      "The paper gives none; eq. 69 alone asks for 13 rad/s at a near-cusp, "
                      "which no jet can produce (uuvkit.guidance.path).")
    model = vehicle.preset(params["vehicle"])
    thrusters = model.params.thrusters
    limits = sorted({v for t in thrusters for v in (t.max_forward_thrust, t.max_reverse_thrust)})
    report.add_choice(f"jet thrust limit ({model.params.name})",
                      " / ".join(f"{v:g}" for v in limits) + " N per jet, saturation scaling "
                      "the whole thrust vector",
                      "An assumption: the paper gives no limit; a micro water jet of this size "
                      "delivers a few newtons (vehicle file, docs/vehicle.md).")
    held = bool(params.get("anti_windup", True))
    report.add_choice("PID integral at the thrust limits",
                      "held (conditional integration)" if held else "plain (integrates on)",
                      "Not in the paper. Held: the integral stops while a jet is at its limit "
                      "and the error would drive it further (Astrom & Hagglund 2006, sec. "
                      "3.5; docs/controllers.md); the fuzzy controllers have no integral. "
                      "The verdicts with it on and off: docs/reproduction.md.")
    report.add_choice("controller output", "tau in N (surge, sway, heave) and N m (roll, "
                      "pitch, yaw), allocated to the jets with unit channel gains",
                      "Eq. 37-38 with unit gains: the achieved wrench equals tau when the "
                      "jets can give it (docs/controllers.md).")
    rear = next((t for t in thrusters if t.name == "ZR"), None)
    if rear is not None:
        report.add_choice("rear vertical jet position x_TzR", f"{rear.position[0]:g} m",
                          "Table 3 prints +0.11, which makes pitch uncontrollable; eq. 38 with "
                          "Mr = 0.5 needs -0.11.")


def _grouped(values: Mapping[str, Any]) -> list[list[str]]:
    """Keys grouped by equal value, in order of first appearance."""
    groups: list[list[str]] = []
    for key, value in values.items():
        for group in groups:
            if values[group[0]] == value:
                group.append(key)
                break
        else:
            groups.append([key])
    return groups


def build_report(results: Mapping[str, Any], out: Path, *, command: str) -> Any:
    """Draw the figures of a reproduction (:mod:`uuvkit.report.experiment_figures`) into its
    step folders, then write ``report.html`` and ``report.md`` into ``out`` from its results."""
    from uuvkit.report.document import Report
    from uuvkit.report.environment import environment_info
    from uuvkit.report.experiment_figures import reproduction_figures
    from uuvkit.report.view3d import scene_figure
    from uuvkit.scene import preset

    reproduction_figures(results, Path(out))
    settings = results["settings"]
    report = Report("uuvkit: reproduction of Zakeri et al. (2016)", introduction=(
        "Path planning with a spline whose control points ICA, PSO or ABC place (Table 6, "
        "Figs. 14-15), Nelder-Mead tuning of PID, T1FLC and IT2FLC (Table 4, Fig. 13), and "
        "closed-loop tracking of the planned paths by the 6-DOF mUUV-WJ-1 (Table 7, Figs. "
        f"16-21). Sizes: {settings['runs']} runs x {settings['iterations']} iterations per "
        f"optimiser and environment, {settings['evaluations']} Nelder-Mead evaluations per "
        f"controller{' (--quick)' if settings['quick'] else ''}. J depends on choices the "
        "paper does not state (P, Q, the tuning reference), so our J values are on our own "
        "scale; orderings and reductions are what can be compared."))
    t4, t6, t7 = results["table4"]["rows"], results["table6"]["rows"], results["table7"]["rows"]
    report.add_table("Table 4: J before and after tuning", [
        {"controller": r["controller"], "initial_J": r["initial_J"], "optimal_J": r["optimal_J"],
         "reduction_pct": r["reduction_pct"]} for r in t4],
        paper={c: {"initial_J": v[0], "optimal_J": v[1],
                   "reduction_pct": 100 * (1 - v[1] / v[0])}
               for c, v in paper.PAPER_TABLE4.items()}, key="controller",
        caption="The paper's J and ours are on different scales (P, Q and the reference are "
                "not in the paper).")
    root = Path(out)
    report.add_table("Table 6: path cost per environment and optimiser",
                     root / "table6" / "table6.csv",
                     caption="The extracted paper lost Table 6's numbers; its text gives the "
                             "mean-cost gaps compared in the claims below.")
    j_rows = []
    for c in paper.CONTROLLERS:
        row: dict[str, Any] = {"controller": c}
        for env in paper.ENVIRONMENTS:
            match = _row(t7, environment=env, controller=c)
            row[f"J_{_ENV_LABEL[env].replace(' ', '')}"] = match["J"] if match else None
        j_rows.append(row)
    report.add_table("Table 7: J of each controller on each path", j_rows,
                     paper={c: {f"J_env{i + 1}": v[i] for i in range(3)}
                            for c, v in paper.PAPER_TABLE7.items()}, key="controller")
    report.add_table("Table 7: the start transient and the thrust used", [
        {"environment": r["environment"], "controller": r["controller"], "J": r["J"],
         "J_first_second_share": r.get("J_first_second_share"),
         "max_abs_thrust_N": r.get("max_abs_thrust_N"),
         "saturated_fraction": r.get("saturated_fraction"),
         "peak_yaw_rate_demand_rad_s": r.get("peak_yaw_rate_demand_rad_s")} for r in t7],
        caption="J_first_second_share: the share of J accumulated in the first second; when "
                "it is large, a start transient decides the ordering of Table 7. "
                "max_abs_thrust_N: the largest jet force; saturated_fraction: the fraction of "
                "samples with a jet at its limit; peak_yaw_rate_demand_rad_s: the largest "
                "yaw rate the guidance asked for.")
    report.add_table("Tracking errors and forces", root / "table7" / "table7.csv")

    variant_done = results.get("ica_variant")
    variant = variant_done.get("variant") if variant_done else None
    variant_records = variant_done["records"] if variant_done else None
    variant_rows = variant_knots = None
    if variant_records:
        others = [r for r in results["table6"]["records"] if r["params"]["algorithm"] != "ica"]
        variant_rows = paper.table6_rows([*variant_records, *others])
        variant_knots = {}
        for env in paper.ENVIRONMENTS:
            try:
                variant_knots[env] = paper.best_knots(variant_records, env)
            except ValueError:
                continue
        report.add_table(f"Table 6 with the best ICA variant ({variant!r}) in place of the "
                         "paper's ICA", variant_rows,
                         caption="The same PSO and ABC runs; PR against the best cost of this "
                                 "table. The verdicts use the paper's ICA (Table 6 above).")
    table4_claims(report, t4)
    table6_claims(report, t6, variant_rows=variant_rows, variant=variant)
    convergence_claims(report, results["table6"]["records"], variant_records=variant_records,
                       variant=variant)
    path_claims(report, t6, results["knots"], variant_rows=variant_rows,
                variant_knots=variant_knots, variant=variant)
    table7_claims(report, t7, results["table7"]["records"])
    add_choices(report, results)
    if results.get("robustness") is not None and (root / "robustness").is_dir():
        from uuvkit.report.robustness import robustness_section

        robustness_section(report, root / "robustness")
    if results.get("optimizer_study") is not None:
        from uuvkit.report.optimizer_study import add_optimizer_study

        add_optimizer_study(report, results["optimizer_study"], root / "optimizers")

    for name, caption in (("table4/tuning.png", "Fig. 13: Nelder-Mead tuning"),
                          ("table6/convergence.png", "Fig. 14: convergence"),
                          ("table6/empires.png", "Beside Fig. 14: ICA's empires per decade")):
        if (root / name).exists():
            report.add_figure(root / name, title=caption)
    for i in (1, 2, 3):
        for stem, caption in ((f"fig15_env{i}", f"Fig. 15: paths in env {i}"),
                              (f"signals_env{i}", f"env {i}: desired and tracked signals"),
                              (f"thrusts_env{i}", f"env {i}: jet forces")):
            if (root / "table7" / f"{stem}.png").exists():
                report.add_figure(root / "table7" / f"{stem}.png", title=caption)

    for env in paper.ENVIRONMENTS:
        scene = scene_to_mapping(preset(env))
        paths = {}
        for alg in paper.ALGORITHMS:
            try:
                from uuvkit.planning.spline import SplinePath

                knots = paper.best_knots(results["table6"]["records"], env, alg)
                paths[f"{alg} best path"] = SplinePath(np.asarray(knots)).resample(0.05)
            except ValueError:
                continue
        trajectories = {f"{r['params']['controller']} trajectory":
                        np.asarray(r["result"]["series"]["states"])[:, :3]
                        for r in results["table7"]["records"]
                        if r.get("status") == "ok" and r["params"]["scene"] == env}
        report.add_view(scene_figure(scene, paths=paths, trajectories=trajectories,
                                     title=f"{_ENV_LABEL[env]}: {env}"),
                        title=f"{_ENV_LABEL[env]} ({env}): planned paths and trajectories")
    report.set_provenance(command, seeds={"master seed": results["execution"]["seed"]},
                          environment=environment_info())
    report.write_html(root / "report.html")
    report.write_markdown(root / "report.md")
    return report
