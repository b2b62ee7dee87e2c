"""Small timing helpers and the row format every benchmark section returns."""

from __future__ import annotations

import subprocess
import time
from collections.abc import Callable, Mapping, Sequence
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
        The target as text (``"<= 0.5 s"``), and ``met`` whether it holds.
    higher_is_better
        How to read the ratio.
    environment
        The thread environment it was measured in (:data:`benchmarks.run.ENVIRONMENTS`:
        ``pinned``, every BLAS/OpenMP thread variable 1, or ``default``, none set, as a user
        runs it); empty when measured outside ``benchmarks.run``.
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
    environment: str = ""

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


def compile_uuvkit() -> None:
    """Compile uuvkit's bytecode, as an installed package has it: an editable install run under
    ``PYTHONDONTWRITEBYTECODE`` (this machine sets it) would compile every module from source
    in every process, about 0.1 s of each CLI command that no user pays."""
    import compileall
    from importlib.util import find_spec
    from pathlib import Path

    spec = find_spec("uuvkit")
    if spec is not None and spec.origin is not None:
        compileall.compile_dir(Path(spec.origin).parent, quiet=1)


def command_time(argv: Sequence[str], *, repeat: int = 5,
                 env: Mapping[str, str] | None = None) -> float:
    """Best wall time of running the command ``argv`` (a fresh process each time), seconds.

    The command must succeed; its output is discarded.
    """
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(list(argv), check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, env=None if env is None else dict(env))
        best = min(best, time.perf_counter() - start)
    return best


def unique_rows(rows: Sequence[Row]) -> list[Row]:
    """The rows once each, sections kept together (in the order they first appear).

    A row that repeats an earlier one (same section and name, or the same section, value and
    unit: one measurement compared with a second peer) is left out; its peer goes into the
    kept row's note.
    """
    kept: list[Row] = []
    for row in rows:
        same = next((k for k in kept if k.section == row.section
                     and k.environment == row.environment and (
                         k.name == row.name or (k.value == row.value and k.unit == row.unit))),
                    None)
        if same is None:
            kept.append(row)
            continue
        if row.peer and row.peer != same.peer:
            extra = f"vs {row.peer}" + (f" {row.peer_value:.4g} {row.unit}"
                                        if row.peer_value is not None else "")
            note = "; ".join(n for n in (same.note, extra, row.note) if n)
            kept[kept.index(same)] = Row(**{**asdict(same), "note": note})
    order = list(dict.fromkeys(r.section for r in kept))
    return sorted(kept, key=lambda r: order.index(r.section))
