"""Experiments: the one runner (seeds, records, resume, joblib / Dask) and the tables built on it.

Importing this package is cheap; each name loads its module on first use::

    from uuvkit.experiments import run_experiment, make_specs, load_records, records_table
"""

from __future__ import annotations

from uuvkit._lazy import lazy_exports

_EXPORTS = {
    "run_experiment": "uuvkit.experiments.runner",
    "ExperimentResult": "uuvkit.experiments.runner",
    "ExperimentInterrupted": "uuvkit.experiments.runner",
    "as_specs": "uuvkit.experiments.runner",
    "RunSpec": "uuvkit.experiments.records",
    "make_specs": "uuvkit.experiments.records",
    "derive_seed": "uuvkit.experiments.records",
    "load_records": "uuvkit.experiments.records",
    "records_table": "uuvkit.experiments.records",
    "table_csv": "uuvkit.experiments.records",
    "VOLATILE_FIELDS": "uuvkit.experiments.records",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports("uuvkit.experiments", _EXPORTS, globals())
