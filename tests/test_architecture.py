"""The pipeline runs one way: no import ring between modules, no import from a lower stage to a
higher one, no import between sibling stages (the partial order of docs/DEVELOPING.md)::

    vehicle | scene | optimize | guidance  <  control | planning  <  export | simulation
        <  experiments  <  report  <  cli

Every module of ``src/uuvkit`` is parsed with :mod:`ast` (nothing is imported). Which imports
count, and why:

* Every import counts for both checks: at module level, **inside a function** (a lazy import is
  still a dependency, it only moves the cost) and under ``if TYPE_CHECKING:`` (a module that
  names another's type knows about it; two modules that name each other's types are as tangled
  as two that import each other, so a ring is broken by a protocol or by moving the shared
  type down, not by hiding one side under ``TYPE_CHECKING``).
* ``from package import name`` is an edge to ``package.name`` when that is a module, to the
  module a lazy package export (``_EXPORTS = {"name": "uuvkit.x.y"}``) names when it is one,
  and to the package's ``__init__`` otherwise.
* Importing ``a.b.c`` also runs ``a/__init__`` and ``a/b/__init__``; those implicit edges are
  not counted (every submodule would otherwise be in a cycle with its package's ``__init__``
  re-exporting it, a pattern Python supports).

A stage is the first package under ``uuvkit`` (``uuvkit.planning.cost`` is in ``planning``);
the top-level modules (``errors``, ``io``, ``validation``, ``frames``, ``arrays``, ``registry``,
``jit``, ``_lazy`` and the root ``__init__``, which only holds ``__version__`` and string-named
lazy shortcuts) are the bottom.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "uuvkit"

#: The stages by level, bottom first (docs/DEVELOPING.md): a module may import its own stage
#: and the stages of lower levels, never a sibling of its own level.
LEVELS: tuple[tuple[str, ...], ...] = (
    ("",), ("vehicle", "scene", "optimize", "guidance"), ("control", "planning"),
    ("export", "simulation"), ("experiments",), ("report",), ("cli",),
)
#: The stages, bottom first, siblings in their documented order.
STAGES: tuple[str, ...] = tuple(stage for level in LEVELS for stage in level)
#: Top-level modules of the bottom stage ("" above).
BOTTOM = frozenset({"errors", "io", "validation", "frames", "arrays", "registry", "_lazy", "jit"})
#: The partial order as docs/DEVELOPING.md writes it.
ORDER_LINE = " < ".join(" | ".join(level) for level in LEVELS[1:])

Graph = Mapping[str, set[str]]

def module_files(root: Path = SRC / PACKAGE) -> dict[str, Path]:
    """Dotted module name -> file, for every ``.py`` under ``root``."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        modules[".".join(parts)] = path
    return modules


def _lazy_exports(tree: ast.Module) -> dict[str, str]:
    """Names a package's ``__init__`` exports lazily: ``{"name": "uuvkit.mod"}`` or
    ``{"name": ("uuvkit.mod", "attr")}`` dicts assigned at module level."""
    exports: dict[str, str] = {}
    for node in tree.body:
        value = node.value if isinstance(node, ast.Assign | ast.AnnAssign) else None
        if not isinstance(value, ast.Dict):
            continue
        for key, item in zip(value.keys, value.values, strict=True):
            if not (isinstance(key, ast.Constant) and isinstance(key.value, str)):
                continue
            if isinstance(item, ast.Tuple) and item.elts:
                item = item.elts[0]
            if isinstance(item, ast.Constant) and isinstance(item.value, str) and (
                    item.value.startswith(PACKAGE + ".")):
                exports[key.value] = item.value
    return exports


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _type_only_nodes(tree: ast.Module) -> set[int]:
    """ids of the nodes inside ``if TYPE_CHECKING:`` blocks (not their ``else``)."""
    inside: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for statement in node.body:
                inside.update(id(n) for n in ast.walk(statement))
    return inside


def _imports(tree: ast.Module, module: str, is_package: bool,
             typing_imports: bool) -> Iterable[tuple[str, str | None]]:
    """(imported module, imported name or None) for every import statement in ``tree``."""
    skip = set() if typing_imports else _type_only_nodes(tree)
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, None
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                if not is_package:
                    base = base[:-1]
                base = base[: len(base) - (node.level - 1)]
                target = ".".join([*base, node.module] if node.module else base)
            else:
                target = node.module or ""
            for alias in node.names:
                yield target, alias.name


def import_graph(root: Path = SRC / PACKAGE, *, typing_imports: bool = True
                 ) -> dict[str, set[str]]:
    """Module -> the uuvkit modules it imports (see the module docstring for the rules);
    ``typing_imports=False`` leaves out the imports under ``if TYPE_CHECKING:``."""
    files = module_files(root)
    trees = {name: ast.parse(path.read_text(encoding="utf-8"), str(path))
             for name, path in files.items()}
    lazy = {name: _lazy_exports(tree) for name, tree in trees.items()
            if files[name].name == "__init__.py"}
    graph: dict[str, set[str]] = {name: set() for name in files}
    for name, tree in trees.items():
        for target, imported in _imports(tree, name, files[name].name == "__init__.py",
                                        typing_imports):
            if target != PACKAGE and not target.startswith(PACKAGE + "."):
                continue
            if imported is not None and f"{target}.{imported}" in files:
                edge = f"{target}.{imported}"
            elif imported is not None and imported in lazy.get(target, {}):
                edge = lazy[target][imported]
            else:
                edge = target
            while edge not in files:  # ``import uuvkit.x.name``-style attribute paths
                edge = edge.rpartition(".")[0]
            if edge != name:
                graph[name].add(edge)
    return graph


def stage_of(module: str) -> str:
    """The pipeline stage of a dotted module name (``""``: the bottom)."""
    parts = module.split(".")
    if len(parts) == 1 or parts[1] in BOTTOM:
        return ""
    return parts[1]


def upward_imports(graph: Graph, levels: tuple[tuple[str, ...], ...] = LEVELS) -> list[str]:
    """Every edge from a lower stage to a higher one or between siblings of one level, as
    ``"a -> b (stage x -> y)"`` (``"(siblings x -> y)"``)."""
    rank = {stage: i for i, level in enumerate(levels) for stage in level}
    found = []
    for module, targets in sorted(graph.items()):
        for target in sorted(targets):
            low, high = stage_of(module), stage_of(target)
            if low not in rank or high not in rank:
                found.append(f"{module} -> {target} (stage not in the documented order)")
            elif rank[high] > rank[low]:
                found.append(f"{module} -> {target} ({low or 'bottom'} -> {high})")
            elif rank[high] == rank[low] and high != low:
                found.append(f"{module} -> {target} (siblings {low} -> {high})")
    return found


def cycles(graph: Graph) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    counter = 0
    for start in sorted(graph):
        if start in index:
            continue
        # iterative Tarjan: (node, iterator over its successors)
        work = [(start, iter(sorted(graph.get(start, ()))))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, successors = work[-1]
            advanced = False
            for succ in successors:
                if succ not in index:
                    index[succ] = low[succ] = counter
                    counter += 1
                    stack.append(succ)
                    on_stack.add(succ)
                    work.append((succ, iter(sorted(graph.get(succ, ())))))
                    advanced = True
                    break
                if succ in on_stack:
                    low[node] = min(low[node], index[succ])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return sorted(found)


# --------------------------------------------------------------------------- the checks


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    return import_graph()


def test_every_stage_of_the_package_is_in_the_documented_order(graph) -> None:
    stages = {stage_of(m) for m in graph}
    assert stages <= set(STAGES), f"stages missing from the order: {stages - set(STAGES)}"
    assert {"vehicle", "planning", "simulation", "experiments", "report", "cli"} <= stages


def test_the_order_is_the_one_docs_developing_documents() -> None:
    text = (SRC.parent / "docs" / "DEVELOPING.md").read_text(encoding="utf-8")
    assert ORDER_LINE in " ".join(text.split()), ORDER_LINE
    layout = text.split("## Layout")[1].split("```")[1]  # the layout block, bottom first
    listed = [line.split()[0].rstrip("/") for line in layout.splitlines()[2:] if line.strip()]
    named = [s for s in listed if s in STAGES]
    assert named == [s for s in STAGES if s], listed
    # the picture at the top draws the same order, top first
    picture = text.split("```")[1]
    drawn = [word for line in picture.splitlines() for word in line.split()[:1] if word in STAGES]
    assert drawn == [s for s in reversed(STAGES) if s], drawn


def test_no_import_goes_from_a_lower_stage_to_a_higher_one(graph) -> None:
    assert upward_imports(graph) == []


def test_no_import_ring_type_only_and_function_level_imports_included(graph) -> None:
    assert cycles(graph) == []


def test_the_walker_sees_lazy_type_only_and_relative_imports(tmp_path: Path) -> None:
    pkg = tmp_path / PACKAGE
    (pkg / "planning").mkdir(parents=True)
    (pkg / "report").mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "errors.py").write_text("")
    (pkg / "planning" / "__init__.py").write_text('_EXPORTS = {"plan": "uuvkit.planning.core"}\n')
    (pkg / "planning" / "core.py").write_text(
        "from typing import TYPE_CHECKING\n"
        "from . import helper\n"
        "if TYPE_CHECKING:\n    from uuvkit.report.figures import Figure\n")
    (pkg / "planning" / "helper.py").write_text(
        "def f():\n    from uuvkit.planning import plan\n    import uuvkit.errors\n")
    (pkg / "report" / "__init__.py").write_text("")
    (pkg / "report" / "figures.py").write_text("from uuvkit.planning import plan\n")
    found = import_graph(pkg)
    assert found["uuvkit.planning.core"] == {"uuvkit.planning.helper", "uuvkit.report.figures"}
    runtime = import_graph(pkg, typing_imports=False)
    assert runtime["uuvkit.planning.core"] == {"uuvkit.planning.helper"}
    assert found["uuvkit.planning.helper"] == {"uuvkit.planning.core", "uuvkit.errors"}
    assert found["uuvkit.report.figures"] == {"uuvkit.planning.core"}
    assert upward_imports(found) == [
        "uuvkit.planning.core -> uuvkit.report.figures (planning -> report)"]
    assert cycles(runtime) == [["uuvkit.planning.core", "uuvkit.planning.helper"]]
    assert cycles(found) == [["uuvkit.planning.core", "uuvkit.planning.helper",
                              "uuvkit.report.figures"]]


def test_the_checks_fail_on_a_synthetic_cycle_and_upward_edge() -> None:
    synthetic = {
        "uuvkit.errors": set(),
        "uuvkit.scene.a": {"uuvkit.scene.b", "uuvkit.errors"},
        "uuvkit.scene.b": {"uuvkit.scene.c"},
        "uuvkit.scene.c": {"uuvkit.scene.a"},             # a -> b -> c -> a
        "uuvkit.vehicle.model": {"uuvkit.simulation.x"},  # vehicle is below simulation
        "uuvkit.simulation.x": {"uuvkit.vehicle.model"},  # ... and a two-module cycle
        "uuvkit.cli.main": {"uuvkit.report.figures"},     # downward: fine
        "uuvkit.report.figures": set(),
        "uuvkit.seabed.grid": set(),                      # a stage nobody placed in the order
        "uuvkit.guidance.ref": {"uuvkit.scene.a"},        # siblings: guidance | scene
        "uuvkit.planning.plan": {"uuvkit.scene.a",        # downward: fine
                                 "uuvkit.control.pid"},   # siblings: control | planning
        "uuvkit.control.pid": {"uuvkit.guidance.ref"},    # downward: fine
    }
    assert cycles(synthetic) == [["uuvkit.scene.a", "uuvkit.scene.b", "uuvkit.scene.c"],
                                 ["uuvkit.simulation.x", "uuvkit.vehicle.model"]]
    assert upward_imports(synthetic) == [
        "uuvkit.guidance.ref -> uuvkit.scene.a (siblings guidance -> scene)",
        "uuvkit.planning.plan -> uuvkit.control.pid (siblings planning -> control)",
        "uuvkit.vehicle.model -> uuvkit.simulation.x (vehicle -> simulation)"]
    assert cycles({"uuvkit.a": {"uuvkit.b"}, "uuvkit.b": set()}) == []
    assert upward_imports({"uuvkit.seabed.grid": {"uuvkit.errors"}}) == [
        "uuvkit.seabed.grid -> uuvkit.errors (stage not in the documented order)"]
