"""One public face per package: ``__all__`` everywhere, every name in it resolves and shows in ``dir()``.

Packages either import their public names (``bench``, ``drivetrain``, ``identify``, ...)
or resolve them on first use through a module ``__getattr__`` (``vehicle``, ``programme``,
``report``, ``launches``, ``analysis``) so that importing them stays cheap; the lazy ones
implement ``__dir__`` so that ``dir(judderlab.vehicle)`` lists ``simulate_launch`` like an
eager package would (tab completion, ``help()``, documentation tools).

``import judderlab`` itself must stay light: the command line's ``--help`` and every
``python -c "import judderlab"`` pay for whatever it imports. Checked in a fresh
interpreter, since this test process has long imported numpy and friends.
"""

from __future__ import annotations

import importlib
import pkgutil
import subprocess
import sys

import pytest

import judderlab

PACKAGES = sorted(m.name for m in pkgutil.walk_packages(judderlab.__path__, "judderlab.") if m.ispkg)
LAZY = ("judderlab.analysis", "judderlab.launches", "judderlab.programme", "judderlab.report", "judderlab.vehicle")
HEAVY = ("numpy", "scipy", "numba", "matplotlib", "pint", "pandas", "typer")


def test_the_walk_finds_the_packages():
    # a walk that found nothing would make every test below pass vacuously
    assert {"judderlab.bench", "judderlab.drivetrain", "judderlab.friction", *LAZY} <= set(PACKAGES)


# packages without __all__ yet (strict: the mark must go when they get one); none left
_NO_ALL_YET: dict = {}


@pytest.mark.parametrize("name", [
    pytest.param(n, marks=pytest.mark.xfail(strict=True, reason=_NO_ALL_YET[n])) if n in _NO_ALL_YET else n
    for n in ["judderlab", *PACKAGES]])
def test_every_package_declares_all_and_every_name_resolves(name):
    module = importlib.import_module(name)
    names = getattr(module, "__all__", None)
    assert names is not None, f"{name} has no __all__"
    assert len(names) == len(set(names)), f"{name}.__all__ lists a name twice"
    unresolved = []
    for attr in names:
        try:
            getattr(module, attr)
        except AttributeError as err:
            unresolved.append(f"{attr}: {err}")
    assert unresolved == [], f"{name}.__all__ names what it does not have"
    missing = sorted(set(names) - set(dir(module)))
    assert missing == [], f"dir({name}) lacks {missing}"


@pytest.mark.parametrize("name", LAZY)
def test_lazy_packages_list_their_names_before_first_use(name):
    # in a fresh interpreter: nothing resolved yet, dir() must still show the names
    code = (f"import {name} as m, sys; names = set(m.__all__); shown = set(dir(m)); "
            "print(sorted(names - shown))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_dir_of_vehicle_shows_simulate_launch():
    code = "import judderlab.vehicle as v; assert 'simulate_launch' in dir(v)"
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.parametrize("name", ["judderlab", "judderlab.errors", "judderlab.units", "judderlab.validate"])
def test_import_stays_light(name):
    code = (f"import sys, {name}; "
            f"print(','.join(m for m in {HEAVY!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"import {name} pulls in {out.stdout.strip()}"
