"""The package's import graph, read with the ast module: no cycle, and privates stay home.

Every import of a primimit module counts, at module level, inside a function (a lazy import
is a cycle deferred, not removed) or under ``if TYPE_CHECKING:`` (a cycle of types is still
two modules that cannot be read apart). A submodule's parent packages are imported before it
whatever it imports, so an edge to one of them is no edge.

Private means a leading underscore. A private module (``primimit.report._figures``) belongs
to the package that holds it and is imported only from inside that package; a private name
(``_finite``) belongs to its module and is imported only from the same subpackage. Two
private packages are shared by design: ``primimit._core`` (the Rust binding) and
``primimit._common`` (what every subsystem uses: file access, limits, validation).
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "primimit"


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


SHARED = ("primimit._core", "primimit._common")


def _imports(node: ast.AST) -> Iterator[ast.Import | ast.ImportFrom]:
    for child in ast.walk(node):
        if isinstance(child, ast.Import | ast.ImportFrom):
            yield child


def _targets(module: str, is_package: bool, node: ast.Import | ast.ImportFrom) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    here = module.split(".") if is_package else module.split(".")[:-1]
    parent = here[: len(here) - node.level + 1]
    base = ".".join([*parent, node.module or ""]).rstrip(".") if node.level else node.module or ""
    return [f"{base}.{a.name}" for a in node.names] + [base]


def import_graph() -> dict[str, set[str]]:
    """Module -> the package modules it imports."""
    modules = _modules()
    graph = {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        edges = set()
        for node in _imports(tree):
            for target in _targets(name, path.name == "__init__.py", node):
                if target in modules and target != name and not name.startswith(target + "."):
                    edges.add(target)
        graph[name] = edges
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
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
                    out.append(sorted(component))
    return out


def _owner(module: str) -> str | None:
    """The package a private module belongs to, or None for a public path."""
    parts = module.split(".")
    for i, part in enumerate(parts[1:], start=1):
        if part.startswith("_") and not part.startswith("__"):
            return ".".join(parts[:i])
    return None


def _parent(module: str, modules: dict[str, Path]) -> str:
    return module if modules[module].name == "__init__.py" else module.rsplit(".", 1)[0]


def private_imports() -> list[str]:
    """Every import of a private module or name from outside where it belongs."""
    modules = _modules()
    out = []
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in _imports(tree):
            for target in _targets(name, path.name == "__init__.py", node):
                owner = _owner(target)
                outside = owner is not None and not (name + ".").startswith(owner + ".")
                if target in modules and outside and not target.startswith(SHARED):
                    out.append(f"{name} imports the module {target}")
            if not isinstance(node, ast.ImportFrom):
                continue
            base = _targets(name, path.name == "__init__.py", node)[-1]
            for alias in node.names:
                private = alias.name.startswith("_") and not alias.name.startswith("__")
                if not private or f"{base}.{alias.name}" in modules or base not in modules:
                    continue
                same_package = _parent(name, modules) == _parent(base, modules) != "primimit"
                related = name.startswith(base + ".") or base.startswith(name + ".")
                if not (same_package or related or base.startswith(SHARED)):
                    out.append(f"{name} imports {base}.{alias.name}")
    return sorted(out)


def test_the_package_has_no_import_cycle() -> None:
    graph = import_graph()
    assert len(graph) > 50 and "primimit.classification" in graph
    assert cycles(graph) == []


def test_no_module_imports_another_subsystems_privates() -> None:
    assert private_imports() == []


def test_the_top_level_holds_the_public_paths_and_the_subsystems() -> None:
    modules = [p for p in PACKAGE.iterdir() if p.suffix == ".py"]
    packages = [p for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()]
    assert len(modules) <= 14, sorted(p.name for p in modules)
    assert len(packages) <= 16, sorted(p.name for p in packages)


def test_the_owner_of_a_private_path_is_its_package() -> None:
    assert _owner("primimit.report._figures") == "primimit.report"
    assert _owner("primimit._common.limits") == "primimit"
    assert _owner("primimit.classification") is None


def test_the_cycle_finder_finds_a_cycle() -> None:
    # a cycle through a lazy import, another through three modules, and a chain
    graph = {"a": {"b"}, "b": {"a"}, "c": {"d"}, "d": {"e"}, "e": {"c"}, "f": {"a"}}
    assert sorted(cycles(graph)) == [["a", "b"], ["c", "d", "e"]]
    tree = ast.parse("def f():\n    from . import b\nif TYPE_CHECKING:\n    from . import c\n")
    found = [t for n in _imports(tree) for t in _targets("pkg.a", False, n)]
    assert "pkg.b" in found and "pkg.c" in found
