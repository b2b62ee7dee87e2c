"""Experiments: the one runner (seeds, records, resume, joblib / Dask) and the tables built on it.

Importing this package is cheap; each name loads its module on first use::

    from uuvkit.experiments import run_experiment, make_specs, load_records, records_table
"""

from __future__ import annotations

import importlib
from typing import Any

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


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'uuvkit.experiments' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
