"""The page of a tracked path (``track.json``): every controller's trajectory in the scene,
its figures in words, and time plots of position error, attitude and thrust per thruster."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from uuvkit.report.numbers import quantity
from uuvkit.report.pages.common import add_details, add_scene_views, scalar

if TYPE_CHECKING:
    from uuvkit.report.document import Report
    from uuvkit.report.result_view import ResultView


def run_sentence(name: str, run: dict[str, Any]) -> str:
    """One controller's headline figures as a sentence."""
    parts = [f"{name}:"]
    rms, worst = scalar(run, "rms_position_error_m"), scalar(run, "max_position_error_m")
    if rms is not None:
        parts.append(f"RMS position error after 5 s {quantity(rms * 100, 'cm')}"
                     + (f" (largest {quantity(worst * 100, 'cm')})" if worst is not None else "")
                     + ",")
    final = scalar(run, "final_position_error_m")
    if final is not None:
        parts.append(f"final error {quantity(final * 100, 'cm')},")
    j = scalar(run, "J")
    if j is not None:
        parts.append(f"J {quantity(j)},")
    peak, saturated = scalar(run, "max_abs_thrust_N"), scalar(run, "saturated_fraction")
    if peak is not None:
        parts.append(f"largest jet force {quantity(peak, 'N')},")
    if saturated is not None:
        parts.append(f"a thruster at its limit {quantity(100 * saturated, '%')} of the time,")
    return " ".join(parts).rstrip(",") + "."


def add_page(report: Report, view: ResultView) -> None:
    """Scene views, one sentence per controller, time plots, details."""
    from uuvkit.frames import THRUST_NAMES
    from uuvkit.report.colours import assign_colours
    from uuvkit.report.timeplots import error_attitude_figure, thrust_figure

    data = view.data
    found = data.get("runs")
    runs: dict[str, Any] = found if isinstance(found, dict) else {}
    speed = scalar(data, "speed_m_s")
    if speed is not None:
        report.summary.append(
            f"{len(runs) or 1} controller(s) tracked the planned path at "
            f"{quantity(speed, 'm/s')}"
            + (f" on {data['vehicle']}" if data.get("vehicle") else "") + ".")
    report.summary += [run_sentence(name, run) for name, run in runs.items()]
    add_scene_views(report, view)
    # each controller in the colour it has in the 3-D view (its own: report.colours)
    named = assign_colours([*view.paths, *view.trajectories, *view.series])
    colours = [named[name] for name in view.series]
    if view.series:
        report.add_view(error_attitude_figure(view.series, colours,
                                              f"{view.name}: tracking error and attitude"),
                        f"{view.name}: tracking error and attitude")
        report.add_view(thrust_figure(view.series, colours, view.thrust_limits,
                                      data.get("thrust_names") or THRUST_NAMES,
                                      f"{view.name}: thrust per thruster"),
                        f"{view.name}: thrust per thruster")
    add_details(report, view)
