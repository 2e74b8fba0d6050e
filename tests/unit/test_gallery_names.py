"""The worked examples use the public names: every ``from judderlab... import X`` of the
gallery (docs/gallery/*.py), the examples/ scripts and the docs pages' python blocks names an
X that is not private and is in the ``__all__`` of the module it comes from, and is taken
from its package's face (``judderlab.<package>``) whenever that package exports the same
object (``from judderlab.analysis import parameter_map``, not ``judderlab.analysis.maps``).
Names a package does not export come from their documented module (docs/api.rst, "Modules
the worked examples use")."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = sorted((ROOT / "docs" / "gallery").glob("*.py")) + sorted((ROOT / "examples").glob("*.py"))
PAGES = sorted((ROOT / "docs").glob("*.md"))


def _blocks(page: Path) -> str:
    return "\n".join(re.findall(r"^```python\n(.*?)^```", page.read_text(encoding="utf-8"), re.M | re.S))


def _imports(source: str):
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("judderlab"):
            for alias in node.names:
                yield node.module, alias.name


def _problems(source: str) -> list[str]:
    problems = []
    for module_name, name in _imports(source):
        module = importlib.import_module(module_name)
        package_name = ".".join(module_name.split(".")[:2])
        package = importlib.import_module(package_name)
        if name.startswith("_"):
            problems.append(f"{module_name}.{name}: private")
        elif name not in getattr(module, "__all__", ()):
            problems.append(f"{module_name}.{name}: not in {module_name}.__all__")
        elif (package is not module and name in getattr(package, "__all__", ())
              and getattr(package, name) is getattr(module, name)):
            problems.append(f"{module_name}.{name}: exported by {package_name}; import it from there")
    return problems


def test_the_walk_finds_the_examples():
    # a walk that found nothing would let every test below pass vacuously
    assert len(SCRIPTS) >= 8 and sum(1 for _ in _imports((ROOT / "docs/gallery/plot_04_calibrate_vehicle.py")
                                                         .read_text(encoding="utf-8"))) >= 4
    assert any(_blocks(p) for p in PAGES)


@pytest.mark.parametrize("path", SCRIPTS + PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_examples_import_public_names(path):
    source = path.read_text(encoding="utf-8") if path.suffix == ".py" else _blocks(path)
    assert _problems(source) == []


def test_the_check_fails_on_what_the_gallery_did_before():
    old = ("from judderlab.analysis.maps import parameter_map\n"
           "from judderlab.identify.pipeline import synthesize_material_record\n"
           "from judderlab.io.record import _hidden\n"
           "from judderlab.vehicle.calibrate import calibrate_vehicle\n"
           "from judderlab.friction import shipped_materials\n")
    assert _problems(old) == [
        "judderlab.analysis.maps.parameter_map: exported by judderlab.analysis; import it from there",
        "judderlab.identify.pipeline.synthesize_material_record: exported by judderlab.identify; import it from "
        "there",
        "judderlab.io.record._hidden: private",
        "judderlab.friction.shipped_materials: not in judderlab.friction.__all__",
    ]
