"""Entry point of the ``uuvkit`` command.

Subcommands are loaded lazily (``uuvkit --help`` imports no numerics). Every user-facing error
(:class:`uuvkit.errors.UuvkitError`) becomes one line on stderr and exit code 2; any other
exception is a bug in uuvkit and is reported as one (exit code 70), with a hint to rerun with
``--debug``.
"""

from __future__ import annotations

import errno
import gc
import importlib
import sys
import traceback
import warnings
from typing import Any

import click

from uuvkit import __version__
from uuvkit.errors import UuvkitError

#: subcommand name -> (module, attribute, one-line help shown by ``uuvkit --help``)
COMMANDS: dict[str, tuple[str, str, str]] = {
    "scenes": ("uuvkit.cli.scenes", "scenes", "List the preset scenes."),
    "scene": ("uuvkit.cli.scenes", "scene", "Show or check a scene (preset name or TOML file)."),
    "vehicle": ("uuvkit.cli.vehicle", "vehicle", "Show a vehicle or simulate it open loop."),
    "plan": ("uuvkit.cli.plan", "plan", "Plan a collision-free spline path through a scene."),
    "survey": ("uuvkit.cli.survey", "survey",
               "Plan a certified terrain-following coverage survey of an area."),
    "tune": ("uuvkit.cli.control", "tune", "Tune a controller with Nelder-Mead (Table 4)."),
    "track": ("uuvkit.cli.control", "track", "Track a planned path in closed loop."),
    "experiment": ("uuvkit.cli.experiment", "experiment", "Run one of the paper's experiments."),
    "reproduce": ("uuvkit.cli.reproduce", "reproduce", "Reproduce the whole paper in one command."),
    "view": ("uuvkit.cli.view", "view", "Write an interactive 3-D page for a result."),
    "export": ("uuvkit.cli.export", "export",
               "Export a path as a mission (QGC, ArduSub, GeoJSON, CSV, ROS 2 bag)."),
    "check-mission": ("uuvkit.cli.export", "check_mission",
                      "Certify the legs of a mission made elsewhere against a scene."),
    "fly": ("uuvkit.cli.fly", "fly",
            "Fly a mission in a scene's current with LOS guidance in closed loop."),
}


class LazyGroup(click.Group):
    """A click group whose subcommands are imported only when they are used."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return [name for name, (module, _, _) in COMMANDS.items() if _module_exists(module)]

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name not in COMMANDS:
            return None
        module, attr, _ = COMMANDS[cmd_name]
        if not _module_exists(module):
            return None
        return getattr(importlib.import_module(module), attr)

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = [(name, COMMANDS[name][2]) for name in self.list_commands(ctx)]
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


def _module_exists(module: str) -> bool:
    from importlib.util import find_spec

    return find_spec(module) is not None


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", "-V", prog_name="uuvkit")
@click.option("--debug", is_flag=True, help="Show the full traceback of any error.")
@click.pass_context
def cli(ctx: click.Context, debug: bool) -> None:
    """uuvkit: plan and track 3-D paths of unmanned underwater vehicles.

    Spline-ICA path planning and PID / type-1 / interval type-2 fuzzy control of the 6-DOF
    mUUV-WJ-1, after Zakeri et al. (2016).
    """
    ctx.ensure_object(dict)
    ctx.obj["debug"] = debug


#: Young-generation threshold of CPython's cyclic collector while a command runs. A command
#: imports numpy, numba and scipy: about 110,000 long-lived objects, which the default threshold
#: (700) makes the collector walk again and again (measured: 0.15-0.2 s of a 0.9 s
#: `uuvkit plan`). 200,000 young objects (mypy sets the same) hold a few MB at most; the older
#: generations keep their default thresholds, so long commands still collect cycles.
GC_YOUNG_THRESHOLD = 200_000


#: Exit code of a bug in uuvkit (sysexits.h EX_SOFTWARE). Not 1: for ``check-mission`` 1 is
#: the verdict "a leg is unsafe", and a crash must never read as a verdict.
INTERNAL_ERROR_EXIT = 70
#: Exit code of a user's mistake (bad input, infeasible request, numerical failure, conflict).
USER_ERROR_EXIT = 2


def main(argv: list[str] | None = None) -> Any:
    """Run the CLI; return its exit code (0 success, 2 bad input, 70 bug, 130 interrupted;
    ``check-mission``: 1 a leg is unsafe)."""
    threshold = gc.get_threshold()
    gc.set_threshold(max(threshold[0], GC_YOUNG_THRESHOLD), *threshold[1:])
    try:
        with warnings.catch_warnings():
            # numpy's RuntimeWarnings (an overflow in a refused 1e308, a cast of NaN) would
            # print lines of their own; every value that matters is checked and refused in
            # one line, or the NaN is an error (uuvkit.scene.field.no_nan)
            warnings.simplefilter("ignore", RuntimeWarning)
            return _main(argv)
    finally:
        gc.set_threshold(*threshold)


def run() -> int:
    """The ``uuvkit`` console script: :func:`main`, whose exit code the script exits with.

    The objects alive at exit are frozen (:func:`gc.freeze`) first, so that the interpreter's
    shutdown does not walk the ~110,000 objects of numpy, numba and scipy again for cycles
    (0.1 s per process, measured); everything is still flushed and every ``atexit`` handler
    runs. Only the script does this: :func:`main` called in-process leaves the collector as it
    found it.
    """
    code: int = main()
    gc.freeze()
    return code


def _main(argv: list[str] | None) -> int:
    args = sys.argv[1:] if argv is None else argv
    debug = "--debug" in args
    try:
        code = cli.main(args=args, prog_name="uuvkit", standalone_mode=False)
        # a command that ends with click.exceptions.Exit(n) (check-mission's verdict) gets
        # its code back from click's non-standalone mode as the return value
        if isinstance(code, int) and not isinstance(code, bool):
            return _exit(code)
    except click.exceptions.Exit as exc:
        return _exit(exc.exit_code)
    except click.exceptions.NoArgsIsHelpError as exc:
        exc.show()  # a bare `uuvkit` or `uuvkit vehicle`: the help is the answer
        return _exit(exc.exit_code)
    except click.UsageError as exc:
        # one line like every other user error, naming the subcommand and where to read more
        where = exc.ctx.command_path if exc.ctx is not None else "uuvkit"
        problem = UuvkitError(exc.format_message().rstrip("."), source=where).message
        click.echo(f"{problem} (see '{where} --help')", err=True)
        return _exit(exc.exit_code)
    except click.ClickException as exc:
        exc.show()
        return _exit(exc.exit_code)
    except click.exceptions.Abort:
        click.echo("uuvkit: interrupted; finished work is kept.", err=True)
        return _exit(130)
    except KeyboardInterrupt:
        click.echo("uuvkit: interrupted; finished work is kept.", err=True)
        return _exit(130)
    except UuvkitError as exc:
        from uuvkit.experiments.runner import ExperimentInterrupted

        if isinstance(exc, ExperimentInterrupted):  # finished runs are kept: resume later
            click.echo(f"uuvkit: {exc.message}", err=True)
            return _exit(130)
        if debug:
            traceback.print_exc()
        _name_option(exc, args)
        click.echo(f"uuvkit: {exc.message}", err=True)
        return _exit(USER_ERROR_EXIT)
    except OSError as exc:
        if exc.errno not in _USER_OS_ERRORS:
            return _internal_error(exc, debug)
        if debug:
            traceback.print_exc()
        where = f"{exc.filename}: " if exc.filename else ""
        click.echo(f"uuvkit: {where}cannot write: {exc.strerror or exc}", err=True)
        return _exit(USER_ERROR_EXIT)
    except Exception as exc:  # noqa: BLE001 - anything else is a bug, said as one
        return _internal_error(exc, debug)
    return _exit(0)


#: OS errors that are the machine's state, not a bug: a full disk or quota, a read-only or
#: forbidden folder, an --out below a file. One line, exit 2.
_USER_OS_ERRORS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES,
                             errno.EPERM, errno.ENOTDIR, errno.EISDIR, errno.ENAMETOOLONG})


def _internal_error(exc: BaseException, debug: bool) -> int:
    if debug:
        traceback.print_exc()
    text = " ".join(str(exc).split())[:300]  # one line, whatever the exception says
    click.echo(
        f"uuvkit: internal error ({type(exc).__name__}: {text}). This is a bug in uuvkit; "
        "rerun with --debug for the traceback and report it.",
        err=True,
    )
    return _exit(INTERNAL_ERROR_EXIT)


def _name_option(exc: UuvkitError, args: list[str]) -> None:
    """Say ``--speed`` rather than ``speed`` when the field is an option of the command run.

    The API names its own parameters; on the command line the user typed the option.
    """
    if exc.source is not None or not exc.field or "." in exc.field or exc.field.startswith("-"):
        return
    command: click.Command | None = cli
    ctx = click.Context(cli)
    for word in args:
        if not isinstance(command, click.Group) or word.startswith("-"):
            break
        command = command.get_command(ctx, word)
    if command is None:
        return
    for param in command.params:
        if isinstance(param, click.Option) and param.name == exc.field:
            exc.field = max(param.opts, key=len)
            exc.args = (exc.message,)
            return


def _exit(code: int | None) -> int:
    return 0 if code is None else int(code)


if __name__ == "__main__":
    sys.exit(run())
