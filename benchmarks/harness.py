"""Small timing helpers and the row format every benchmark section returns."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class Row:
    """One measured figure.

    Attributes
    ----------
    section, name
        Where it belongs and what was measured.
    value, unit
        uuvkit's figure.
    peer, peer_value
        The peer measured beside it in the same run (if any) and its figure, same unit.
    target
        The issue's target as text (``"<= 0.5 s"``), and ``met`` whether it holds.
    higher_is_better
        How to read the ratio.
    """

    section: str
    name: str
    value: float
    unit: str
    peer: str = ""
    peer_value: float | None = None
    target: str = ""
    met: bool | None = None
    higher_is_better: bool = True
    note: str = ""

    @property
    def ratio(self) -> float | None:
        """How many times better uuvkit is than the peer (> 1: uuvkit better)."""
        if self.peer_value is None or self.peer_value == 0 or self.value == 0:
            return None
        if self.higher_is_better:
            return self.value / self.peer_value
        return self.peer_value / self.value

    def as_dict(self) -> dict[str, object]:
        out = asdict(self)
        out["ratio"] = self.ratio
        return out


def best_time(fn: Callable[[], object], *, repeat: int = 5, number: int = 1) -> float:
    """Best wall time of ``number`` calls of ``fn`` over ``repeat`` tries, seconds per call."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best
