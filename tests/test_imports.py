"""The engine's layering, read from the sources: Algorithm 1 (engine/explain.py) works on a typed
view of a session without importing the session module, and snapshots restore a session through
its public methods only."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "mmapf_ql"


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in PACKAGE.rglob("*.py")}


def imports(module: str) -> set[str]:
    """The package's modules that ``module`` imports anywhere in its body (functions included)."""
    found = set()
    for node in ast.walk(ast.parse(MODULES[module].read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module in MODULES:
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names if f"{node.module}.{a.name}" in MODULES)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name in MODULES)
    return found


def reachable(module: str) -> set[str]:
    seen, todo = set(), [module]
    while todo:
        for other in imports(todo.pop()) - seen:
            seen.add(other)
            todo.append(other)
    return seen


def test_explain_does_not_import_the_session_it_works_on():
    assert "mmapf_ql.engine.explain" in reachable("mmapf_ql.engine.session")
    assert "mmapf_ql.engine.session" not in reachable("mmapf_ql.engine.explain")


def test_snapshots_touch_no_private_attribute():
    tree = ast.parse(MODULES["mmapf_ql.engine.snapshot"].read_text(encoding="utf-8"))
    private = [
        node.attr
        for node in ast.walk(tree)
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__")
    ]
    assert private == []
