"""Compiled kernels: numba's just-in-time compiler, or the same kernels compiled ahead of time.

Every kernel module decorates its kernels with :func:`njit` from here. Without an
ahead-of-time build this *is* ``numba.njit``: a numba dispatcher, compiled on its first call and
cached on disk. Any command that runs a kernel then first pays numba's own start-up (its typing
and lowering registries are built before the first cached kernel loads): about 0.5 s, the
"numba floor" of docs/benchmarks.md, as long as numpy and scipy.optimize's import together.

``python -m uuvkit.cli.aot`` (run by ``make venv``) compiles the kernels marked
``ahead_of_time=True`` into the extension module ``uuvkit._aot_kernels``, for the argument types
the planning workload calls them with (:mod:`uuvkit.cli.aot`), from the same definitions. While
the package's sources are the ones it was built from, such a kernel is served from that module
whenever its arguments have exactly a compiled signature's types, and numba is not imported at
all until some kernel without a matching compiled signature is called (that one is compiled by
numba as before, at its first call). Results are the same bit for bit: the same numba front end
and LLVM compile the same code, without fast-math either way (tests/test_aot.py compares them).

Arguments are checked here before the compiled code sees them: numba's ahead-of-time entry
points unbox an array without checking its dtype, so a float32 array would be read as float64
memory. A mismatch of type, dtype, dimension, layout, alignment or writability goes to numba's
JIT instead, which types it exactly as it always has.

``UUVKIT_AOT=0`` in the environment turns the ahead-of-time kernels off (everything is numba's
JIT); the build sets it for itself.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import json
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

F = TypeVar("F", bound=Callable[..., Any])

#: The extension module the build writes, and its manifest (what it was built from, its exports).
AOT_MODULE = "uuvkit._aot_kernels"
PACKAGE_DIR = Path(__file__).resolve().parent
MANIFEST = PACKAGE_DIR / "_aot_kernels.json"
MANIFEST_FORMAT = 1
#: Largest manifest and module read (sizes checked before reading: the build writes about
#: 12 KB and 0.9 MB; anything far larger is not its output, and is not read into memory).
MAX_MANIFEST_BYTES = 1 << 20
MAX_MODULE_BYTES = 64 << 20
#: The switch: "0" serves every kernel by numba's JIT.
ENVIRONMENT_SWITCH = "UUVKIT_AOT"

#: Kernels marked ``ahead_of_time=True`` as numba dispatchers (filled while JIT serves them; the
#: build reads their signatures after its workload).
MARKED: list[Any] = []
#: Kernels this process handed to numba's JIT while the build served (qualified names, in
#: order): what a command still compiles or loads from numba's cache.
JIT_SERVED: list[str] = []

_INT64 = (-(2**63), 2**63)
#: numpy's array flag bits (``ndarray.flags.num``: NPY_ARRAY_C_CONTIGUOUS, _ALIGNED, _WRITEABLE).
_C_CONTIGUOUS, _ALIGNED, _WRITEABLE = 0x1, 0x100, 0x400


@dataclass(frozen=True, kw_only=True)
class ArgSpec:
    """One argument of a compiled signature, as numba's ``typeof`` would type the value.

    ``kind`` is "array", "float64", "int64", "bool" or "generator"; an array has ``dtype`` (a
    numpy name), ``ndim``, ``contiguous`` (numba layout "C"), ``readonly`` and ``aligned``.
    """

    kind: str
    dtype: str = ""
    ndim: int = 0
    contiguous: bool = False
    readonly: bool = False
    aligned: bool = True

    def accepts(self, value: Any) -> bool:
        """Whether numba would type ``value`` as this argument (the compiled code may run)."""
        return self.checker()(value)

    def checker(self) -> Callable[[Any], bool]:
        """:meth:`accepts` as a closure over its constants (a kernel call checks every
        argument: one flags word instead of four flag lookups, dtypes not parsed per call)."""
        if self.kind == "array":
            dtype, ndim = np.dtype(self.dtype), self.ndim
            mask = _WRITEABLE | _ALIGNED | (_C_CONTIGUOUS if self.contiguous else 0)
            want = ((0 if self.readonly else _WRITEABLE) | (_ALIGNED if self.aligned else 0)
                    | (_C_CONTIGUOUS if self.contiguous else 0))

            def array(value: Any) -> bool:
                return (isinstance(value, np.ndarray) and value.ndim == ndim
                        and value.dtype == dtype and (value.flags.num & mask) == want)
            return array
        if self.kind == "int64":
            return lambda value: ((type(value) is int and _INT64[0] <= value < _INT64[1])
                                  or type(value) is np.int64)
        types = {"float64": (float, np.float64), "bool": (bool, np.bool_),
                 "generator": (np.random.Generator,)}.get(self.kind, ())
        return lambda value: type(value) in types

    def to_json(self) -> dict[str, Any]:
        """The manifest's record of this argument."""
        return {"kind": self.kind, "dtype": self.dtype, "ndim": self.ndim,
                "contiguous": self.contiguous, "readonly": self.readonly,
                "aligned": self.aligned}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ArgSpec:
        """An argument read back from the manifest."""
        return cls(kind=str(data["kind"]), dtype=str(data["dtype"]), ndim=int(data["ndim"]),
                   contiguous=bool(data["contiguous"]), readonly=bool(data["readonly"]),
                   aligned=bool(data["aligned"]))


#: One compiled entry point with the arguments it takes.
Compiled = tuple[Callable[..., Any], tuple[ArgSpec, ...]]


#: One compiled entry point with the checks of its arguments.
Checked = tuple[Callable[..., Any], tuple[Callable[[Any], bool], ...]]


class Kernel:
    """A kernel while the ahead-of-time build serves: its compiled entry points, and numba's JIT
    of the same function for any other arguments (made at the first such call).

    Calls from Python try each compiled signature, then the JIT. Inside other numba code (a JIT
    kernel naming this one) numba sees the JIT dispatcher: ``_numba_type_`` is numba's hook for
    the type of a value it does not know, and ``targetoptions``/``py_func`` are what its
    inlining pass reads, so ``inline="always"`` still inlines.
    """

    def __init__(self, function: Callable[..., Any], options: dict[str, Any],
                 compiled: Sequence[Compiled]) -> None:
        self.py_func = function
        self._options = dict(options)
        #: What numba's inliner reads of a dispatcher (``inline`` among them).
        self.targetoptions = {"nopython": True, **options}
        self.compiled = tuple(compiled)
        self._checked: tuple[Checked, ...] = tuple(
            (entry, tuple(spec.checker() for spec in specs)) for entry, specs in self.compiled)
        self._dispatcher: Any = None
        functools.update_wrapper(self, function)

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        if not kwargs:
            for entry, checks in self._checked:
                if len(args) != len(checks):
                    continue
                for check, value in zip(checks, args):  # noqa: B905 - the lengths are equal
                    if not check(value):
                        break
                else:
                    return entry(*args)
        return self.dispatcher(*args, **kwargs)

    @property
    def dispatcher(self) -> Any:
        """numba's JIT dispatcher of the same function (imports numba at its first use)."""
        if self._dispatcher is None:
            import numba

            JIT_SERVED.append(qualified_name(self.py_func))
            self._dispatcher = numba.njit(**self._options)(self.py_func)
        return self._dispatcher

    @property
    def _numba_type_(self) -> Any:
        from numba.core import types

        return types.Dispatcher(self.dispatcher)

    def __repr__(self) -> str:
        return (f"<uuvkit kernel {self.py_func.__module__}.{self.py_func.__qualname__}: "
                f"{len(self.compiled)} compiled signature(s)>")


def qualified_name(function: Callable[..., Any]) -> str:
    """``module.name`` of a kernel: its key in the manifest."""
    return f"{function.__module__}.{function.__qualname__}"


def source_digest(root: Path = PACKAGE_DIR) -> str:
    """sha256 of every ``.py`` file under ``root`` (paths and contents), in path order.

    Any edit anywhere makes a build stale: a kernel reads module constants and other modules'
    kernels at compile time, so its own file is not enough (about 8 ms for the package).
    """
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


@dataclass(frozen=True, kw_only=True)
class Served:
    """The loaded ahead-of-time build: each kernel's compiled entry points by qualified name."""

    exports: dict[str, tuple[Compiled, ...]]

    def compiled(self, name: str) -> tuple[Compiled, ...]:
        """The entry points of one kernel (none if the build has no signature of it)."""
        return self.exports.get(name, ())


def load_served(manifest_path: Path = MANIFEST, root: Path = PACKAGE_DIR,
                module: str = AOT_MODULE) -> Served | None:
    """The build, if it is there and was made from these sources with the installed numba
    and numpy; None otherwise (then numba's JIT serves everything, as without a build).

    The module file is the one the manifest names beside it, with the sha256 it records: a
    truncated file would crash the process when loaded (the loader maps what its header claims),
    and another build's module would run code these sources do not describe.
    """
    try:
        if manifest_path.stat().st_size > MAX_MANIFEST_BYTES:
            return None
        manifest = json.loads(manifest_path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(manifest, dict) or manifest.get("format") != MANIFEST_FORMAT:
        return None
    if manifest.get("numpy") != np.__version__:
        return None
    # numba's own version without importing it: the build records its distribution's folder
    if not all(Path(p).exists() for p in manifest.get("requires", [])):
        return None
    if manifest.get("digest") != source_digest(root):
        return None
    try:
        path = manifest_path.parent / str(manifest["module"])
        if path.stat().st_size > MAX_MODULE_BYTES:
            return None
        if hashlib.sha256(path.read_bytes()).hexdigest() != manifest["module_sha256"]:
            return None
        extension = _load_module(module, path)
        exports = {
            str(name): tuple((getattr(extension, entry["symbol"]),
                              tuple(ArgSpec.from_json(arg) for arg in entry["args"]))
                             for entry in entries)
            for name, entries in manifest["exports"].items()}
    except (OSError, ImportError, AttributeError, KeyError, TypeError, ValueError):
        return None  # not the build this manifest describes: the JIT serves
    return Served(exports=exports)


def _load_module(name: str, path: Path) -> Any:
    """Import the module file ``path`` as ``name`` (that file, not the first of that name on
    the import path)."""
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load {path}")
    loaded = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(loaded)
    sys.modules[name] = loaded
    return loaded


@functools.cache
def served() -> Served | None:
    """The ahead-of-time build of this process (read once), or None."""
    if os.environ.get(ENVIRONMENT_SWITCH, "") == "0":
        return None
    return load_served()


def njit(*, cache: bool = True, inline: str = "never",
         ahead_of_time: bool = False) -> Callable[[F], F]:
    """``numba.njit(cache=..., inline=...)``, served ahead of time where built.

    Parameters
    ----------
    cache
        numba's on-disk cache of the JIT compilation.
    inline
        numba's ``inline`` option ("never" or "always").
    ahead_of_time
        Compile this kernel into the ahead-of-time build, for the signatures the build's
        workload calls it with (:mod:`uuvkit.cli.aot`). Mark the kernels a command calls from
        Python; the kernels they call are compiled into them.

    Returns
    -------
    decorator
        Makes a numba dispatcher without a build, a :class:`Kernel` with one.
    """
    options: dict[str, Any] = {"cache": cache}
    if inline != "never":
        options["inline"] = inline

    def decorate(function: F) -> F:
        build = served()
        if build is None:
            import numba

            dispatcher = numba.njit(**options)(function)
            if ahead_of_time:
                MARKED.append(dispatcher)
            return dispatcher  # type: ignore[no-any-return]
        return Kernel(function, options, build.compiled(qualified_name(function)))  # type: ignore[return-value]

    return decorate
