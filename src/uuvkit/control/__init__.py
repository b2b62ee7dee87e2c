"""Controllers: error transforms (eq. 32-36), PID, type-1 and interval type-2 fuzzy (eq. 37-47).

- :func:`tracking_error`: body-frame position error o_T, axis-angle attitude error o_R, rates.
- :class:`PIDParams`, :class:`T1Params`, :class:`IT2Params`: the 18 / 29 / 31 tuned variables,
  with the optimiser's vector (eq. 47 holds for every vector) and JSON mappings.
- :func:`controller_output`: the plain (numpy) six-channel command; :func:`t1_inference`,
  :func:`it2_inference`: one fuzzy inference on normalised inputs.
- :func:`center_of_sets`: exact centre-of-sets type reduction (eq. 45) for any N rules.
- :mod:`uuvkit.control.kernels` (numba, loaded on first use): compiled versions of all of the
  above for closed-loop simulation; :mod:`uuvkit.control.layout`: their packed layout.
"""

from uuvkit.control.controllers import (
    CONTROLLERS,
    ControllerKind,
    controller_kind,
    register_controller,
)
from uuvkit.control.error_transform import tracking_error
from uuvkit.control.fuzzy import controller_output, it2_inference, memberships, t1_inference
from uuvkit.control.params import (
    CHANNELS,
    ControllerParams,
    FuzzyScaling,
    IT2Params,
    PIDGains,
    PIDParams,
    T1Params,
)
from uuvkit.control.type_reduction import center_of_sets

__all__ = [
    "CHANNELS",
    "CONTROLLERS",
    "ControllerKind",
    "ControllerParams",
    "FuzzyScaling",
    "IT2Params",
    "PIDGains",
    "PIDParams",
    "T1Params",
    "center_of_sets",
    "controller_kind",
    "controller_output",
    "it2_inference",
    "memberships",
    "register_controller",
    "t1_inference",
    "tracking_error",
]
