"""The registry of allocators by name: what ``saturation=`` (and a vehicle file's ``allocator``)
may say, and the factory that builds each.

A factory takes the vehicle (a :class:`uuvkit.vehicle.VehicleModel`: its ``allocation`` and
``params.thrusters``) and the thrust range ``lower, upper (n,)`` (N), and returns an
:class:`~uuvkit.vehicle.allocation.Allocator` whose ``compiled()`` kind the closed loop's kernel
runs. The entries are ``"module:function"`` strings, so this module imports nothing (the vehicle
parameters validate their ``allocator`` against :data:`ALLOCATORS` without a ring). A new
allocator is its factory plus one :func:`register_allocator` line; an unknown name raises an
:class:`~uuvkit.errors.InvalidInputError` naming the known ones.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from uuvkit.errors import InvalidInputError
from uuvkit.registry import Registry, load

#: (vehicle, lower, upper) -> an Allocator.
AllocatorFactory = Callable[[Any, Any, Any], Any]

#: Allocator name -> its factory (or a ``"module:function"`` naming it).
ALLOCATORS: Registry[str | AllocatorFactory] = Registry("allocator", field="saturation",
                                                        error=InvalidInputError)


def register_allocator(name: str, factory: str | AllocatorFactory, *,
                       replace: bool = False) -> None:
    """Add an allocator under ``name`` (``"auto"`` is reserved: the vehicle's own)."""
    if name == "auto":
        raise InvalidInputError("'auto' is reserved: it names the vehicle's own allocator",
                                field="saturation")
    ALLOCATORS.register(name, factory, replace=replace)


def allocator_factory(name: str, field: str = "saturation") -> AllocatorFactory:
    """The factory of ``name`` (imported on first use)."""
    entry = ALLOCATORS.get(name, field=field)
    return load(entry) if isinstance(entry, str) else entry  # type: ignore[no-any-return]


def saturations() -> tuple[str, ...]:
    """What ``saturation=`` accepts: ``"auto"`` and every registered allocator."""
    return ("auto", *ALLOCATORS.names())


register_allocator("scale", "uuvkit.vehicle.allocation:scale_allocator")
register_allocator("clip", "uuvkit.vehicle.allocation:clip_allocator")
register_allocator("constrained", "uuvkit.vehicle.allocation:constrained_allocator_of")
