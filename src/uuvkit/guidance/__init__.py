"""Guidance: reference signals for the six channels.

- :func:`path_reference`: constant speed along a planned curve (eq. 68-70).
- :func:`tuning_reference`: seeded sums of sinusoids and steps in all six channels (section 3.4),
  the signal the controllers are tuned on.
"""

from uuvkit.guidance.path import ArcLengthTable, path_reference
from uuvkit.guidance.reference import Reference
from uuvkit.guidance.tuning import TuningReferenceSpec, tuning_reference

__all__ = [
    "ArcLengthTable",
    "Reference",
    "TuningReferenceSpec",
    "path_reference",
    "tuning_reference",
]
