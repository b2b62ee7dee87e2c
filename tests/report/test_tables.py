"""Tables: exact values survive CSV -> Table -> page text; paper beside ours, difference."""

from __future__ import annotations

import csv
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from uuvkit.errors import InvalidInputError
from uuvkit.report.tables import (
    Table,
    compare_with_paper,
    exact_cell,
    format_cell,
    parse_cell,
    slug,
)

finite = st.floats(allow_nan=False, allow_infinity=False)


@given(st.floats(allow_nan=False, min_value=-1e300, max_value=1e300))
def test_exact_cell_round_trips_and_shown_text_is_its_rounding(x):
    assert float(exact_cell(x)) == x
    assert parse_cell(exact_cell(x)) == x
    shown = float(format_cell(x))  # a unitless number: 4 significant digits, 3 from 1e6
    assert shown == pytest.approx(x, rel=5e-3 if abs(x) >= 1e6 else 5e-4, abs=0.0) or (
        x == 0.0 and shown == 0.0)


def test_parse_cell_types():
    assert parse_cell("12") == 12 and isinstance(parse_cell("12"), int)
    assert parse_cell("-0.25") == -0.25
    assert parse_cell("1e10") == 1e10
    assert parse_cell("TRUE") is True and parse_cell("false") is False
    assert parse_cell("  ") is None
    assert parse_cell("ICA") == "ICA"
    assert math.isnan(parse_cell("nan"))  # a NaN in a CSV is shown as NaN, not hidden
    assert format_cell(float("nan")) == "NaN"
    assert format_cell(None) == "\u2014"


@given(st.lists(st.tuples(st.sampled_from(["ICA", "PSO", "ABC"]), finite,
                          st.integers(-10**6, 10**6)), min_size=1, max_size=8))
def test_table_from_csv_keeps_every_value(tmp_path_factory, rows):
    path = tmp_path_factory.mktemp("csv") / "runs.csv"
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["algorithm", "cost", "nfev"])
        writer.writerows(rows)
    table = Table.from_csv("runs", path)
    assert table.columns == ("algorithm", "cost", "nfev")
    assert table.rows == tuple((a, c, n) for a, c, n in rows)
    assert table.source == str(path)


def test_ragged_csv_names_the_line(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("a,b\n1,2\n3\n")
    with pytest.raises(InvalidInputError) as info:
        Table.from_csv("bad", path)
    assert info.value.source == str(path) and info.value.field == "line 3"


def test_missing_csv_names_the_file(tmp_path):
    with pytest.raises(InvalidInputError, match="not found") as info:
        Table.from_csv("t", tmp_path / "none.csv")
    assert info.value.source.endswith("none.csv")


def test_comparison_columns_and_differences():
    ours = [{"controller": "PID", "env1": 0.02, "env2": 0.5, "runs": 3},
            {"controller": "IT2FLC", "env1": 0.006, "env2": None, "runs": 3}]
    paper = {"PID": {"env1": 0.014, "env2": 0.514}, "IT2FLC": {"env1": 0.007, "env2": 0.205},
             "T1FLC": {"env1": 0.009}}
    table = compare_with_paper("Table 7", ours, paper, key="controller")
    assert table.columns == (
        "controller",
        "env1 paper", "env1 ours", "env1 ours - paper",
        "env2 paper", "env2 ours", "env2 ours - paper",
        "runs",  # the paper gives no run counts: one plain column
    )
    rows = {r["controller"]: r for r in table.as_dicts()}
    assert list(rows) == ["PID", "IT2FLC", "T1FLC"]  # ours first, then the paper's extra row
    assert rows["PID"]["env1 ours - paper"] == 0.02 - 0.014
    assert rows["PID"]["env2 ours - paper"] == 0.5 - 0.514
    assert rows["IT2FLC"]["env2 ours"] is None and rows["IT2FLC"]["env2 ours - paper"] is None
    assert rows["IT2FLC"]["env2 paper"] == 0.205
    assert rows["T1FLC"]["env1 paper"] == 0.009 and rows["T1FLC"]["env1 ours"] is None
    assert rows["T1FLC"]["runs"] is None


def test_comparison_needs_the_key_in_every_row():
    with pytest.raises(InvalidInputError, match="key column") as info:
        compare_with_paper("t", [{"x": 1}], {}, key="controller")
    assert info.value.field == "ours[0]"


def test_table_checks_its_shape():
    with pytest.raises(InvalidInputError, match="repeat"):
        Table("t", ("a", "a"), ())
    with pytest.raises(InvalidInputError, match="2 cells for 3 columns"):
        Table("t", ("a", "b", "c"), ((1, 2),))


def test_slug():
    assert slug("Table 6: env 1 / ICA") == "table-6-env-1-ica"
    assert slug("***") == "item"
