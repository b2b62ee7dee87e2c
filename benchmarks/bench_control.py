"""Closed-loop and controller speed (issue 4 sec. 5): a 60 s IT2FLC run, 1000-evaluation tuning,
and one IT2 inference beside pyit2fls's IT2 TSK on the same 49-rule base and a plain numpy one.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from benchmarks.harness import Row, best_time


def _pyit2fls_system(params):
    """pyit2fls IT2TSK with our 7 + 7 interval MFs and the 49 crisp consequents of Table 1."""
    from pyit2fls import IT2FS, IT2TSK, max_s_norm, product_t_norm

    t1 = params.type1
    centres, upper, lower = t1.centres(), t1.widths(), params.lower_widths()
    domain = np.linspace(-1.0, 1.0, 3)

    def shape(i):
        if i == 0:
            return lambda x, p: 1.0 / (1.0 + np.exp(p[0] * (np.asarray(x) - p[1])))
        if i == 6:
            return lambda x, p: 1.0 / (1.0 + np.exp(-p[0] * (np.asarray(x) - p[1])))
        return lambda x, p: np.exp(-p[0] * (np.asarray(x) - p[1]) ** 2)

    sets = [IT2FS(domain, shape(i), [upper[i], centres[i]], shape(i), [lower[i], centres[i]],
                  check_set=False) for i in range(7)]
    system = IT2TSK(product_t_norm, max_s_norm)
    system.add_input_variable("o")
    system.add_input_variable("r")
    system.add_output_variable("u")
    levels = t1.levels()
    for i in range(7):
        for j in range(7):
            system.add_rule([("o", sets[i]), ("r", sets[j])],
                            [("u", {"const": float(levels[i + j]), "o": 0.0, "r": 0.0})])
    return system


def run() -> list[Row]:
    from uuvkit import control, vehicle
    from uuvkit.control import kernels
    from uuvkit.guidance import TuningReferenceSpec, tuning_reference
    from uuvkit.simulation import simulate
    from uuvkit.simulation.tuning import TuningSetup, tune

    rows = []
    model = vehicle.preset()
    it2 = control.IT2Params.hand_tuned()
    ref60 = tuning_reference(TuningReferenceSpec(duration=60.0, sample_time=0.01))
    simulate(model, it2, tuning_reference(TuningReferenceSpec(duration=1.0)))  # compile
    wall = best_time(lambda: simulate(model, it2, ref60), repeat=7)
    rows.append(Row("control", "60 s IT2FLC closed loop at 100 Hz (RK4 dt 0.01)", wall * 1e3,
                    "ms", peer="real time", peer_value=60_000.0, higher_is_better=False,
                    target="<= 60 ms", met=wall <= 0.060,
                    note=f"{60.0 / wall:.0f}x faster than real time (Fossen's PVS: 60-125x)"))
    start = time.perf_counter()
    result = tune("it2", setup=TuningSetup(evaluations=1000))
    elapsed = time.perf_counter() - start
    rows.append(Row("control", "IT2FLC Nelder-Mead tuning, 1000 evaluations", elapsed, "s",
                    target="<= 60 s", met=elapsed <= 60, higher_is_better=False,
                    note=f"J {result.initial_J:.4g} -> {result.J:.4g}"))

    # one inference on normalised inputs: unit gains, so the fuzzy core alone is timed
    unit = control.FuzzyScaling(input_gain=1.0, rate_gain=1.0, output_gain=1.0)
    t1 = dataclasses.replace(it2.type1, **{c: unit for c in control.CHANNELS})
    p = dataclasses.replace(it2, type1=t1, alpha=0.0)
    packed = np.ascontiguousarray(p.packed())
    o, r = 0.3, -0.2
    kernels.it2_channel(packed, 0, o, r)
    compiled = best_time(lambda: kernels.it2_channel(packed, 0, o, r), repeat=7, number=20_000)
    plain = best_time(lambda: control.it2_inference(p, o, r), repeat=5, number=200)
    errors = np.full(4096, o)
    rates = np.full(4096, r)
    zeros = np.zeros(4096)
    kernels.channel_outputs(p.kind_code, packed, 0, errors, rates, zeros)
    batched = best_time(lambda: kernels.channel_outputs(p.kind_code, packed, 0, errors, rates,
                                                        zeros), repeat=7, number=20) / 4096
    rows.append(Row("control", "one IT2 inference (49 rules), compiled, batch 1",
                    compiled * 1e6, "us", peer="plain numpy (ours)", peer_value=plain * 1e6,
                    higher_is_better=False))
    rows.append(Row("control", "one IT2 inference, compiled, batched (per sample)",
                    batched * 1e6, "us", higher_is_better=False))
    try:
        system = _pyit2fls_system(p)
    except ImportError:
        rows.append(Row("control", "one IT2 inference vs pyit2fls", compiled * 1e6, "us",
                        peer="pyit2fls (not installed)", higher_is_better=False))
        return rows
    peer = best_time(lambda: system.evaluate({"o": o, "r": r}), repeat=5, number=50)
    theirs = float(system.evaluate({"o": o, "r": r})["u"])
    ours = float(kernels.it2_channel(packed, 0, o, r))
    rows.append(Row("control", "one IT2 inference, compiled, vs pyit2fls IT2TSK (49 rules)",
                    compiled * 1e6, "us", peer="pyit2fls IT2TSK", peer_value=peer * 1e6,
                    higher_is_better=False,
                    note=f"outputs {ours:.12f} (ours) vs {theirs:.12f} (pyit2fls)"))
    return rows
