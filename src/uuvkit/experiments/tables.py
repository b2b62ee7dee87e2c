"""Small helpers to write a table as CSV and Markdown (atomically)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from uuvkit.io import atomic_write_text


def _cell(value: Any, digits: int) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return "" if value is None else str(value)


def markdown_table(rows: Sequence[Mapping[str, Any]], *, digits: int = 5) -> str:
    """Rows as a GitHub Markdown table (columns of the first row)."""
    if not rows:
        return "(no rows)\n"
    columns = list(rows[0])
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_cell(row.get(c), digits) for c in columns) + " |"
              for row in rows]
    return "\n".join(lines) + "\n"


def write_table(rows: Sequence[Mapping[str, Any]], folder: Path, name: str, *,
                title: str = "", note: str = "") -> tuple[Path, Path]:
    """Write ``name.csv`` and ``name.md`` into ``folder``."""
    from uuvkit.experiments.records import table_csv

    csv_path = atomic_write_text(folder / f"{name}.csv", table_csv(rows))
    text = (f"# {title}\n\n" if title else "") + markdown_table(rows) + (f"\n{note}\n"
                                                                       if note else "")
    md_path = atomic_write_text(folder / f"{name}.md", text)
    return csv_path, md_path
