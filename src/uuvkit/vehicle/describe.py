"""A vehicle as compact, commented TOML (``uuvkit vehicle show``, :func:`save_vehicle`).

:func:`vehicle_toml` writes one line per field, vectors inline, each with its unit and, when the
vehicle cites one (``sources``), its source as a comment; the text loads back to an equal
:class:`~uuvkit.vehicle.params.VehicleParams`. :func:`authority_report` adds, as comment lines
(so the whole stays valid TOML), the controllable directions, the ones without authority and each
thruster's range.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from uuvkit.vehicle.allocation import AXES
from uuvkit.vehicle.params import THRUSTER_UNITS, UNITS, vehicle_toml

__all__ = ["THRUSTER_UNITS", "UNITS", "authority_report", "vehicle_toml"]

def authority_report(model: Any) -> str:
    """Comment lines: controllable directions, directions without authority, thrust limits."""
    auth = model.authority
    on = [AXES[i] for i in range(6) if auth.controllable[i]]
    lines = [f"# Authority: rank {auth.rank} of 6; controllable directions: {', '.join(on)}."]
    if auth.off_axes:
        for direction in auth.null_directions:
            text = ", ".join(f"{v:.4g}" for v in direction)
            lines.append(f"# No authority along [X, Y, Z, K, M, N] = [{text}] (unit wrench).")
        lines.append(f"# Controller channels off: {', '.join(auth.off_axes)} (tau masked).")
    else:
        lines.append("# Every direction has authority; no controller channel is off.")
    lower, upper = model.thrust_bounds()
    lines.append(f"# Thrust limits (N), allocator {model.params.allocator!r}:")
    for thruster, low, high in zip(model.params.thrusters, lower, upper, strict=True):
        lines.append(f"#   {thruster.name:<6} [{_limit_text(low)}, {_limit_text(high)}]")
    lines.append("# Each axis alone within those limits (the others held at zero):")
    units = ("N", "N", "N", "N m", "N m", "N m")
    for i, ((low, high), unit) in enumerate(zip(model.axis_limits(), units, strict=True)):
        reach = (f"[{_limit_text(low)}, {_limit_text(high)}] {unit}"
                 if model.authority.controllable[i] else "off")
        lines.append(f"#   {AXES[i]:<6} {reach}")
    return "\n".join(lines) + "\n"


def _limit_text(value: float) -> str:
    return f"{value:+.6g}" if np.isfinite(value) else ("-inf" if value < 0 else "+inf")
