"""The same report as Markdown (``report.md``): claims, tables, figures, choices, provenance.

Figures that came from a file are linked relative to the Markdown file; figures made in
memory (a matplotlib figure) are written beside it into ``figures/``. Interactive views only
exist in the HTML page; the Markdown lists them and points there.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path

from uuvkit.io import atomic_write_bytes, atomic_write_text
from uuvkit.report.content import Figure, ReportContent
from uuvkit.report.tables import Cell, cell_names, format_cell, slug

#: Folder (beside the Markdown file) for figures that have no file of their own.
FIGURE_FOLDER = "figures"


def _text(value: object) -> str:
    """Cell text safe inside a pipe table (pipes escaped, no line breaks)."""
    return str(value).replace("|", "\\|").replace("\r", " ").replace("\n", " ")


def pipe_table(columns: Sequence[str], rows: Iterable[Sequence[Cell]],
               names: Sequence[Sequence[str]] | None = None) -> str:
    """A GitHub-flavoured Markdown table; numbers right-aligned by column if all numeric,
    and rounded as their column's quantity (``names``: per cell, when not the column's)."""
    rows = [list(r) for r in rows]
    names = names if names is not None else [list(columns)] * len(rows)

    def numeric(k: int) -> bool:
        values = [r[k] for r in rows if r[k] is not None]
        return bool(values) and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in values
        )

    align = ["---:" if numeric(k) else "---" for k in range(len(columns))]
    lines = ["| " + " | ".join(_text(c) for c in columns) + " |", "| " + " | ".join(align) + " |"]
    for row, named in zip(rows, names, strict=True):
        lines.append("| " + " | ".join(_text(format_cell(v, name))
                                       for v, name in zip(row, named, strict=True)) + " |")
    return "\n".join(lines)


def _evidence(pairs: Iterable[tuple[str, Cell]]) -> str:
    return "; ".join(f"{k} = {format_cell(v, k)}" for k, v in pairs)


def _figure_link(figure: Figure, index: int, folder: Path) -> str:
    if figure.path is not None:
        target = Path(os.path.relpath(Path(figure.path).resolve(), folder.resolve()))
    else:
        target = Path(FIGURE_FOLDER) / f"{index:02d}-{slug(figure.title)}{figure.extension}"
        atomic_write_bytes(folder / target, figure.data)
    return f"![{_text(figure.title)}]({target.as_posix()})"


def render_markdown(report: ReportContent, folder: Path) -> str:
    """The report as Markdown text, with figure links relative to ``folder``."""
    out = [f"# {report.title}", ""]
    if report.introduction:
        out += [report.introduction, ""]
    if report.claims:
        counts = ", ".join(f"{n} {v.value}" for v, n in report.verdict_counts().items()
                           if n or v.value in ("reproduced", "not reproduced", "no data"))
        out += ["## The paper's claims", "", f"{len(report.claims)} claims checked: {counts}.", ""]
        rows = []
        for c in report.claims:
            verdict, evidence, note = (f"**{c.verdict.value}**", _evidence(c.evidence),
                                       c.note)
            if c.alternative is not None:
                alt = c.alternative
                verdict += f" ({alt.label}: {alt.verdict.value})"
                evidence += f"; {alt.label}: " + _evidence(alt.evidence)
                if alt.note:
                    note += f" ({alt.label}: {alt.note})"
            rows.append([c.statement, c.reference, verdict, evidence, note])
        out += [pipe_table(["claim", "in the paper", "verdict", "deciding numbers", "note"],
                           rows), ""]
    if report.tables:
        out += ["## Tables", ""]
        for table in report.tables:
            out += [f"### {table.name}", ""]
            if table.caption:
                out += [table.caption, ""]
            out += [pipe_table(table.columns, table.rows, cell_names(table)), ""]
            if table.source:
                out += [f"From `{table.source}`.", ""]
    if report.figures:
        out += ["## Figures", ""]
        for i, figure in enumerate(report.figures, 1):
            out += [f"### {figure.title}", "", _figure_link(figure, i, folder), ""]
            if figure.caption:
                out += [figure.caption, ""]
    if report.views:
        out += ["## Interactive 3-D views", "", "Open `report.html` to rotate and zoom:", ""]
        out += [f"- {view.title}" + (f": {view.caption}" if view.caption else "")
                for view in report.views]
        out.append("")
    if report.choices:
        out += ["## Choices where the paper is silent", "",
                pipe_table(["what", "value", "why"],
                           [[c.name, f"`{c.value}`", c.why] for c in report.choices]), ""]
    if report.provenance is not None:
        p = report.provenance
        out += ["## How to reproduce", "", "```sh", p.command, "```", ""]
        if p.seeds:
            out += [pipe_table(["run", "seed"], p.seeds), ""]
        out += [pipe_table(["what", "version"], p.environment), ""]
        if p.created:
            out += [f"Made {p.created}.", ""]
    return "\n".join(out)


def write_markdown(report: ReportContent, path: str | os.PathLike[str]) -> Path:
    """Write ``report`` as Markdown to ``path`` (atomic), and its in-memory figures beside it."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(target, render_markdown(report, target.parent))
