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
    """A vehicle preset name or a TOML file -> VehicleModel (errors name ``--vehicle``)."""
    from uuvkit import vehicle

    if ref in vehicle.preset_names():
        return vehicle.preset(ref)
    path = Path(ref)
    if path.suffix != ".toml":
        raise ParameterError(f"unknown vehicle {ref!r}: not a preset "
                             f"({', '.join(vehicle.preset_names())}) and not a .toml file",
                             field="--vehicle")
    return vehicle.VehicleModel(vehicle.load_vehicle(path))


def vehicle_option(default: str | None = "mUUV-WJ-1") -> Any:
    """``--vehicle NAME|FILE``: a preset (mUUV-WJ-1, BlueROV2-Heavy, BlueROV2) or a TOML file
    (``default`` None: the command chooses, e.g. the plan's vehicle)."""
    return click.option("--vehicle", "vehicle_ref", default=default,
                        show_default=default is not None,
                        metavar="NAME|FILE",
                        help="Vehicle preset (mUUV-WJ-1, BlueROV2-Heavy, BlueROV2) or TOML file.")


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
