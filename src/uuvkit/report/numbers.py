"""How every number of a page or report is shown: the one formatting rule (``docs/report.md``).

A number is shown to the digits that mean something for its quantity, which its name or unit
tells (a field ``min_clearance_m`` is a length in metres, ``friedman_p`` a p-value, a column
``reduction_pct`` a percentage):

=================  ===============================================================
quantity           shown as
=================  ===============================================================
p-value            2 significant digits (``0.0046``): a test's p is never better known
percentage         0.1 % (``80.9``); below 1 %, 2 significant digits (``0.46``)
length in m        whole metres from 1 km, centimetres from 1 m (``60.08``), millimetres
                   below (``0.510``), 2 significant digits below 1 mm (``0.0002``)
other, with unit   3 significant digits (``0.205 s``), whole numbers from 1000
without unit       4 significant digits (costs and J: a tie band of 0.5 % must be
                   readable), whole numbers from 10 000
=================  ===============================================================

From 1e6 up numbers are shown in exponent form (``2.1e+09``), so a runaway value cannot hide
in a long row of digits. The HTML page keeps every exact value beside its text
(``data-value``); this module decides only the text.
"""

from __future__ import annotations

import math
import re

#: Units of result fields that do not end in a unit suffix.
FIELD_UNITS = {
    "length": "m", "min_clearance": "m", "clearance": "m", "certified_margin": "m",
    "clearance_lower_bound": "m", "internal_margin": "m", "roadmap_length": "m",
    "max_curvature": "1/m", "min_turn_radius": "m", "cruise_speed": "m/s",
    "max_turn_rate": "rad/s", "J": "", "J_first_second": "", "speed": "m/s",
    "clearance_m": "m",
}
#: Unit suffixes of field names (longest first).
SUFFIX_UNITS = (("_m_s", "m/s"), ("_rad_s", "rad/s"), ("_Ns", "N s"), ("_s", "s"),
                ("_m", "m"), ("_J", "J"), ("_N", "N"), ("_W", "W"), ("_rad", "rad"),
                ("_fraction", "fraction"), ("_share", "fraction"), ("_pct", "%"),
                ("_percent", "%"))
#: What a comparison table appends to a quantity's name (``reduction_pct ours - paper``).
_COMPARISON = re.compile(r" (paper|ours|ours - paper)$")
#: A p-value's name: ``p`` as a word of it (``friedman_p``, ``p_value``, ``holm p``).
_P_VALUE = re.compile(r"(^|[_ .])p($|[_ .])|pvalue")
#: A unit in brackets at the end of a name: ``reduction (%)``, ``t1 (paper, %)``, ``x (m)``.
_BRACKETED = re.compile(r"\((?:[^()]*,\s*)?([^(),]+)\)$")
#: From here up, exponent form.
EXPONENT_FROM = 1e6


def unit_of(name: str) -> str:
    """The unit of a field or column, from :data:`FIELD_UNITS` or its suffix ("" if none);
    ``"p"`` for a p-value."""
    last = _COMPARISON.sub("", name).rsplit(".", 1)[-1].strip()
    if _P_VALUE.search(last):
        return "p"
    bracketed = _BRACKETED.search(last)
    if bracketed:
        return bracketed.group(1).strip()
    if last in FIELD_UNITS:
        return FIELD_UNITS[last]
    return next((unit for suffix, unit in SUFFIX_UNITS if last.endswith(suffix)), "")


def _significant(value: float, digits: int) -> str:
    if abs(value) >= EXPONENT_FROM:
        return f"{value:.{min(digits, 3) - 1}e}"
    if abs(value) >= 10 ** digits:
        return f"{value:.0f}"
    return f"{value:.{digits}g}"


def _length(value: float) -> str:
    size = abs(value)
    if size == 0:
        return "0"
    if size >= 1000:  # three significant digits, in exponent form from EXPONENT_FROM
        return _significant(value, 3)
    if size >= 1:
        return f"{value:.2f}"  # cm
    if size >= 1e-3:
        return f"{value:.3f}"  # mm
    return f"{value:.2g}"


def format_number(value: float, unit: str = "", *, name: str = "") -> str:
    """``value`` as text, to the digits its quantity warrants (see the module's table).

    Parameters
    ----------
    value
        The number.
    unit
        Its unit (``"m"``, ``"%"``, ``"p"`` for a p-value, ``""``); taken from ``name`` when
        empty.
    name
        The field or column it belongs to (``"min_clearance_m"``), when the unit is not given.
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"not a number: {value!r}")
    if isinstance(value, int):
        return str(value)
    if math.isnan(value):
        return "NaN"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    unit = unit or unit_of(name)
    if unit == "p":
        return f"{value:.2g}"
    if unit == "%":
        return f"{value:.1f}" if 1 <= abs(value) < EXPONENT_FROM else _significant(value, 2)
    if unit == "m":
        return _length(value)
    return _significant(value, 3 if unit else 4)


def quantity(value: float, unit: str = "") -> str:
    """A number with its unit for a sentence: ``quantity(0.509772, "m") == "0.510 m"``."""
    return f"{format_number(value, unit)} {unit}".strip()
