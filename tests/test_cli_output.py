"""The command line's shared output helpers live in a leaf module, not in `primimit.cli`."""

from __future__ import annotations

import ast
from pathlib import Path

import primimit

PACKAGE = Path(primimit.__file__).parent


def _imported_modules(path: Path) -> set[str]:
    """The package modules ``path`` imports, absolute (``primimit.cli``), lazily too."""
    package = "primimit." + ".".join(path.relative_to(PACKAGE).parent.parts)
    package = package.rstrip(".")
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
            found.add(f"{base}.{node.module}" if node.module else base)
            found.update(f"{base}.{alias.name}" for alias in node.names if not node.module)
        elif isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
    return found


def test_no_module_but_the_entry_point_imports_the_cli() -> None:
    importers = sorted(
        str(path.relative_to(PACKAGE))
        for path in PACKAGE.rglob("*.py")
        if path.name != "__main__.py" and "primimit.cli" in _imported_modules(path)
    )
    assert importers == []


def test_no_module_imports_a_private_name_of_the_primitives_module() -> None:
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.module or "").endswith("primitives"):
                private = [a.name for a in node.names if a.name.startswith("_")]
                assert private == [], f"{path.name} imports {private} from primitives"
