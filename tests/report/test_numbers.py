"""The one rule by which pages and reports show numbers (uuvkit.report.numbers)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from uuvkit.report.numbers import format_number, quantity, unit_of
from uuvkit.report.tables import Table, cell_names, format_cell


@pytest.mark.parametrize(("name", "unit"), [
    ("min_clearance_m", "m"), ("path.min_clearance", "m"), ("reduction_pct", "%"),
    ("reduction_pct ours - paper", "%"), ("friedman_p", "p"), ("p_value", "p"),
    ("holm p", "p"), ("peak_yaw_rate_demand_rad_s", "rad/s"), ("energy_J", "J"), ("J", ""),
    ("cost", ""), ("saturated_fraction", "fraction"), ("length_m paper", "m"),
    ("pr", ""), ("speed_m_s", "m/s"), ("reduction (%)", "%"), ("t1 (paper, %)", "%"),
    ("it2 optimal J below PID's (%)", "%"), ("straight line (m)", "m"), ("ica mean", "")])
def test_unit_of_reads_the_name(name, unit):
    assert unit_of(name) == unit


@pytest.mark.parametrize(("value", "unit", "text"), [
    (80.9281, "%", "80.9"), (0.4567, "%", "0.46"), (-55.5234, "%", "-55.5"),
    (0.0046123, "p", "0.0046"), (0.0625, "p", "0.062"), (1.0, "p", "1"), (3.2e-7, "p", "3.2e-07"),
    (60.0749, "m", "60.07"), (0.509772, "m", "0.510"), (0.0002, "m", "0.0002"),
    (1234.567, "m", "1235"), (0.0, "m", "0"), (-3.0, "m", "-3.00"),
    (0.2051, "s", "0.205"), (1234.5, "s", "1234"), (12.3456, "", "12.35"),
    (0.61952, "", "0.6195"), (123456.7, "", "123457"), (2e9, "", "2.00e+09"),
    (-1.38e10, "%", "-1.4e+10"), (2.5e6, "m", "2.50e+06")])
def test_format_number_to_meaningful_digits(value, unit, text):
    assert format_number(value, unit) == text


def test_non_finite_and_integers_are_shown_as_they_are():
    assert format_number(float("nan")) == "NaN"
    assert format_number(math.inf, "m") == "inf" and format_number(-math.inf) == "-inf"
    assert format_number(123456789) == "123456789"  # a count is exact
    with pytest.raises(TypeError):
        format_number(True)


@given(st.floats(min_value=1e-3, max_value=999.0))
def test_a_length_is_shown_to_the_centimetre_from_1_m_and_the_millimetre_below(x):
    half_step = 5e-3 if x >= 1 else 5e-4
    assert abs(float(format_number(x, "m")) - x) <= half_step + 1e-12


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e300, max_value=1e300))
def test_p_values_and_percentages_keep_two_significant_digits(x):
    for unit in ("p", "%"):
        assert float(format_number(x, unit)) == pytest.approx(x, rel=0.05, abs=1e-300)


def test_sentences_and_tables_use_the_same_rule():
    assert quantity(0.509772, "m") == "0.510 m" and quantity(80.9281, "%") == "80.9 %"
    assert format_cell(80.9281, "reduction_pct") == "80.9"
    assert format_cell(0.0046123, "friedman_p") == "0.0046"
    # a field/value table rounds a value as its field
    table = Table.from_rows("Details", [{"field": "min_clearance_m", "value": 0.509772},
                                        {"field": "friedman_p", "value": 0.0046123}])
    names = cell_names(table)
    assert [format_cell(row[1], n[1]) for row, n in zip(table.rows, names, strict=True)] == [
        "0.510", "0.0046"]
