"""The report of the optimiser study (issue 18): "Does ICA beat PSO and ABC?"

Drawn from what :func:`uuvkit.experiments.optimizer_study.run_optimizer_study` returns (rows,
verdicts, records, tuned settings): per environment, cost and budget a claim with its verdict,
p-values and effect sizes; the tuned settings; the anytime ECDF and the performance profiles.
:func:`add_optimizer_study` adds the section to any :class:`~uuvkit.report.document.Report`;
:func:`write_study_page` writes it as a standalone page (HTML and Markdown).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.experiments import optimizer_study as study_mod
from uuvkit.experiments import statistics as st
from uuvkit.report.colours import assign_colours
from uuvkit.report.document import Report, Verdict
from uuvkit.report.numbers import format_number

SECTION_TITLE = "Does ICA beat PSO and ABC?"
_ENV_NAMES = {"env1": "env 1 (open water)", "env2": "env 2 (two cylinders)",
              "env3": "env 3 (holed wall)", "ridge-crossing": "the ridge crossing (seabed)",
              "harbour": "the harbour (seabed and meshes)"}


def ecdf_figure(panels: Mapping[str, Mapping[str, Any]], path: str | Path) -> Path:
    """The anytime ECDF, one panel per environment x cost: the fraction of (run, target)
    pairs reached against evaluations (log scale), one line per contender.

    ``panels[title] = {"grid": [...], "ecdf": {contender: [...]}}``
    (:func:`uuvkit.experiments.optimizer_study.anytime_curves`).
    """
    from uuvkit.report.figures import _pyplot, _save

    plt = _pyplot()
    columns = max(1, min(3, len(panels)))
    rows = max(1, math.ceil(len(panels) / columns))
    fig, axes = plt.subplots(rows, columns, figsize=(4.6 * columns, 3.6 * rows), squeeze=False)
    for ax in axes.reshape(-1)[len(panels):]:
        ax.set_visible(False)
    for ax, (title, panel) in zip(axes.reshape(-1), panels.items(), strict=False):
        colours = assign_colours(panel["ecdf"])
        for name, values in panel["ecdf"].items():
            style = "-" if name.startswith("ica") or name in study_mod.RIVALS else ":"
            ax.step(panel["grid"], values, where="post", linestyle=style, color=colours[name],
                    label=name)
        ax.set_xscale("log")
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("evaluations")
        ax.set_ylabel("fraction of (run, target) pairs")
        ax.set_title(title, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    axes.reshape(-1)[0].legend(fontsize=6)
    fig.suptitle("Anytime ECDF of cost targets (COCO / IOHprofiler style)")
    fig.tight_layout()
    return _save(fig, path)


def profile_figure(profiles: Mapping[str, Mapping[str, Any]], path: str | Path) -> Path:
    """Dolan-More performance profiles, one panel per cost: ``rho(tau)`` per contender.

    ``profiles[title] = {"taus": [...], "rho": {contender: [...]}}``.
    """
    from uuvkit.report.figures import _pyplot, _save

    plt = _pyplot()
    fig, axes = plt.subplots(1, max(1, len(profiles)), figsize=(4.8 * max(1, len(profiles)),
                                                                3.6), squeeze=False)
    for ax, (title, panel) in zip(axes[0], profiles.items(), strict=False):
        colours = assign_colours(panel["rho"])
        for name, rho in panel["rho"].items():
            ax.step(panel["taus"], rho, where="post", color=colours[name], label=name)
        ax.set_xscale("log")
        ax.set_xlabel("tau (cost / best cost of the problem)")
        ax.set_ylabel("fraction of problems")
        ax.set_title(title, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
    return _save(fig, path)


def performance_profiles(records: Sequence[Mapping[str, Any]], budget: int,
                         costs: Sequence[str]) -> dict[str, dict[str, Any]]:
    """Per cost, the profiles at ``budget`` over the problems environment x held-out seed."""
    out: dict[str, dict[str, Any]] = {}
    for cost in costs:
        envs = sorted({r["params"]["environment"] for r in records
                       if r["params"]["cost"] == cost})
        stacked: dict[str, list[np.ndarray]] = {}
        for env in envs:
            paired = study_mod.paired_costs(records, env, cost, budget)
            if len(paired) < len(stacked) and stacked:
                continue
            for name, values in paired.items():
                stacked.setdefault(name, []).append(values)
        lengths = {sum(len(v) for v in vs) for vs in stacked.values()}
        if not stacked or len(lengths) != 1:
            continue
        ratios = st.performance_ratios({n: np.concatenate(v) for n, v in stacked.items()})
        top = max(float(np.max(r)) for r in ratios.values())
        taus = np.geomspace(1.0, max(top, 1.0 + 1e-9) * 1.05, 200)
        out[f"{cost} cost, {budget} evaluations"] = {
            "taus": taus.tolist(),
            "rho": {n: st.performance_profile(r, taus).tolist() for n, r in ratios.items()}}
    return out


def _fmt(value: Any) -> str:
    """A tuned parameter's value (unitless: :func:`uuvkit.report.numbers.format_number`)."""
    if isinstance(value, float) and math.isnan(value):
        return "n/a"
    if isinstance(value, int | float) and not isinstance(value, bool):
        return format_number(value)
    return str(value)


def study_verdict(row: Mapping[str, Any]) -> Verdict:
    """A study cell's verdict: reproduced when ICA significantly beats every rival,
    underpowered when its seeds cannot reach significance at all (a cell of 5 seeds: the
    smallest two-sided Wilcoxon p is 0.0625), else not reproduced."""
    if row.get("beats_all"):
        return Verdict.REPRODUCED
    if row.get("underpowered"):
        return Verdict.UNDERPOWERED
    return Verdict.NOT_REPRODUCED


def explain_study_row(row: Mapping[str, Any]) -> str:
    """The cell's statistics in one line: what Friedman's p and the paired tests say."""
    alpha = study_mod.ALPHA
    fried = row.get("friedman_p")
    if isinstance(fried, float) and math.isfinite(fried):
        overall = (f"Friedman p = {format_number(fried, 'p')}: the contenders' costs "
                   + ("differ somewhere" if fried <= alpha else "do not differ detectably"))
    else:
        overall = "too few seeds for Friedman's test"
    if row.get("underpowered"):
        paired = (f"with {row['blocks']} seeds no paired comparison can reach {alpha:g} after "
                  "Holm (smallest possible p "
                  f"{format_number(row.get('smallest_reachable_p', math.nan), 'p')}), so this "
                  "cell cannot decide the claim")
    else:
        paired = (f"paired Wilcoxon tests, Holm-corrected at {alpha:g}: {row['verdict']}")
    return f"{overall}; {paired}. A12 = P(ICA's cost < rival's)."


def add_optimizer_study(report: Report, study: Mapping[str, Any], folder: Path) -> Report:
    """Add the section "Does ICA beat PSO and ABC?" to ``report``: one claim per
    environment x cost x budget (the paper's ICA, tuned, against PSO in both forms and ABC;
    the tuned-best ICA variant beside it), the verdict table, the results, the tuned settings,
    and the ECDF and profile figures (drawn into ``folder``)."""
    verdicts = study["verdicts"]
    records = study["records"]
    tuned = study["tuned"]
    size = study["size"]
    for row in verdicts:
        if row["ica"] != "ica-paper":
            continue
        other = next((v for v in verdicts if v["environment"] == row["environment"]
                      and v["cost"] == row["cost"] and v["budget"] == row["budget"]
                      and v["ica"] != "ica-paper"), None)

        def evidence(v: Mapping[str, Any]) -> dict[str, Any]:
            items: dict[str, Any] = {"Friedman p": v["friedman_p"], "seeds": v["blocks"]}
            for rival in study_mod.RIVALS:
                if f"p_holm_{rival}" in v:
                    items[f"p (Holm) vs {rival}"] = v[f"p_holm_{rival}"]
                    items[f"A12 vs {rival}"] = v[f"A12_{rival}"]
            return items

        env = _ENV_NAMES.get(row["environment"], row["environment"])
        report.add_claim(
            f"{env}, {row['cost']} cost, {row['budget']} evaluations: tuned ICA beats tuned "
            "PSO (inertia and constriction) and ABC",
            study_verdict(row), evidence(row), reference="Table 6, tuned optimiser study",
            note=explain_study_row(row),
            alternative=None if other is None else (
                f"tuned-best ICA variant {other['ica']!r}", study_verdict(other),
                evidence(other), explain_study_row(other)))
    report.add_table(f"{SECTION_TITLE} verdicts", verdicts,
                     caption="Per environment, cost and budget: Friedman's p across all "
                             "contenders; Holm-corrected Wilcoxon p and A12 of ICA against "
                             "each rival.")
    top = max(size["budgets"])
    report.add_table("Optimiser study results", [r for r in study["rows"]],
                     caption=f"{size['runs']} held-out seeds per cell; PR: within "
                             f"{study_mod.PR_TOLERANCE:.0%} of the best cost at that budget; "
                             "collision_free: fraction certified collision-free.")
    settings_rows = []
    for cost, entries in tuned["settings"].items():
        for name, entry in entries.items():
            settings_rows.append({
                "cost": cost, "contender": name,
                "chosen": tuned["chosen"].get(cost, {}).get(entry["algorithm"]) == name,
                "training_score": entry["training_score"],
                "default_training_score": entry["default_training_score"],
                "tuned": ", ".join(f"{k}={_fmt(v)}" for k, v in entry["values"].items())})
    report.add_table("Tuned settings", settings_rows,
                     caption=f"optuna TPE, {size['tuning_trials']} trials of "
                             f"{size['tuning_evaluations']} evaluations per training run; "
                             "score: mean log cost over the training seeds (lower is better).")
    spaces = [{"contender": c.name, "parameter": p.name, "space": p.describe(),
               "default": _fmt(p.default), "why": p.why}
              for c in study_mod.CONTENDERS.values() if c.name in size["contenders"]
              for p in c.space]
    report.add_table("Search spaces", spaces)
    panels = {}
    for env in size["environments"]:
        for cost in size["costs"]:
            curves = study_mod.anytime_curves(records, env, cost)
            if curves["ecdf"]:
                panels[f"{_ENV_NAMES.get(env, env)}, {cost} cost"] = curves
    if panels:
        path = ecdf_figure(panels, folder / "ecdf_anytime.png")
        report.add_figure(path, title="Anytime ECDF",
                          caption="Fraction of (run, target) pairs reached against "
                                  "evaluations; 20 targets log-spaced between the best cost "
                                  "found and the median initial cost.")
    profiles = performance_profiles(records, top, size["costs"])
    if profiles:
        path = profile_figure(profiles, folder / "ecdf_profiles.png")
        report.add_figure(path, title="Performance profiles",
                          caption=f"Dolan-More profiles at {top} evaluations over the "
                                  "problems environment x held-out seed.")
    return report


def write_study_page(study: Mapping[str, Any], out: Path, *,
                     command: str = "uuvkit experiment optimizers") -> Path:
    """The standalone page ``optimizer-study.html`` (and ``optimizer-study.md``) in ``out``."""
    out = Path(out)
    report = Report(SECTION_TITLE, introduction=(
        "The paper claims ICA beats PSO and ABC in all three environments. Here every "
        "contender is tuned by the same configurator (optuna TPE, same trials and budget) on "
        "training seeds and compared on held-out seeds at equal evaluation budgets; a claim "
        "is marked reproduced only where the paper's ICA, tuned, is significantly better "
        "than each rival after Holm's correction."))
    add_optimizer_study(report, study, out)
    report.set_provenance(command, seeds={"master": study.get("seed", 0)})
    report.write_markdown(out / "optimizer-study.md")
    return report.write_html(out / "optimizer-study.html")
