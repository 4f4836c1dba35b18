"""No import cycle anywhere in ``mprrt``, lazy imports included.

The graph is read from the source with :mod:`ast`, so it sees every import statement in every
module, at the top or inside a function (a "lazy" import still runs, only later, and a cycle
through it is still a cycle: it just fails later, or re-enters half-built code). Imports under
``if TYPE_CHECKING:`` are left out, since they never run. Relative imports are resolved; a
module importing a package depends on that package's ``__init__``, and ``from package import
name`` also depends on ``package.name`` when that is a module. Importing ``a.b.c`` runs the
``__init__`` of ``a`` and ``a.b`` too, so those count, except the packages the importing module
is itself inside (they are already being imported when it runs).
"""

from __future__ import annotations

import ast
from pathlib import Path

import mprrt

SRC = Path(mprrt.__file__).parent


def modules(root: Path = SRC, package: str = "mprrt") -> dict[str, Path]:
    """Every module of the package under ``root``, by dotted name (a package by its own name)."""
    found = {}
    for path in sorted(root.rglob("*.py")):
        parts = [package, *path.relative_to(root).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _import_nodes(tree: ast.AST):
    """Every import statement in ``tree``, at any depth, except under ``if TYPE_CHECKING:``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            stack.extend(node.orelse)
            continue
        stack.extend(ast.iter_child_nodes(node))


def _ancestors(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def imports_of(name: str, source: str, known: set[str], is_package: bool = False) -> set[str]:
    """The modules of ``known`` that module ``name`` (a package when ``is_package``) depends on
    through the imports in ``source``."""
    package = name if is_package else name.rpartition(".")[0]
    inside = set(_ancestors(name)) | ({name} if is_package else set())
    targets: set[str] = set()
    for node in _import_nodes(ast.parse(source)):
        if isinstance(node, ast.Import):
            targets.update(a.name for a in node.names)
            continue
        if node.level:
            base = package.split(".")[: len(package.split(".")) - node.level + 1]
            module = ".".join([*base, node.module] if node.module else base)
        else:
            module = node.module
        submodules = {f"{module}.{a.name}" for a in node.names} & known
        targets.update(submodules)
        # ``from . import sibling`` inside a package names a module, not the package: that
        # package is already being imported when this module runs.
        if module not in inside or len(submodules) < len(node.names):
            targets.add(module)
    found = set()
    for target in targets:
        found.update(a for a in _ancestors(target) if a not in inside)
        found.add(target)
    return {t for t in found if t in known and t != name}


def import_graph(root: Path = SRC, package: str = "mprrt") -> dict[str, set[str]]:
    """Module -> the modules it imports (see :func:`imports_of`), for every module under ``root``."""
    mods = modules(root, package)
    known = set(mods)
    return {
        name: imports_of(name, path.read_text(encoding="utf-8"), known, path.name == "__init__.py")
        for name, path in mods.items()
    }


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of ``graph`` with more than one module (or a module
    importing itself), each sorted: Tarjan's algorithm, iterative."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, edges = work[-1]
            for nxt in edges:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(graph[nxt]))))
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            else:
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
                    if len(component) > 1 or node in graph[node]:
                        found.append(sorted(component))
    return found


def test_the_finder_resolves_relative_lazy_and_package_imports():
    known = {"mprrt", "mprrt.a", "mprrt.a.b", "mprrt.a.c", "mprrt.d", "mprrt.d.e", "mprrt.errors"}
    source = (
        "from typing import TYPE_CHECKING\n"
        "from . import c\n"
        "from ..errors import X\n"
        "if TYPE_CHECKING:\n"
        "    from mprrt.d import e\n"
        "def f():\n"
        "    import mprrt.d.e\n"
    )
    assert imports_of("mprrt.a.b", source, known) == {"mprrt.a.c", "mprrt.errors", "mprrt.d", "mprrt.d.e"}
    # A package's own relative imports start at the package itself.
    assert imports_of("mprrt.a", "from .b import x\n", known, is_package=True) == {"mprrt.a.b"}


def test_the_finder_finds_a_cycle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": {"e"}}
    assert cycles(graph) == [["a", "b", "c"], ["e"]]


def test_no_import_cycle_in_mprrt():
    graph = import_graph()
    assert "mprrt.planning.base" in graph and "mprrt._core" in graph
    assert cycles(graph) == []
