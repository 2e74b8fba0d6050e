"""The layers' one-way dependencies, read from the source with ast (every import, also those
inside functions): the library does not import the command line, and the analysis layer does
not import the vehicle layer built on it."""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "judderlab"
# the entry point of ``python -m judderlab`` runs the command line; nothing else may import it
ENTRY_POINTS = {"__main__.py"}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path, module: str | None = None):
    """Absolute names of every module ``path`` (module ``module``) imports, relative imports
    resolved; ``from a import b`` counts as importing ``a`` and ``a.b``."""
    module = module or _module_name(path)
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package[:len(package) - node.level + 1] + ([base] if base else []))
            yield base
            for alias in node.names:  # ``from judderlab import cli`` imports the module judderlab.cli
                yield f"{base}.{alias.name}"


def _sources(exclude_package: str):
    files = sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)
    assert len(files) > 100  # the walk sees the package (not an empty or wrong folder)
    return [p for p in files if not _module_name(p).startswith(exclude_package)]


def _hits(names, forbidden):
    """The names that are a forbidden module or inside one."""
    return sorted({n for n in names if any(n == f or n.startswith(f + ".") for f in forbidden)})


def _offenders(files, forbidden):
    return [f"{path.relative_to(SRC)} imports {name}" for path in files
            for name in _hits(_imports(path), forbidden)]


def test_nothing_outside_the_cli_package_imports_typer_or_the_cli():
    files = [p for p in _sources("judderlab.cli") if p.relative_to(SRC).as_posix() not in ENTRY_POINTS]
    assert _offenders(files, ("typer", "click", "judderlab.cli")) == []


def test_the_cli_package_holds_every_typer_import():
    # the other side of the rule: the command modules are where typer is (so the walk above can see it)
    cli = [p for p in SRC.rglob("*.py") if _module_name(p).startswith("judderlab.cli")]
    assert _offenders(cli, ("typer",)), "no typer import found under judderlab/cli: the walk is broken"


def test_the_analysis_layer_does_not_import_the_vehicle_layer():
    analysis = [p for p in SRC.rglob("*.py") if _module_name(p).startswith("judderlab.analysis")]
    assert analysis
    assert _offenders(analysis, ("judderlab.vehicle", "judderlab.launches")) == []


@pytest.mark.parametrize("source, expected", [
    ("import typer\n", {"typer"}),
    ("def f():\n    from judderlab.cli._common import _done\n", {"judderlab.cli._common", "judderlab.cli._common._done"}),
    ("from judderlab import cli\n", {"judderlab", "judderlab.cli"}),
    ("from ..cli import main\nfrom . import loaders\n", {"judderlab.cli", "judderlab.cli.main", "judderlab.report",
                                                         "judderlab.report.loaders"}),
])
def test_the_import_reader_sees_imports_inside_functions_and_relative_imports(tmp_path, source, expected):
    fake = tmp_path / "m.py"
    fake.write_text(source)
    assert set(_imports(fake, "judderlab.report.m")) == expected


def test_the_rule_finds_what_it_forbids(tmp_path):
    # a library module that imports a CLI helper, as ten modules did before the cli package
    fake = tmp_path / "m.py"
    fake.write_text("def f():\n    from judderlab.cli import _done\n    import typer.main\n")
    names = list(_imports(fake, "judderlab.report.m"))
    assert _hits(names, ("typer", "judderlab.cli")) == ["judderlab.cli", "judderlab.cli._done", "typer.main"]
    assert _hits(names, ("judderlab.c",)) == []  # a prefix of a name is not the module
