"""Run every benchmark section, print a table with ratios, and write the figures to a file.

Usage: ``python -m benchmarks.run [--out DIR] [--only SECTION ...]`` (``make bench``).
Sections whose peers are not installed still measure uuvkit and say the peer is missing.
"""

from __future__ import annotations

import argparse
import importlib
import os
import platform
import sys
import time
from pathlib import Path

from benchmarks.harness import Row, unique_rows

#: section name -> module with a ``run() -> list[Row]`` function
SECTIONS = {
    "planning-cost": "benchmarks.bench_cost",
    "optimizers": "benchmarks.bench_optimizers",
    "control": "benchmarks.bench_control",
    "vehicles": "benchmarks.bench_vehicles",
    "runner": "benchmarks.bench_runner",
    "cli": "benchmarks.bench_cli",
    "current-field": "benchmarks.bench_current_field",
    "seabed": "benchmarks.bench_seabed",
    "currents": "benchmarks.bench_currents",
    "survey": "benchmarks.bench_survey",
}


def _format(rows: list[Row]) -> str:
    lines = [
        "| section | what | uuvkit | peer | peer value | ratio (x better) | target | met |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        ratio = f"{r.ratio:.1f}" if r.ratio is not None else ""
        peer_value = f"{r.peer_value:.4g} {r.unit}" if r.peer_value is not None else ""
        met = "" if r.met is None else ("yes" if r.met else "NO")
        lines.append(
            f"| {r.section} | {r.name} | {r.value:.4g} {r.unit} | {r.peer} | {peer_value} "
            f"| {ratio} | {r.target} | {met} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="results/bench")
    parser.add_argument("--only", nargs="*", choices=sorted(SECTIONS))
    args = parser.parse_args(argv)
    from uuvkit.io import atomic_write_json, atomic_write_text

    rows: list[Row] = []
    for name in dict.fromkeys(args.only or SECTIONS):  # a section named twice runs once
        start = time.perf_counter()
        print(f"== {name}", flush=True)
        module = importlib.import_module(SECTIONS[name])
        section_rows = module.run()
        rows.extend(section_rows)
        print(_format(section_rows), flush=True)
        print(f"   ({time.perf_counter() - start:.1f} s)", flush=True)
    rows = unique_rows(rows)
    table = _format(rows)
    machine = {
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "cpus": os.cpu_count(),
        "time": time.strftime("%Y-%m-%d %H:%M:%S"),
    }
    out = Path(args.out)
    atomic_write_json(out / "bench.json", {"machine": machine,
                                           "rows": [r.as_dict() for r in rows]})
    atomic_write_text(out / "bench.md", f"# uuvkit benchmarks\n\n{machine}\n\n{table}\n")
    print("\n" + table)
    print(f"\nwritten: {out / 'bench.json'}, {out / 'bench.md'}")
    failed = [r for r in rows if r.met is False]
    if failed:
        print(f"{len(failed)} target(s) not met: " + ", ".join(r.name for r in failed))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
