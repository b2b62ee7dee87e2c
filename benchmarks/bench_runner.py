"""Runner overhead per run (issue 6)."""

from __future__ import annotations

import tempfile

from benchmarks.harness import Row


def run() -> list[Row]:
    from uuvkit.experiments._selftest import overhead_per_run

    rows = []
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            overhead_per_run(tmp + "/warm", runs=50, workers=workers)
            per_run = overhead_per_run(tmp + "/run", runs=500, workers=workers)
        rows.append(Row("runner", f"overhead per trivial run, {workers} worker(s)",
                        per_run * 1e3, "ms", target="< 5 ms", met=per_run < 5e-3,
                        higher_is_better=False))
    return rows
