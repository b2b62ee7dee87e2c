"""Tables of a report: rows from Python or a CSV file, and the paper-beside-ours comparison.

A :class:`Table` keeps each cell's exact value (int, float, string, bool or ``None`` for
missing); renderers show numbers with :func:`format_cell` (rounded as their column's
quantity) and the HTML page also carries the
exact value (``data-value``), so a test or a reader's script can match the page to its CSV.
"""

from __future__ import annotations

import csv
import io
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from uuvkit.errors import InvalidInputError

Cell = str | int | float | bool | None

#: Suffixes of the three columns a comparison makes of one quantity.
PAPER, OURS, DIFFERENCE = "paper", "ours", "ours - paper"


def format_cell(value: Cell, name: str = "") -> str:
    """Text shown for a cell of column (or field) ``name``: a number to the digits its
    quantity warrants (:func:`uuvkit.report.numbers.format_number`), ``None`` as an em dash,
    a bool as yes/no."""
    from uuvkit.report.numbers import format_number

    if value is None:
        return "\u2014"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int | float):
        return format_number(value, name=name)
    return str(value)


def cell_names(table: Table) -> list[list[str]]:
    """Per cell, the name that decides its rounding: its column's, except in a table of
    ``field``/``value`` rows, where a value is rounded as its field (``min_clearance_m``)."""
    columns = list(table.columns)
    field = columns.index("field") if "field" in columns and "value" in columns else None
    return [[str(row[field]) if field is not None and column == "value" else column
             for column in columns] for row in table.rows]


def exact_cell(value: Cell) -> str:
    """The exact value as text: ``repr`` of a float (round-trips), empty for ``None``."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


_INT = re.compile(r"[+-]?\d+")


def parse_cell(text: str) -> Cell:
    """A CSV field as a value: int, float, bool (``true``/``false``), ``None`` if empty, or text."""
    stripped = text.strip()
    if stripped == "":
        return None
    if _INT.fullmatch(stripped):
        return int(stripped)
    lowered = stripped.lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    try:
        return float(stripped)
    except ValueError:
        return text


def slug(name: str) -> str:
    """A name as an HTML id / file-name part: lower case words joined by hyphens."""
    return re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-") or "item"


@dataclass(frozen=True)
class Table:
    """A titled table.

    Attributes
    ----------
    name
        Short name; the page's ``id``/``data-table`` is derived from it.
    columns
        Column names.
    rows
        One tuple of cells per row, in column order.
    caption
        Text shown under the title.
    source
        The CSV file the rows came from, if any (shown, and linked from Markdown).
    """

    name: str
    columns: tuple[str, ...]
    rows: tuple[tuple[Cell, ...], ...]
    caption: str = ""
    source: str | None = None

    def __post_init__(self) -> None:
        if not self.name.strip():
            raise InvalidInputError("must not be empty", field="table.name")
        if len(set(self.columns)) != len(self.columns):
            raise InvalidInputError(f"columns repeat: {list(self.columns)}", field="table.columns")
        for i, row in enumerate(self.rows):
            if len(row) != len(self.columns):
                raise InvalidInputError(
                    f"has {len(row)} cells for {len(self.columns)} columns",
                    field=f"table {self.name!r} row {i}",
                )

    @classmethod
    def from_rows(
        cls,
        name: str,
        rows: Sequence[Mapping[str, Cell]],
        *,
        columns: Sequence[str] | None = None,
        caption: str = "",
        source: str | None = None,
    ) -> Table:
        """From mappings column -> value; columns in first-seen order unless given."""
        if columns is None:
            seen: dict[str, None] = {}
            for row in rows:
                seen.update(dict.fromkeys(row))
            columns = list(seen)
        cols = tuple(str(c) for c in columns)
        cells = tuple(tuple(_cell(row.get(c)) for c in cols) for row in rows)
        return cls(name=name, columns=cols, rows=cells, caption=caption, source=source)

    @classmethod
    def from_csv(cls, name: str, path: str | os.PathLike[str], *, caption: str = "") -> Table:
        """From a CSV file with a header row (values parsed by :func:`parse_cell`)."""
        header, records = read_csv(path)
        return cls(
            name=name,
            columns=tuple(header),
            rows=tuple(tuple(parse_cell(v) for v in rec) for rec in records),
            caption=caption,
            source=str(path),
        )

    def as_dicts(self) -> list[dict[str, Cell]]:
        """The rows as mappings column -> value."""
        return [dict(zip(self.columns, row, strict=True)) for row in self.rows]


def _cell(value: Any) -> Cell:
    """A Python value as a cell (numpy scalars become Python numbers)."""
    if value is None or isinstance(value, str | bool | int | float):
        return value
    if hasattr(value, "item"):
        return _cell(value.item())
    return str(value)


def read_csv(path: str | os.PathLike[str]) -> tuple[list[str], list[list[str]]]:
    """Header and records of a CSV file; an error naming the file and line if ragged or empty."""
    # uuvkit.io's reader: one place for not-found, folder, size, UTF-8 and binary checks
    from uuvkit.io import decode_text, read_bytes

    source = str(path)
    text = decode_text(read_bytes(path), source)
    reader = csv.reader(io.StringIO(text))
    try:
        header = next(reader)
    except StopIteration:
        raise InvalidInputError("empty CSV (no header row)", source=source) from None
    records = []
    for record in reader:
        if not record:
            continue
        if len(record) != len(header):
            raise InvalidInputError(
                f"has {len(record)} fields, the header has {len(header)}",
                source=source, field=f"line {reader.line_num}",
            )
        records.append(record)
    return header, records


def compare_with_paper(
    name: str,
    ours: Sequence[Mapping[str, Cell]],
    paper: Mapping[str, Mapping[str, float | None]],
    *,
    key: str,
    columns: Sequence[str] | None = None,
    caption: str = "",
    source: str | None = None,
) -> Table:
    """A table of the paper's numbers beside ours, with their difference.

    Parameters
    ----------
    name
        Table name.
    ours
        Our rows (mappings column -> value), each with a ``key`` cell naming the row
        (``"PID"``).
    paper
        The paper's numbers: row name -> column -> value (``{"PID": {"env1": 0.014}}``).
        A row or column the paper does not give is simply absent (or ``None``).
    key
        The column naming each row; rows are matched on its text.
    columns
        Our quantities to show, in order; every column of ``ours`` but ``key`` by default.
    caption, source
        As for :class:`Table`.

    Returns
    -------
    Table
        Column ``key``, then for each quantity the paper gives anywhere three columns
        ``"<q> paper"``, ``"<q> ours"``, ``"<q> ours - paper"``, and for the others one column
        ``"<q>"``. Rows in our order, then rows only the paper has (ours empty).
    """
    if columns is None:
        seen: dict[str, None] = {}
        for row in ours:
            seen.update(dict.fromkeys(c for c in row if c != key))
        columns = list(seen)
    by_name: dict[str, Mapping[str, Cell]] = {}
    for i, row in enumerate(ours):
        if key not in row:
            raise InvalidInputError(f"missing the key column {key!r}", field=f"ours[{i}]")
        by_name[str(row[key])] = row
    names = list(by_name) + [n for n in paper if n not in by_name]
    compared = {c for c in columns if any(paper[n].get(c) is not None for n in paper)}
    header: list[str] = [key]
    for c in columns:
        header += [f"{c} {PAPER}", f"{c} {OURS}", f"{c} {DIFFERENCE}"] if c in compared else [c]
    rows = []
    for n in names:
        mine = by_name.get(n, {})
        theirs = paper.get(n, {})
        cells: list[Cell] = [_cell(mine.get(key, n))]
        for c in columns:
            value = _cell(mine.get(c))
            if c in compared:
                reference = _cell(theirs.get(c))
                cells += [reference, value, _difference(value, reference)]
            else:
                cells.append(value)
        rows.append(tuple(cells))
    return Table(name=name, columns=tuple(header), rows=tuple(rows), caption=caption,
                 source=source)


def _difference(ours: Cell, paper: Cell) -> Cell:
    numeric = (int, float)
    if (
        isinstance(ours, numeric) and isinstance(paper, numeric)
        and not isinstance(ours, bool) and not isinstance(paper, bool)
    ):
        return ours - paper
    return None
