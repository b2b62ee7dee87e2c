"""The registry of controllers by name (``"pid"``, ``"t1"``, ``"it2"``): their parameter class
and where each channel's gains sit in its tuning vector.

A parameter class has ``kind_code`` and ``packed()`` (the flat array the compiled closed loop
reads, :mod:`uuvkit.control.layout`), ``hand_tuned(model)``, ``from_mapping``/``to_mapping`` and
``to_vector``/``with_vector`` (:class:`uuvkit.control.params.ControllerParams`). A new
controller whose compiled form is one of the loop's kernels (a new parametrisation, another
tuning) is its class plus one :func:`register_controller` line; tuning and loading find it by
name, and an unknown name raises a :class:`~uuvkit.errors.ParameterError` naming the known ones.
A new *kernel* is a branch in :func:`uuvkit.control.kernels.controller_output` (docs/DEVELOPING.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from uuvkit.errors import ParameterError
from uuvkit.registry import Registry, load


@dataclass(frozen=True, kw_only=True)
class ControllerKind:
    """One controller.

    Attributes
    ----------
    params
        Its parameter class, or ``"module:Class"`` naming it (imported on first use).
    first_gain
        Index in ``to_vector()`` of channel 0's three (log) gains; channel c's are at
        ``first_gain + 3 c`` (what tuning freezes on an axis without authority).
    """

    params: str | type
    first_gain: int

    def params_type(self) -> Any:
        """The parameter class."""
        return load(self.params) if isinstance(self.params, str) else self.params

    def channel_coordinates(self, channel: int) -> list[int]:
        """The indices of channel ``channel``'s gains in the tuning vector."""
        first = self.first_gain + 3 * channel
        return [first, first + 1, first + 2]


#: Controller name -> its kind.
CONTROLLERS: Registry[ControllerKind] = Registry("controller", field="controller",
                                                 error=ParameterError)


def register_controller(name: str, kind: ControllerKind, *, replace: bool = False) -> None:
    """Add a controller under ``name``."""
    CONTROLLERS.register(name, kind, replace=replace)


def controller_kind(name: str) -> ControllerKind:
    """The controller ``name``; a ``ParameterError`` naming the known ones otherwise."""
    return CONTROLLERS.get(name)


def controller_name(params: Any) -> str:
    """The registered name of the controller whose parameter class ``params`` is an instance of
    (``"it2"`` for :class:`~uuvkit.control.params.IT2Params`); the class name if none is."""
    for name in CONTROLLERS:
        if type(params) is controller_kind(name).params_type():
            return name
    return type(params).__name__


register_controller("pid", ControllerKind(params="uuvkit.control.params:PIDParams",
                                          first_gain=0))
register_controller("t1", ControllerKind(params="uuvkit.control.params:T1Params",
                                         first_gain=11))
register_controller("it2", ControllerKind(params="uuvkit.control.params:IT2Params",
                                          first_gain=11))
