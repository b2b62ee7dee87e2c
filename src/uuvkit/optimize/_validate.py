"""Checks shared by the option dataclasses: each raises a ParameterError naming its field."""

from __future__ import annotations

import math
import numbers

from uuvkit.errors import ParameterError

#: Largest population (countries, particles, food sources, ...) an optimiser accepts: the
#: paper uses 100; 10^8 would need gigabytes before the first evaluation.
MAX_POPULATION = 100_000


def check_int(
    owner: str, name: str, value: object, *, minimum: int, maximum: int | None = None
) -> None:
    """Require an integer (not a bool) ``>= minimum`` (and ``<= maximum`` when given)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"must be an integer, got {value!r}", field=f"{owner}.{name}")
    if value < minimum:
        raise ParameterError(f"must be >= {minimum}, got {value}", field=f"{owner}.{name}")
    if maximum is not None and int(value) > maximum:
        raise ParameterError(f"must be <= {maximum}, got {value}", field=f"{owner}.{name}")


def check_float(
    owner: str,
    name: str,
    value: object,
    *,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
) -> None:
    """Require a finite real number in the interval given (open or closed at either end)."""
    field = f"{owner}.{name}"
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"must be a number, got {value!r}", field=field)
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(f"must be finite, got {v}", field=field)
    too_low = v <= low if low_open else v < low
    too_high = v >= high if high_open else v > high
    if too_low or too_high:
        left = "(" if low_open else "["
        right = ")" if high_open else "]"
        raise ParameterError(f"must be in {left}{low:g}, {high:g}{right}, got {v:g}", field=field)


def check_choice(owner: str, name: str, value: object, choices: tuple[str, ...]) -> None:
    """Require one of ``choices``."""
    if value not in choices:
        raise ParameterError(
            f"must be one of {', '.join(choices)}, got {value!r}", field=f"{owner}.{name}"
        )
