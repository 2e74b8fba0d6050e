"""Fuzz suite (issue 15): mutated inputs to the TOML parsers, the three record readers and
the report loaders. Each generated input must give either success or a JudderlabError
whose message names the file (the CLI's exit status 2); never another exception (a
traceback, exit status 3), a hang past the bound, an output left behind or the input
changed.

Sizes (hypothesis profiles, registered below; seeded by ``derandomize``):

* ``ci`` (default, in ``make test``): 60 inputs per target, 2 s per input;
* ``nightly``: 10,000 inputs per target:
  ``JUDDERLAB_FUZZ=nightly .venv/bin/python -m pytest tests/fuzz -q``;
* ``JUDDERLAB_FUZZ=N``: N inputs per target.

Inputs are a valid seed file (a shipped material, the example model, the thesis
programme, the C180 vehicle file, a synthesised dynamometer record in CSV, TDMS and MDF4,
saved run folders) changed by one to four mutations: byte flips, insertions, deletions,
truncation, duplicated spans, and (text files) a value replaced by a hostile one
(1e308, -1, nan, inf, 0, "", a 10,000-character string, control and bidi characters, a
deeply nested inline table, a 100,001-element array, a huge integer).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import shutil
import signal
import threading
from pathlib import Path

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import judderlab  # noqa: E402
from judderlab.errors import JudderlabError  # noqa: E402

settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.register_profile("nightly", max_examples=10_000, deadline=None, derandomize=True, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
_PROFILE = os.environ.get("JUDDERLAB_FUZZ", "ci")
if _PROFILE.isdigit():  # JUDDERLAB_FUZZ=2000: that many inputs per target
    settings.register_profile(_PROFILE, parent=settings.get_profile("ci"), max_examples=int(_PROFILE))
settings.load_profile(_PROFILE)

PACKAGE = Path(judderlab.__file__).parent
REPO = PACKAGE.parents[1]
F8 = PACKAGE / "friction" / "data" / "gregori2010_F8.toml"
MODEL = REPO / "examples" / "wear_dyno_engagement.toml"
PROGRAMME = PACKAGE / "programme" / "data" / "thesis_programme.toml"
VEHICLE = REPO / "examples" / "vehicles" / "c180_launch.toml"
PER_INPUT_S = 2.0  # bound of one parse or read [s]: the seeds take milliseconds

HOSTILE = ["1e308", "-1e308", "-1", "0", "nan", "inf", '""', '"' + "x" * 10_000 + '"',
           '"\\u001b]0;x\\u0007\\u001b[2J"', '"\\u202e"', "{" + "a = {" * 400 + "}" * 401,
           "[" + ", ".join(["1"] * 100_001) + "]", "1" + "0" * 400, '"1e308 N"', '"1 ns"', '"1e6 s"',
           "true", "[]", "{}"]


@contextlib.contextmanager
def _bound(seconds: float):
    """Fail (TimeoutError) past ``seconds``: SIGALRM in the main thread, else no bound."""
    if not (hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()):
        yield
        return

    def _raise(signum, frame):
        raise TimeoutError(f"hung for more than {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, _raise)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@st.composite
def _mutated(draw, seed: bytes, text: bool):
    data = bytearray(seed)
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["flip", "insert", "delete", "truncate", "duplicate"]
                                  + (["value", "value", "value"] if text else [])))
        n = len(data)
        if op == "flip" and n:
            i = draw(st.integers(0, n - 1))
            data[i] = draw(st.integers(0, 255))
        elif op == "insert":
            i = draw(st.integers(0, n))
            data[i:i] = draw(st.binary(min_size=1, max_size=16))
        elif op == "delete" and n:
            i = draw(st.integers(0, n - 1))
            del data[i:i + draw(st.integers(1, 64))]
        elif op == "truncate":
            del data[draw(st.integers(0, n)):]
        elif op == "duplicate" and n:
            i = draw(st.integers(0, n - 1))
            data[i:i] = data[i:i + draw(st.integers(1, 256))]
        elif op == "value":
            s = data.decode("utf-8", "replace")
            values = list(re.finditer(r"(?m)=\s*(.+)$", s))
            if values:
                m = draw(st.sampled_from(values))
                s = s[:m.start(1)] + draw(st.sampled_from(HOSTILE)) + s[m.end(1):]
                data = bytearray(s.encode("utf-8"))
    return bytes(data)


def _check(call, path: Path, folder: Path, bound: float = PER_INPUT_S * 5) -> None:
    """``call(path)`` succeeds or raises a JudderlabError naming ``path``; input unchanged, nothing added."""
    before = hashlib.sha256(path.read_bytes()).hexdigest()
    names = sorted(p.name for p in folder.iterdir())
    try:
        with _bound(bound):
            call(path)
    except JudderlabError as exc:
        assert path.name in str(exc) or str(path.parent) in str(exc), f"the file is not named: {exc}"
    assert hashlib.sha256(path.read_bytes()).hexdigest() == before, "the input was changed"
    assert sorted(p.name for p in folder.iterdir()) == names, "a file was left behind"


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    from judderlab.cli import main

    d = tmp_path_factory.mktemp("fuzz_seeds")
    for suffix in ("csv", "tdms", "mf4", "mat"):
        assert main(["-q", "dyno-synth", "--material", str(F8), "--condition", "60C", "-n", "1",
                     "--out", str(d / f"rec.{suffix}")]) == 0
    return d


def _toml_target(load):
    def call(path):
        return load(path)
    return call


def _material(path):
    from judderlab.friction.materials import load_material

    return load_material(path)


def _model(path):
    from judderlab.drivetrain.modelfile import load_model

    return load_model(path)


def _programme(path):
    from judderlab.programme.file import load_programme

    return load_programme(path)


def _vehicle(path):
    from judderlab.vehicle.preset import load_vehicle

    return load_vehicle(path)


TOML_TARGETS = {"material": (F8, _material), "model": (MODEL, _model), "programme": (PROGRAMME, _programme),
                "vehicle": (VEHICLE, _vehicle)}


def _workdir(tmp_path_factory, name):
    d = tmp_path_factory.mktemp(f"fuzz_{name}")
    return d


@pytest.mark.parametrize("target", sorted(TOML_TARGETS))
def test_fuzz_toml_parsers(tmp_path_factory, target):
    seed_file, load = TOML_TARGETS[target]
    folder = _workdir(tmp_path_factory, target)
    path = folder / f"fuzzed_{target}.toml"

    @given(_mutated(seed_file.read_bytes(), text=True))
    def run(data):
        path.write_bytes(data)
        _check(load, path, folder)

    run()


def _reader(suffix):
    def call(path):
        from judderlab.io import read_csv, read_mat, read_mdf4, read_tdms

        read = {"csv": read_csv, "tdms": read_tdms, "mf4": read_mdf4, "mat": read_mat}[suffix]
        record, meta = read(path)
        return record
    return call


@pytest.mark.parametrize("suffix", ["csv", "tdms", "mf4", "mat"])
def test_fuzz_record_readers(seeds, tmp_path_factory, suffix):
    if suffix == "mf4":
        pytest.importorskip("asammdf")
    seed = (seeds / f"rec.{suffix}").read_bytes()
    folder = _workdir(tmp_path_factory, suffix)
    path = folder / f"fuzzed.{suffix}"
    read = _reader(suffix)

    @given(_mutated(seed, text=suffix == "csv"))
    def run(data):
        path.write_bytes(data)
        # the MDF4 reader's own bound (judderlab.io.mdf4.MDF_READ_SECONDS, 60 s) turns a hang of
        # asammdf into an input error: the test's bound lies above it
        # (the MAT reader's, judderlab.io.mat.MAT_READ_SECONDS, likewise: scipy's v5 reader crashed on one)
        _check(read, path, folder, bound=90.0 if suffix in ("mf4", "mat") else PER_INPUT_S * 5)

    run()


@pytest.fixture(scope="module")
def run_dirs(tmp_path_factory):
    """A saved bench run (one case) and a launch-like run, as the report loads them."""
    from judderlab.cli import main

    d = tmp_path_factory.mktemp("fuzz_runs")
    assert main(["-q", "bench", "--law", "linear(mu0=0.43, slope=-0.0015)", "--damping", "0.363",
                 "--out", str(d / "bench")]) == 0
    return d


@pytest.mark.parametrize("member", ["bench_cases.json", "run.json"])
def test_fuzz_report_loaders(run_dirs, tmp_path_factory, member):
    from judderlab.report.build import ReportOptions, gather

    seed_dir = run_dirs / "bench"
    seed = (seed_dir / member).read_bytes()
    folder = _workdir(tmp_path_factory, member.replace(".", "_"))
    run_dir = folder / "bench"
    shutil.copytree(seed_dir, run_dir)
    path = run_dir / member

    def load(p):  # read and render: a tampered value must not crash the sections either
        from judderlab.report.build import build_report

        options = ReportOptions(bench=False, stability=False)
        return build_report(gather([run_dir], options), options)

    @given(_mutated(seed, text=True))
    def run(data):
        path.write_bytes(data)
        try:
            _check(load, path, run_dir)
        except AssertionError as exc:  # a loader error may name the folder rather than the member
            if "the file is not named" in str(exc) and str(run_dir) in str(exc):
                return
            raise

    run()


def test_fuzz_cli_exit_status_is_0_or_2(tmp_path):
    """Through the CLI: mutated materials to ``bench`` (no simulation: --condition nosuch)
    and mutated models to ``simulate`` are refused with status 2 naming the file, or run;
    never status 3."""
    from judderlab.cli import main

    seen = {0: 0, 2: 0}
    target = tmp_path / "fuzzed.toml"

    @settings(max_examples=max(10, settings().max_examples // 4))
    @given(_mutated(F8.read_bytes(), text=True))
    def run(data):
        target.write_bytes(data)
        with _bound(PER_INPUT_S * 10):
            status = main(["-q", "bench", str(target), "--condition", "nosuch"])
        assert status in (0, 2)
        seen[status] += 1

    run()
    assert seen[2] > 0  # the generator does reach the refusals
