"""The built wheel works without the source tree (issue 19, item 6).

``python -m build --wheel`` on a copy of the project (so the working tree gets no
``build/`` or ``*.egg-info``), a fresh venv (``python -m venv``, no system site-packages)
with only that wheel and its dependencies, and from a directory outside the source tree:
``judderlab --version``, one command of every command group on data the wheel ships (or
writes itself), and the README's Python snippets. The wheel must hold every data file of
the package (the TOML parameter sets the package reads with ``importlib.resources``).

The dependencies are installed at the versions of the venv running the tests (a
constraints file from its installed distributions), from a wheelhouse kept between runs
(``~/.cache/judderlab/wheelhouse``, filled from the package index on the first run): the same numba as the source tree's,
so the generated kernels cached in ``~/.cache/judderlab`` (or ``$JUDDERLAB_CACHE_DIR``) by
the source tree are found by the wheel's install too (they are keyed by their text). The
kernels numba caches beside the package's own modules are compiled again in the fresh
install (their cache lives in the install's ``__pycache__``).
"""

from __future__ import annotations

import json
import os
import re
import resource
import shutil
import subprocess
import sys
import time
import zipfile
from importlib import metadata
from pathlib import Path

import pytest

# ~3 min of CPU (build, venv, pip install of the dependencies, 20 commands, the README's
# snippets): marked slow, run by `make test-slow` and CI; one xdist group, so the module's
# wheel and venv are built once
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("wheel")]

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "src" / "judderlab"
# a step's wall-clock limit [s]: installing numpy/scipy/numba/pandas from the local index,
# or a cold numba compile of the engine kernel, stays well below it
STEP_TIMEOUT_S = 1200
# the dependencies' wheels, kept between runs (JUDDERLAB_WHEELHOUSE to move them)
WHEELHOUSE = Path(os.environ.get("JUDDERLAB_WHEELHOUSE", Path.home() / ".cache" / "judderlab" / "wheelhouse"))
_SKIP_DIRS = {"__pycache__"}
_SKIP_SUFFIXES = {".py", ".pyc", ".nbi", ".nbc"}


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _run(args, *, cwd, env=None, timeout=STEP_TIMEOUT_S, expect=0) -> subprocess.CompletedProcess:
    t0, cpu0 = time.perf_counter(), _children_cpu()
    proc = subprocess.run([str(a) for a in args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout, stdin=subprocess.DEVNULL)
    shown = " ".join(Path(str(a)).name if k == 0 else str(a) for k, a in enumerate(args[:4]))
    print(f"{time.perf_counter() - t0:6.1f} s wall {_children_cpu() - cpu0:6.1f} s CPU  {shown}")
    if proc.returncode != expect:
        pytest.fail(f"exit status {proc.returncode} (expected {expect}): {' '.join(map(str, args))}\n"
                    f"--- stdout (end) ---\n{proc.stdout[-3000:]}\n--- stderr (end) ---\n{proc.stderr[-3000:]}")
    return proc


def _package_data_files() -> set[str]:
    """Every file of src/judderlab that is not Python source or a cache, as a wheel path."""
    found = set()
    for path in PACKAGE.rglob("*"):
        rel = path.relative_to(PACKAGE.parent)
        if path.is_dir() or _SKIP_DIRS & set(rel.parts) or path.suffix in _SKIP_SUFFIXES:
            continue
        found.add(rel.as_posix())
    return found


def _constraints(path: Path) -> Path:
    """Pins of every distribution installed here (except judderlab itself)."""
    pins = sorted({f"{d.metadata['Name']}=={d.version}" for d in metadata.distributions()
                   if d.metadata["Name"] and d.metadata["Name"].lower() != "judderlab"})
    path.write_text("\n".join(pins) + "\n")
    return path


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    work = tmp_path_factory.mktemp("wheel-build")
    tree = work / "judderlab-src"
    tree.mkdir()
    shutil.copy2(ROOT / "pyproject.toml", tree)
    shutil.copy2(ROOT / "README.md", tree)
    shutil.copytree(ROOT / "src", tree / "src",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc", "*.egg-info"))
    dist = work / "dist"
    _run([sys.executable, "-m", "build", "--wheel", "--outdir", dist, tree], cwd=work)
    wheels = list(dist.glob("judderlab-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory):
    """(venv bin directory, environment, a working directory outside the source tree)."""
    base = tmp_path_factory.mktemp("wheel-venv")
    venv = base / "venv"
    _run([sys.executable, "-m", "venv", venv], cwd=base)
    assert "include-system-site-packages = false" in (venv / "pyvenv.cfg").read_text()
    bin_dir = venv / "bin"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")
           and not k.startswith("PYTEST_")}
    env["PATH"] = os.pathsep.join([str(bin_dir), env.get("PATH", "")])
    env["VIRTUAL_ENV"] = str(venv)
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    pins = _constraints(base / "pins.txt")
    pip = [bin_dir / "python", "-m", "pip", "--quiet"]
    # offline from the wheels of an earlier run when they are all there, else fetched once
    # from the package index into that wheelhouse (pip's own cache may be off)
    offline = [*pip, "install", "--no-index", "--find-links", WHEELHOUSE, "-c", pins, wheel]
    WHEELHOUSE.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    first = subprocess.run([str(a) for a in offline], cwd=base, env=env, capture_output=True, text=True,
                           timeout=STEP_TIMEOUT_S, stdin=subprocess.DEVNULL)
    print(f"{time.perf_counter() - t0:6.1f} s wall  pip install from the wheelhouse: "
          + ("done" if first.returncode == 0 else "incomplete, fetching"))
    if first.returncode != 0:
        _run([*pip, "download", "--dest", WHEELHOUSE, "-c", pins, wheel], cwd=base, env=env)
        _run(offline, cwd=base, env=env)
    outside = base / "user"
    outside.mkdir()
    return bin_dir, env, outside


def test_wheel_holds_the_package_data(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    data = _package_data_files()
    assert {"judderlab/friction/data/gregori2010_F8.toml", "judderlab/vehicle/data/c180.toml",
            "judderlab/programme/data/thesis_programme.toml", "judderlab/thermal/data/c180_clutch.toml"} <= data
    assert data <= names, sorted(data - names)
    # every module of the package, and nothing of the tests or examples
    modules = {p.relative_to(PACKAGE.parent).as_posix() for p in PACKAGE.rglob("*.py")}
    assert modules <= names, sorted(modules - names)
    assert not [n for n in names if n.startswith(("tests/", "examples/", "benchmarks/"))]


def test_installed_package_is_the_wheel_not_the_source(installed):
    bin_dir, env, outside = installed
    out = _run([bin_dir / "python", "-c", "import judderlab, sys; print(judderlab.__file__); print(sys.prefix)"],
               cwd=outside, env=env).stdout.split("\n")
    where = Path(out[0]).resolve()
    assert bin_dir.parent.resolve() in where.parents, where
    assert ROOT not in where.parents
    version = re.search(r'__version__\s*=\s*"([^"]+)"', (PACKAGE / "_version.py").read_text()).group(1)
    got = _run([bin_dir / "judderlab", "--version"], cwd=outside, env=env).stdout.strip()
    assert got == f"judderlab {version}"


def _shipped(bin_dir, env, cwd, expr: str) -> str:
    return _run([bin_dir / "python", "-c", f"import judderlab; print({expr})"], cwd=cwd, env=env).stdout.strip()


def test_every_command_group_runs_on_shipped_data(installed):
    bin_dir, env, cwd = installed
    jl = bin_dir / "judderlab"

    def run(*args, expect=0):
        return _run([jl, *args], cwd=cwd, env=env, expect=expect)

    materials = _shipped(bin_dir, env, cwd, "' '.join(map(str, __import__('judderlab.friction.materials', "
                                                  "fromlist=['x']).shipped_material_paths()))").split()
    f6, f8 = (next(m for m in materials if m.endswith(f"gregori2010_{n}.toml")) for n in ("F6", "F8"))
    tests_toml = _shipped(bin_dir, env, cwd, "__import__('importlib.resources').resources.files("
                                             "'judderlab.vehicle') / 'data' / 'gregori2010_vehicle_tests.toml'")
    assert all(bin_dir.parent.resolve() in Path(p).resolve().parents for p in (f6, f8, tests_toml))

    # bench: the shipped materials, every condition with numbers, 500 rpm; F8 at 60 degC is
    # the thesis's judder-prone case (thesis §6.7, Fig. 63: above 0.1 N m s/rad)
    cases = json.loads(run("bench", "--json").stdout)
    by_case = {(c["material"], c["condition"]): c for c in cases}
    assert len(cases) == 10 and by_case["F8", "60C"]["verdict"] == "judder-prone"
    assert by_case["F8", "60C"]["R_Nms"] >= 0.10
    # simulate: a model file of the user's own (the shipped example copied out of the tree)
    shutil.copy2(ROOT / "examples" / "wear_dyno_engagement.toml", cwd / "model.toml")
    sim = json.loads(run("simulate", "model.toml", "--out", "r.csv", "--json").stdout)
    assert (cwd / "r.csv").stat().st_size > 0 and sim
    # identify: synthetic KDK24 records of the shipped F8, identified and benched
    run("dyno-synth", "--material", f8, "--engagements", "3", "--seed", "1", "--out", "F8.tdms")
    run("identify", "F8.tdms", "--out", "F8_identified.toml", "--json")
    run("bench", "F8_identified.toml", "--condition", "60C")
    # launch and modes on the shipped preset
    launch = json.loads(run("launch", "--preset", "c180", "--law", "linear(mu0=0.43, slope=-0.003)",
                            "--json").stdout)
    assert launch
    modes = json.loads(run("modes", "--preset", "c180", "--json").stdout)
    assert modes
    # calibrate on the thesis's vehicle tests shipped with the package
    run("calibrate", "--summary", tests_toml, "--preset", "c180", "--parameter", "tyre_damping=20:2000",
        "--out", "c180_calibrated.toml")
    # measured launches: a synthetic campaign, rated
    run("vehicle-synth", "--launches", "3", "--out", "campaign.tdms")
    rated = json.loads(run("rate", "campaign.tdms", "--json").stdout)
    assert len(rated) == 3
    # analysis: stability, a small map, PCA of the virtual bench
    run("stability", "--preset", "bench", "--law", "linear(mu0=0.5, slope=-0.003)", "--json")
    run("map", "--preset", "bench", "--x", "damping=0.01:0.4:4", "--y", "slope=-0.02:0.02:4", "--out", "map-out")
    run("pca", "--json")
    # programme and launch-mc: the shipped material by its path inside the install
    stages = json.loads(run("programme", f6, "--engagements", "60", "--json").stdout)
    assert stages
    run("launch-mc", "--law", "linear(mu0=0.43, slope=-0.0015)", "--launches", "10", "--json")
    # report: the saved map and the rating, with the identified material
    run("report", "map-out", "F8_identified.toml", "--out", "report-out")
    assert (cwd / "report-out" / "report.html").stat().st_size > 10_000
    # bad input from the install: exit status 2 with the file named, no traceback
    bad = run("bench", "missing.toml", expect=2)
    assert "missing.toml" in bad.stderr and "Traceback" not in bad.stderr


def _readme_python_blocks() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_readme_has_python_snippets():
    assert len(_readme_python_blocks()) >= 2


@pytest.mark.parametrize("k", range(len(_readme_python_blocks())))
def test_readme_python_snippet_runs_from_the_wheel(installed, k):
    bin_dir, env, cwd = installed
    script = cwd / f"readme_snippet_{k}.py"
    script.write_text(_readme_python_blocks()[k], encoding="utf-8")
    env = {**env, "MPLBACKEND": "Agg"}
    _run([bin_dir / "python", script], cwd=cwd, env=env)
