"""No import cycles between judderlab modules, read from the source with ast.

Every import counts, at module level and inside functions (a function-level import hides
a cycle from the interpreter but not from a reader: the two modules still cannot be
understood, tested or moved apart). ``from judderlab.a import b`` counts as importing the
module ``judderlab.a.b`` when that is a module, else ``judderlab.a``; a module importing its
own parent package is not counted (Python does that anyway).

The cycles removed by the redesign: ``report.inputs`` <-> ``report.loaders`` (the loader
registries and ``named_file`` now live in loaders), ``programme.plots`` <->
``programme.result`` (the plots take the 0.10 threshold from ``bench.r_factor``),
``vehicle.preset`` <-> ``vehicle.scenario`` (``GRAVITY`` lives in ``judderlab.units``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"

# no cycle is allowed; add a pair here only with the reason and the plan to remove it
KNOWN: set[frozenset] = set()


def _modules() -> dict[str, Path]:
    out = {}
    for path in (SRC / "judderlab").rglob("*.py"):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _edges(modules: dict[str, Path]) -> dict[str, set[str]]:
    def owner(name: str) -> str | None:
        while name and name not in modules:
            name = name.rpartition(".")[0]
        return name or None

    edges = {}
    for module, path in modules.items():
        package = module if path.name == "__init__.py" else module.rpartition(".")[0]
        deps = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                deps.update(owner(a.name) for a in node.names if a.name.startswith("judderlab"))
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                if target.startswith("judderlab"):
                    deps.update(owner(f"{target}.{a.name}") if f"{target}.{a.name}" in modules else owner(target)
                                for a in node.names)
        edges[module] = {d for d in deps if d and d != module and not module.startswith(d + ".")}
    return edges


def _cycles(edges: dict[str, set[str]]) -> set[frozenset]:
    """Pairs of modules that reach each other (members of one strongly connected component)."""
    reach = {}
    for start in edges:
        seen, todo = set(), [start]
        while todo:
            for nxt in edges.get(todo.pop(), ()):
                if nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
        reach[start] = seen
    return {frozenset({a, b}) for a in edges for b in reach[a] if a < b and a in reach.get(b, ())}


def test_the_scan_sees_function_level_imports_and_cycles():
    # a cycle hidden in a function is still found; a one-way import is not a cycle
    edges = {"judderlab.a": {"judderlab.b"}, "judderlab.b": {"judderlab.c"}, "judderlab.c": {"judderlab.a"},
             "judderlab.d": {"judderlab.a"}}
    assert _cycles(edges) == {frozenset({"judderlab.a", "judderlab.b"}), frozenset({"judderlab.b", "judderlab.c"}),
                              frozenset({"judderlab.a", "judderlab.c"})}
    modules = _modules()
    assert "judderlab.report.loaders" in modules
    # report.build imports report.loaders inside functions only
    assert "judderlab.report.loaders" in _edges(modules)["judderlab.report.build"]


@pytest.mark.parametrize("a, b", [("judderlab.report.inputs", "judderlab.report.loaders"),
                                  ("judderlab.programme.plots", "judderlab.programme.result"),
                                  ("judderlab.vehicle.preset", "judderlab.vehicle.scenario")])
def test_the_removed_cycles_stay_removed(a, b):
    edges = _edges(_modules())
    assert not (b in edges[a] and a in edges[b]), f"{a} and {b} import each other again"
    assert frozenset({a, b}) not in _cycles(edges)


def test_no_new_import_cycles():
    found = _cycles(_edges(_modules()))
    new = sorted(sorted(pair) for pair in found - KNOWN)
    assert new == [], f"modules that import each other (directly or around a loop): {new}"
