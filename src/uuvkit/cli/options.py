"""Options and helpers shared by several subcommands."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from uuvkit.errors import ParameterError


def out_option(default: str) -> Any:
    """``--out DIR``: where results are written."""
    return click.option("--out", "out", type=click.Path(file_okay=False, path_type=Path),
                        default=default, show_default=True, help="Folder to write results to.")


def seed_option() -> Any:
    return click.option("--seed", type=int, default=0, show_default=True,
                        help="Seed of every random draw (same seed, same numbers).")


def figures_option() -> Any:
    """``--figures/--no-figures``: also draw the PNG figures (off by default: importing matplotlib
    and drawing take longer than the planning or tracking itself; ``uuvkit view`` draws the
    interactive 3-D page from the same results)."""
    return click.option("--figures/--no-figures", default=False, show_default=True,
                        help="Also draw PNG figures (matplotlib; about 0.5-1 s more). "
                             "`uuvkit view OUT` draws an interactive 3-D page instead.")


def force_option() -> Any:
    return click.option("--force", is_flag=True,
                        help="Write into a folder that holds other results.")


def load_vehicle_model(ref: str) -> Any:
    """A vehicle preset name or a TOML file -> VehicleModel: :func:`uuvkit.vehicle.resolve_vehicle`
    with its errors naming ``--vehicle``."""
    from uuvkit import vehicle

    try:
        return vehicle.resolve_vehicle(ref)
    except ParameterError as exc:
        if exc.field == "vehicle":
            raise ParameterError(exc.problem, field="--vehicle") from None
        raise


class _PresetHelp(click.Option):
    """An option whose help ends with the vehicle presets, listed from ``uuvkit/data/*.toml``
    only when the help is shown (a command's start-up does not import the vehicle package)."""

    def get_help_record(self, ctx: click.Context) -> tuple[str, str] | None:
        from uuvkit import vehicle

        self.help = f"Vehicle preset ({', '.join(vehicle.preset_names())}) or TOML file."
        return super().get_help_record(ctx)


def vehicle_option(default: str | None = "mUUV-WJ-1") -> Any:
    """``--vehicle NAME|FILE``: a preset (any ``uuvkit/data/*.toml``) or a TOML file
    (``default`` None: the command chooses, e.g. the plan's vehicle)."""
    return click.option("--vehicle", "vehicle_ref", default=default,
                        show_default=default is not None,
                        metavar="NAME|FILE", cls=_PresetHelp,
                        help="Vehicle preset or TOML file.")


def off_channels_note(model: Any) -> str | None:
    """One line saying which control channels are off for lack of authority, or None."""
    off = model.authority.off_axes
    if not off:
        return None
    return (f"{model.params.name}: no thruster authority in {', '.join(off)}; the controllers' "
            f"{', '.join(off)} channel{'s are' if len(off) > 1 else ' is'} off")


def positive_int(name: str, value: int | None) -> None:
    if value is not None and value < 1:
        raise ParameterError(f"must be >= 1, got {value}", field=name)


def execution_options(fn: Any) -> Any:
    """--workers, --scheduler, --seed, --force: where and how the runs execute."""
    fn = click.option("--workers", type=int, default=None,
                      help="Local worker processes (default: every core).")(fn)
    fn = click.option("--scheduler", default=None, metavar="tcp://HOST:PORT",
                      help="Run on a Dask distributed cluster (needs uuvkit[cluster]).")(fn)
    fn = click.option("--seed", type=int, default=0, show_default=True,
                      help="Master seed; every run's seed derives from it.")(fn)
    return force_option()(fn)


def make_execution(workers: int | None, scheduler: str | None, seed: int, force: bool) -> Any:
    from uuvkit.experiments.paper_runs import Execution

    positive_int("--workers", workers)
    return Execution(workers=workers, scheduler=scheduler, seed=seed, force=force)
