"""Run every benchmark section, print a table with ratios, and write the figures to a file.

Usage: ``python -m benchmarks.run [--out DIR] [--only SECTION ...] [--environments ...]``
(``make bench``). Sections whose peers are not installed still measure uuvkit and say the peer
is missing.

Every section runs twice, each time in a fresh process (thread variables act when BLAS loads):
``pinned``, with every BLAS/OpenMP thread variable set to 1 (the figures of earlier reports),
and ``default``, with none of them set, the environment a user has. Both are reported: a
figure that holds only pinned is not what a user sees (issue 26).
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.harness import Row, unique_rows

#: The thread variables of BLAS (OpenBLAS, MKL, BLIS), OpenMP and numba.
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                    "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS",
                    "NUMBA_NUM_THREADS")


def _environment(name: str) -> dict[str, str]:
    """``pinned``: every thread variable 1; ``default``: none of them set."""
    base = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES}
    if name == "pinned":
        base.update({k: "1" for k in THREAD_VARIABLES if k != "NUMBA_NUM_THREADS"})
    return base


#: The environments each section runs in (see the module docstring).
ENVIRONMENTS = ("pinned", "default")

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
    "robust-load": "benchmarks.bench_robust_load",
    "survey": "benchmarks.bench_survey",
}


def _format(rows: list[Row]) -> str:
    lines = [
        "| section | threads | what | uuvkit | peer | peer value | ratio (x better) | target "
        "| met |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        ratio = f"{r.ratio:.1f}" if r.ratio is not None else ""
        peer_value = f"{r.peer_value:.4g} {r.unit}" if r.peer_value is not None else ""
        met = "" if r.met is None else ("yes" if r.met else "NO")
        lines.append(
            f"| {r.section} | {r.environment} | {r.name} | {r.value:.4g} {r.unit} | {r.peer} "
            f"| {peer_value} "
            f"| {ratio} | {r.target} | {met} |"
        )
    return "\n".join(lines)


def _run_section(name: str, environment: str) -> list[Row]:
    """The rows of section ``name``, measured in a fresh process in ``environment``."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "rows.json"
        subprocess.run([sys.executable, "-m", "benchmarks.run", "--child", name,
                        "--rows-out", str(out)], check=True, env=_environment(environment))
        return [Row(**{**row, "environment": environment})
                for row in json.loads(out.read_text())]


def _child(name: str, rows_out: str) -> int:
    """Inside the fresh process: run one section and write its rows as JSON."""
    from dataclasses import asdict

    rows = importlib.import_module(SECTIONS[name]).run()
    Path(rows_out).write_text(json.dumps([asdict(r) for r in rows]))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="results/bench")
    parser.add_argument("--only", nargs="*", choices=sorted(SECTIONS))
    parser.add_argument("--environments", nargs="*", choices=ENVIRONMENTS,
                        default=list(ENVIRONMENTS))
    parser.add_argument("--child", choices=sorted(SECTIONS), help=argparse.SUPPRESS)
    parser.add_argument("--rows-out", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        return _child(args.child, args.rows_out)
    from uuvkit.io import atomic_write_json, atomic_write_text

    rows: list[Row] = []
    for name in dict.fromkeys(args.only or SECTIONS):  # a section named twice runs once
        for environment in dict.fromkeys(args.environments):
            start = time.perf_counter()
            print(f"== {name} ({environment} threads)", flush=True)
            section_rows = _run_section(name, environment)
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
        "environments": {e: {k: _environment(e).get(k) for k in THREAD_VARIABLES}
                         for e in args.environments},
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
