"""The layout shows the pipeline: each stage imports only itself and the stages
below it, and no module imports in a circle (lazy imports in functions included)."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "quadmesh"

#: Stage of each top-level folder or module, lowest first (docs/architecture.md).
STAGES = {
    "errors": 0, "mesh": 0, "_runtime": 0, "_version": 0,
    "input": 1,
    "topology": 2,
    "refinement": 3,
    "measure": 4,
    "improve": 5,
    "io": 6,
    "plot": 7,
    "pipeline": 8, "sweep": 8,
    "cli": 9, "__main__": 9,
}


def _module(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Every quadmesh module ``path`` imports, lazily or not (absolute names);
    imports for type checkers only (``if TYPE_CHECKING:``) do not run."""
    here = _module(path)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    tree = ast.parse(path.read_text())
    typing_only = {id(n) for block in ast.walk(tree) if isinstance(block, ast.If)
                   and "TYPE_CHECKING" in ast.unparse(block.test)
                   for stmt in block.body for n in ast.walk(stmt)}
    out = set()
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("quadmesh"):
                continue
            for alias in node.names:       # 'from . import blocks' names a module
                sub = f"{target}.{alias.name}"
                out.add(sub if _exists(sub) else target)
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("quadmesh")}
    return out - {here}


def _exists(module: str) -> bool:
    parts = module.split(".")[1:]
    base = PACKAGE.joinpath(*parts)
    return base.with_suffix(".py").exists() or (base / "__init__.py").exists()


def _stage(module: str) -> int | None:
    parts = module.split(".")
    return STAGES.get(parts[1]) if len(parts) > 1 else None


MODULES = {_module(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def test_every_module_has_a_stage():
    assert {m for m in MODULES if m != "quadmesh" and _stage(m) is None} == set()


def test_stages_import_only_themselves_and_the_stages_below():
    wrong = []
    for module, path in MODULES.items():
        if module == "quadmesh":          # the package re-exports the public API
            continue
        for target in _imports(path):
            if target == "quadmesh":
                wrong.append(f"{module} imports the package itself")
            elif _stage(target) > _stage(module):
                wrong.append(f"{module} (stage {_stage(module)}) imports {target} "
                             f"(stage {_stage(target)})")
    assert wrong == []


def test_no_module_imports_in_a_circle():
    graph = {m: {t for t in _imports(p) if t in MODULES and t != "quadmesh"}
             for m, p in MODULES.items() if m != "quadmesh"}
    # a package's __init__ re-exporting its modules is no cycle of theirs
    for m in graph:
        graph[m] = {t for t in graph[m] if not m.startswith(t + ".")}
    state: dict[str, int] = {}
    cycles = []

    def visit(m, trail):
        state[m] = 1
        for t in sorted(graph.get(m, ())):
            if state.get(t) == 1:
                cycles.append(trail[trail.index(t):] + [t] if t in trail else [m, t])
            elif t not in state:
                visit(t, trail + [t])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert cycles == []
