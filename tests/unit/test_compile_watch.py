"""judderlab._compile_watch: the first compile of a judderlab kernel in a process says so
on standard error when the command line asked for it, once; library calls stay silent."""

from __future__ import annotations

import pytest
from numba import njit

from judderlab import _compile_watch, progress


def _jitted(module: str):
    """A fresh jitted function defined in ``module`` (never cached: each call of this
    helper gives a function numba has to compile)."""
    space = {"__name__": module}
    exec("def probe(x):\n    return x + 1\n", space)  # noqa: S102 - a fixed text
    return njit(space["probe"])


@pytest.fixture
def watch(monkeypatch):
    _compile_watch.install()  # (done on import of any kernel module already; idempotent)
    monkeypatch.setitem(_compile_watch._STATE, "told", False)
    yield
    progress.set_compile_notice(False)
    progress.set_quiet(False)


def test_the_first_compile_of_a_judderlab_kernel_says_so_once(watch, capsys):
    progress.set_compile_notice(True)
    _jitted("elsewhere")(1)  # not judderlab's: nothing
    assert capsys.readouterr().err == ""
    _jitted("judderlab._probe")(1)
    err = capsys.readouterr().err
    assert "compiling judderlab's kernels for this machine" in err and err.count("\n") == 1
    assert _compile_watch._STATE["told"]
    _jitted("_jlgen_probe_0123")(1)  # a second compile in the same process: no second line
    assert capsys.readouterr().err == ""


def test_library_calls_and_quiet_commands_stay_silent(watch, capsys):
    _jitted("judderlab._probe")(1)  # the notice is the command line's, off for library calls
    assert capsys.readouterr().err == ""
    assert not _compile_watch._STATE["told"]  # left to a command line that compiles later
    progress.set_compile_notice(True)
    progress.set_quiet(True)
    _jitted("judderlab._probe")(1)
    assert capsys.readouterr().err == "" and _compile_watch._STATE["told"]


def test_a_failing_print_does_not_stop_the_compile(watch, monkeypatch):
    """A closed or broken stderr (the line fails) must not fail the kernel's compile."""
    def broken():
        raise BrokenPipeError("stderr closed")

    monkeypatch.setattr(progress, "compiling", broken)
    assert _jitted("judderlab._probe")(1) == 2 and _compile_watch._STATE["told"]


_PROBE = """
import importlib.util, sys
from judderlab import _compile_watch, progress
_compile_watch.install()
progress.set_compile_notice(True)
spec = importlib.util.spec_from_file_location("judderlab._probe_cached", sys.argv[1])
mod = sys.modules[spec.name] = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mod)
print(mod.probe(1.0))
"""


def test_a_cached_load_is_not_a_compile(tmp_path):
    """numba sends its compile event on a cache miss only: the kernel a first run compiled
    and cached is loaded by the next run, which prints nothing."""
    import os
    import subprocess
    import sys

    (tmp_path / "probe.py").write_text("from numba import njit\n\n\n@njit(cache=True)\n"
                                       "def probe(x):\n    return x + 1.0\n", encoding="utf-8")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    runs = [subprocess.run([sys.executable, "-c", _PROBE, str(tmp_path / "probe.py")], env=env, capture_output=True,
                           text=True, timeout=120) for _ in range(2)]
    assert [r.stdout.strip() for r in runs] == ["2.0", "2.0"], [r.stderr for r in runs]
    assert "compiling judderlab's kernels" in runs[0].stderr
    assert "compiling" not in runs[1].stderr
