"""``uuvkit view RESULT``: an interactive 3-D page for a path, a track or a result folder."""

from __future__ import annotations

from pathlib import Path

import click

from uuvkit.cli.options import force_option

#: Name of the page written beside RESULT when --out is not given.
DEFAULT_PAGE = "view.html"


@click.command("view")
@click.argument("result", type=click.Path(path_type=Path))
@click.option("--out", "out", type=click.Path(path_type=Path), default=None,
              help=f"Page to write [default: {DEFAULT_PAGE} beside RESULT, or in the folder]; "
                   "its folder must be new, empty or hold other uuvkit views.")
@click.option("--open", "open_page", is_flag=True, help="Open the page in a web browser.")
@force_option()
def view(result: Path, out: Path | None, open_page: bool, force: bool) -> None:
    """Write an interactive 3-D page (obstacles, path, trajectory, start and goal) for RESULT:
    a path.json, a track.json, or a folder of them. The page works offline."""
    from uuvkit.io import check_output_dir, prepare_output_dir
    from uuvkit.report.results import read_results, view_report

    if out is not None:
        check_output_dir(out.parent, "view", force=force)
    views = read_results(result)
    report = view_report(views)
    if out is None:  # beside the result it shows, which is its own folder
        out = (result if result.is_dir() else result.parent) / DEFAULT_PAGE
    else:
        prepare_output_dir(out.parent, "view", force)
    page = report.write_html(out)
    click.echo(f"wrote {page}")
    if open_page:
        import webbrowser

        if not webbrowser.open(page.resolve().as_uri()):
            click.echo("could not start a web browser; open the file yourself", err=True)
