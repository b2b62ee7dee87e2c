"""The robustness study in figures and in the report: box plots and the report's section.

The study itself (draws, runs, rows) is :mod:`uuvkit.experiments.robustness`; this reads what
it returns or wrote into its folder.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from uuvkit.experiments.robustness import RobustnessSetup, metric_groups

if TYPE_CHECKING:
    from uuvkit.report.document import Report

#: Metrics of a run shown as box plots: result key -> (file stem, axis label).
BOX_PLOTS = {
    "J": ("robustness_J", "J (eq. 48)"),
    "rms_error_m": ("robustness_rms_error", "RMS position error (m)"),
    "max_error_m": ("robustness_max_error", "max position error (m)"),
    "impulse_Ns": ("robustness_impulse", "thrust impulse (N s)"),
}


def robustness_figures(done: Mapping[str, Any], out: str | Path) -> list[Path]:
    """The box plots ``robustness_*.png`` of a study into ``out``.

    ``done`` is what :func:`uuvkit.experiments.robustness.run_robustness` returned (its
    records and setup). Returns the figures written (a metric no run has is left out).
    """
    from uuvkit.report.figures import box_figure

    setup = RobustnessSetup.from_mapping(done["setup"])
    folder = Path(out)
    figures = []
    for metric, (stem, label) in BOX_PLOTS.items():
        groups = metric_groups(done["records"], metric, setup.controllers)
        if groups:
            figures.append(box_figure(groups, folder / f"{stem}.png", ylabel=label,
                                      title=f"{label}, {setup.runs} draws"))
    return figures


def robustness_section(report: Report, out_dir: str | Path) -> Report:
    """Add the study in ``out_dir`` (written by
    :func:`uuvkit.experiments.robustness.run_robustness`) to a report.

    Adds the table, the box plots, the choices of the study and a claim: "the IT2FLC is the
    most robust", judged reproduced when it has the lowest median J and at least the corridor
    fraction of every other controller. Returns the report.
    """
    from uuvkit.io import read_json

    folder = Path(out_dir)
    summary = read_json(folder / "robustness.json")
    setup = RobustnessSetup.from_mapping(summary["setup"])
    rows = summary["rows"]
    report.add_table("Robustness", folder / "robustness.csv", caption=summary["description"])
    for stem, label in BOX_PLOTS.values():
        path = folder / f"{stem}.png"
        if path.exists():
            report.add_figure(path, title=f"Robustness: {label}", caption=summary["description"])
    by_name = {row["controller"]: row for row in rows}
    verdict: bool | None = None
    evidence: dict[str, Any] = {}
    if "it2" in by_name and len(by_name) > 1 and all(
            row["J_median"] is not None for row in rows):
        it2 = by_name["it2"]
        others = [row for name, row in by_name.items() if name != "it2"]
        verdict = all(it2["J_median"] < row["J_median"] for row in others) and all(
            it2["in_corridor_fraction"] >= row["in_corridor_fraction"] for row in others)
        for row in rows:
            evidence[f"median J {row['controller']}"] = row["J_median"]
            evidence[f"in corridor {row['controller']}"] = row["in_corridor_fraction"]
    report.add_claim(
        "The IT2FLC is more robust against uncertainties than the T1FLC and the PID", verdict,
        evidence, reference="sec. 1 and 6",
        note=f"lowest median J and largest fraction of runs within {setup.corridor:g} m over "
             f"{setup.runs} paired draws of current, model error and sensor noise")
    off = summary.get("channels_off") or []
    report.add_choice("robustness vehicle", setup.vehicle,
                      "channels off (no thrust authority): " + ", ".join(off) if off
                      else "every channel on (thrust authority in all six directions)")
    report.add_choice("robustness current", f"{setup.current:g} m/s, random heading",
                      "the paper tests still water only; half the 0.2 m/s cruise speed")
    report.add_choice("robustness model error", f"+-{100 * setup.uncertainty:g} %",
                      "uniform on mass, volume, added mass and damping; the paper gives none")
    report.add_choice("robustness sensor noise",
                      f"{setup.position_noise:g} m, {setup.attitude_noise:g} rad",
                      "Gaussian on the measured pose; the paper assumes exact measurements")
    return report
