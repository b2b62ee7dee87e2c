"""Robust planning as users run it (issue 26): env 3 (holed-wall) while another process uses a
core.

* ``uuvkit.plan("holed-wall", mode="robust")`` in-process, the kernels compiled: the median of
  5 runs idle and with one busy core beside it; target <= 0.5 s with the busy core;
* ``uuvkit plan holed-wall --mode robust --no-figures`` against ``python -c "import numpy,
  scipy.optimize"``, both measured with the busy core: target <= 2x that start-up; beside
  them the floor of any command that runs a cached numba kernel: numpy, scipy.optimize and
  numba imported and numba's CPU target initialised (what loading the first cached kernel
  does), with no uuvkit code at all. uuvkit's bytecode is compiled first, as an installed
  package has it (:func:`benchmarks.harness.compile_uuvkit`).

The CLI runs the kernels ``make venv`` compiled ahead of time (:mod:`uuvkit.jit`, docs/kernels.md),
so it imports no numba; beside it the same command with ``UUVKIT_AOT=0`` (numba's JIT loading
its cached kernels, as before the build), whose floor is the numba row.

``benchmarks.run`` runs this section in both thread environments; the target is the one of the
``default`` environment (no thread variables set), where the robust polish's small SLSQP work
used to lose most of its time to a multithreaded BLAS (now scoped to one thread,
:func:`uuvkit.planning.pipeline.small_blas`).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from benchmarks.bench_cli import _uuvkit
from benchmarks.harness import Row, command_time, compile_uuvkit

#: Seconds of a robust env-3 plan in-process with a busy core, and the CLI's multiple of start-up.
IN_PROCESS_TARGET = 0.5
CLI_TARGET = 2.0
#: numpy, scipy.optimize and numba with its CPU target initialised: the start-up every process
#: pays before its first cached kernel runs (numba's ``load_overload`` refreshes the target,
#: installing every typing and lowering registry), before any uuvkit code.
NUMBA_FLOOR = ("import numpy, scipy.optimize, numba; "
               "from numba.core.registry import cpu_target; cpu_target.target_context.refresh()")


@contextmanager
def busy_core() -> Iterator[None]:
    """Another process spinning on one core for the duration (ended by its own handle)."""
    spinner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.2)  # let it start spinning
        yield
    finally:
        spinner.kill()
        spinner.wait()


def _median_plan(repeat: int) -> float:
    import uuvkit

    walls = []
    for _ in range(repeat):
        start = time.perf_counter()
        uuvkit.plan("holed-wall", mode="robust")
        walls.append(time.perf_counter() - start)
    return statistics.median(walls)


def run(repeat: int = 5) -> list[Row]:
    import uuvkit

    uuvkit.plan("holed-wall", mode="robust")  # compile (or load the cached kernels)
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "unset")
    idle = _median_plan(repeat)
    with busy_core():
        loaded = _median_plan(repeat)
    rows = [
        Row("robust-load", "uuvkit.plan('holed-wall', mode='robust') in-process, idle (median)",
            idle, "s", higher_is_better=False, note=f"OPENBLAS_NUM_THREADS={threads}"),
        Row("robust-load", "uuvkit.plan('holed-wall', mode='robust') in-process, one busy core "
            "beside it (median)", loaded, "s", higher_is_better=False,
            target=f"<= {IN_PROCESS_TARGET:g} s", met=loaded <= IN_PROCESS_TARGET,
            note=f"OPENBLAS_NUM_THREADS={threads}")]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    jit_env = {**env, "UUVKIT_AOT": "0"}
    from uuvkit import jit

    served = "the ahead-of-time kernels" if jit.served() is not None else (
        "numba's JIT: no current ahead-of-time build (make venv)")
    compile_uuvkit()
    with tempfile.TemporaryDirectory() as tmp:
        argv = [*_uuvkit(), "plan", "holed-wall", "--mode", "robust", "--no-figures",
                "--out", str(Path(tmp) / "plan"), "--force"]
        command_time(argv, repeat=1, env=env)  # warm the kernel cache
        command_time(argv, repeat=1, env=jit_env)
        with busy_core():
            baseline = command_time([sys.executable, "-c", "import numpy, scipy.optimize"],
                                    repeat=repeat, env=env)
            floor = command_time([sys.executable, "-c", NUMBA_FLOOR], repeat=repeat, env=env)
            wall = command_time(argv, repeat=repeat, env=env)
            jit_wall = command_time(argv, repeat=repeat, env=jit_env)
    rows.append(Row("robust-load", "uuvkit plan holed-wall --mode robust --no-figures, one "
                    "busy core beside it", wall, "s",
                    peer="python -c 'import numpy, scipy.optimize' (same load)",
                    peer_value=baseline, higher_is_better=False,
                    target=f"<= {CLI_TARGET:g}x baseline", met=wall <= CLI_TARGET * baseline,
                    note=f"{wall / baseline:.2f}x the start-up; kernels: {served}"))
    rows.append(Row("robust-load", "the same with UUVKIT_AOT=0 (numba's JIT loads its cached "
                    "kernels), one busy core beside it", jit_wall, "s",
                    peer="python -c 'import numpy, scipy.optimize' (same load)",
                    peer_value=baseline, higher_is_better=False,
                    note=f"{jit_wall / baseline:.2f}x the start-up"))
    rows.append(Row("robust-load", "python -c 'import numpy, scipy.optimize, numba' with "
                    "numba's CPU target initialised (the floor of a command running a cached "
                    "kernel), one busy core beside it", floor, "s",
                    peer="python -c 'import numpy, scipy.optimize' (same load)",
                    peer_value=baseline, higher_is_better=False,
                    note=f"{floor / baseline:.2f}x the start-up; the CLI spends "
                         f"{wall - floor:.2f} s beyond it"))
    return rows
