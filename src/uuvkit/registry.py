"""One registry pattern for the kinds the pipeline dispatches on (solids, controllers,
allocators): a name -> entry table that refuses an unknown name with one typed line.

A new kind is its own module plus one :meth:`Registry.register` line; code that dispatches
looks the kind up (:meth:`Registry.get`) instead of switching on it, so an unknown kind raises
:class:`~uuvkit.errors.UnknownKindError` (naming the known kinds) rather than being taken for
another. Entries name their code as ``"module:attribute"`` strings (:func:`load`), so that a
registry costs no import (numba kernels load when a kind is first used).
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from functools import cache
from typing import Any, Generic, TypeVar

from uuvkit.errors import InvalidInputError, UnknownKindError
from uuvkit.validation import describe

T = TypeVar("T")


class Registry(Generic[T]):
    """Entries of one family by name, in registration order.

    Parameters
    ----------
    family
        What the kinds are, for the error message (``"solid kind"``).
    field
        The field named by the error (``"kind"``).
    error
        The error raised for an unknown name: :class:`~uuvkit.errors.UnknownKindError`, or
        the input error of the stage whose files name the kind (``SceneError`` for obstacle
        types read from a scene file).
    """

    def __init__(self, family: str, field: str = "kind",
                 error: type[InvalidInputError] = UnknownKindError) -> None:
        self.family = family
        self.field = field
        self.error = error
        self._entries: dict[str, T] = {}

    def register(self, name: str, entry: T, *, replace: bool = False) -> T:
        """Add ``entry`` under ``name`` (an existing name only with ``replace=True``)."""
        if not isinstance(name, str) or not name:
            raise UnknownKindError(f"a {self.family} needs a non-empty name, got {name!r}",
                                   field=self.field)
        if name in self._entries and not replace:
            raise UnknownKindError(f"{self.family} {name!r} is registered already",
                                   field=self.field)
        self._entries[name] = entry
        return entry

    def unregister(self, name: str) -> None:
        """Remove ``name`` (a toy kind a test registered); unknown names raise."""
        self.get(name)
        del self._entries[name]

    def get(self, name: str, field: str | None = None) -> T:
        """The entry of ``name``; otherwise the registry's error (an
        :class:`~uuvkit.errors.UnknownKindError` by default) naming ``field`` (default: the
        registry's) and the known kinds."""
        try:
            return self._entries[name]
        except (KeyError, TypeError):
            known = ", ".join(self._entries)
            shown = repr(name) if isinstance(name, str) else describe(name)
            raise self.error(f"unknown {self.family} {shown}; known: {known}",
                             field=field or self.field) from None

    def names(self) -> tuple[str, ...]:
        """The registered names, in registration order."""
        return tuple(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(tuple(self._entries))

    def __len__(self) -> int:
        return len(self._entries)


@cache
def load(spec: str) -> Any:
    """The object a ``"package.module:attribute"`` string names (imported on first use)."""
    module, _, attribute = spec.partition(":")
    return getattr(importlib.import_module(module), attribute)
