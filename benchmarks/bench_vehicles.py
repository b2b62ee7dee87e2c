"""Real vehicles (issue 14): BlueROV2-Heavy with IT2FLC and the constrained allocation.

* a 60 s closed loop at 100 Hz (RK4 dt 0.01 s, eight T200s, bounded least-squares allocation
  every sample): target at least 1000x faster than real time;
* one allocation in the loop: the compiled active-set kernel timed inside a compiled loop over
  the wrenches the closed loop asked for, scaled by 1, 2 and 4 (so a share of the calls
  saturate and run the active set): target at most 2 us per call, reported for all calls and
  separately for the calls within the limits (the unconstrained shortcut) and those that hit a
  limit (the active set), since the mean is dominated by the shortcut;
* a 1000-evaluation Nelder-Mead tuning of the IT2FLC on it, one process: target <= 60 s.
"""

from __future__ import annotations

import time

import numpy as np

from benchmarks.harness import Row, best_time


def _loop_kernel():  # type: ignore[no-untyped-def]
    from numba import njit

    from uuvkit.vehicle.allocation_kernels import allocate_into

    @njit(cache=False)
    def run_all(kind, matrix, lower, upper, taus, out):  # type: ignore[no-untyped-def]
        total = 0.0
        for k in range(taus.shape[0]):
            allocate_into(kind, matrix, lower, upper, taus[k], out)
            total += out[0]
        return total

    return run_all


def run() -> list[Row]:
    from uuvkit import vehicle
    from uuvkit.guidance import TuningReferenceSpec, tuning_reference
    from uuvkit.simulation import simulate
    from uuvkit.simulation.tuning import shipped_params

    rows = []
    model = vehicle.preset("BlueROV2-Heavy")
    it2 = shipped_params("it2", model)
    ref60 = tuning_reference(TuningReferenceSpec(duration=60.0, sample_time=0.01))
    simulate(model, it2, tuning_reference(TuningReferenceSpec(duration=1.0)))  # compile
    wall = best_time(lambda: simulate(model, it2, ref60), repeat=7)
    rows.append(Row("vehicles", "BlueROV2-Heavy 60 s IT2FLC closed loop, constrained "
                    "allocation, 100 Hz", wall * 1e3, "ms", peer="real time",
                    peer_value=60_000.0, higher_is_better=False, target=">= 1000x real time",
                    met=60.0 / wall >= 1000.0,
                    note=f"{60.0 / wall:.0f}x faster than real time"))

    rows += allocation_rows(model, simulate(model, it2, ref60).thrusts)
    rows += tuning_rows(model)
    return rows


def allocation_rows(model, thrusts) -> list[Row]:  # type: ignore[no-untyped-def]
    """The constrained allocation per call over the wrenches of ``thrusts`` (a closed loop's),
    scaled by 1, 2 and 4: all calls, those within the limits and those that hit one."""
    rows = []
    wrenches = thrusts @ model.configuration_matrix().T
    taus = np.ascontiguousarray(np.vstack([wrenches, 2.0 * wrenches, 4.0 * wrenches]))
    compiled = model.allocator(saturation="constrained").compiled()
    out = np.empty(model.n_thrusters)
    kernel = _loop_kernel()
    kernel(compiled.kind, compiled.matrix, compiled.lower, compiled.upper, taus[:10], out)
    lower, upper = compiled.lower, compiled.upper
    free = compiled.matrix[:, :6] @ taus.T
    hits = np.any((free.T < lower) | (free.T > upper), axis=1)

    def per_call(chosen: np.ndarray) -> float:
        """us per call over the wrenches ``chosen`` (a compiled loop over them)."""
        batch = np.ascontiguousarray(chosen)
        return best_time(lambda: kernel(compiled.kind, compiled.matrix, lower, upper, batch,
                                        out), repeat=7) / batch.shape[0] * 1e6

    mixed, shortcut, limited = per_call(taus), per_call(taus[~hits]), per_call(taus[hits])
    share = 100.0 * float(np.mean(hits))
    rows.append(Row("vehicles", "constrained allocation, one call in a compiled loop "
                    "(8 thrusters), all calls", mixed, "us", higher_is_better=False,
                    target="<= 2 us", met=mixed <= 2.0,
                    note=f"{share:.0f} % of the calls hit a limit and run the active set"))
    # the mean hides the calls that matter when thrust saturates: report both kinds
    rows.append(Row("vehicles", "constrained allocation: calls within the limits "
                    "(unconstrained shortcut)", shortcut, "us", higher_is_better=False,
                    note=f"{100.0 - share:.0f} % of the calls"))
    rows.append(Row("vehicles", "constrained allocation: calls that hit a limit (active set)",
                    limited, "us", higher_is_better=False, target="<= 2 us",
                    met=limited <= 2.0, note=f"{share:.0f} % of the calls"))

    return rows


def tuning_rows(model) -> list[Row]:  # type: ignore[no-untyped-def]
    """A 1000-evaluation Nelder-Mead tuning of the IT2FLC on ``model``."""
    from uuvkit import control
    from uuvkit.simulation.tuning import TuningSetup, tune

    rows = []
    start = time.perf_counter()
    tuned = tune("it2", setup=TuningSetup(evaluations=1000), vehicle=model,
                 start=control.IT2Params.hand_tuned(model))
    elapsed = time.perf_counter() - start
    rows.append(Row("vehicles", "BlueROV2-Heavy IT2FLC Nelder-Mead tuning, 1000 evaluations",
                    elapsed, "s", target="<= 60 s", met=elapsed <= 60,
                    higher_is_better=False,
                    note=f"J {tuned.initial_J:.4g} -> {tuned.J:.4g}"))
    return rows
