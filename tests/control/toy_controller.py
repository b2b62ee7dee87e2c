"""A toy controller for the registry test: the PID at half its hand-tuned gains (a softer
loop). One class; ``test_controller_registry.py`` adds it with one
:func:`uuvkit.control.register_controller` line. Its compiled form is the PID kernel's."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, ClassVar

from uuvkit.control import PIDParams

NAME = "toy-soft-pid"


@dataclass(frozen=True, kw_only=True)
class SoftPIDParams(PIDParams):
    kind: ClassVar[str] = NAME

    @classmethod
    def hand_tuned(cls, model: Any = None) -> SoftPIDParams:
        base = PIDParams.hand_tuned(model)
        halved = {axis: replace(getattr(base, axis), kp=0.5 * getattr(base, axis).kp,
                                ki=0.5 * getattr(base, axis).ki, kd=0.5 * getattr(base, axis).kd)
                  for axis in ("surge", "sway", "heave", "roll", "pitch", "yaw")}
        return cls(**halved, derivative_weight=base.derivative_weight)
