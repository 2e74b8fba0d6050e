"""judderlab._numba_load: cached kernels load without numba's registry refresh, and a
compile later in the same process still sees every registry."""

import json
import os
import subprocess
import sys
import types

import pytest

from judderlab import _numba_load

SCRIPT = r"""
import json, sys
import numpy as np
from judderlab.drivetrain._kernel import _jl_solve   # cached, plain loops
A = np.array([[2.0, 1.0], [1.0, 3.0]])
x = np.array([3.0, 5.0])
ok = _jl_solve(A, x, 2)
m = [bool(ok), float(x[0]), float(x[1])]
from judderlab.bench.damping import damping_log_decrement_batch   # a cached prange kernel that allocates
t = np.arange(0.0, 2.0, 1e-3)
delta = np.linspace(0.5, 3.0, 200)
est = damping_log_decrement_batch(t, np.exp(-delta[:, None] * t) * np.cos(2 * np.pi * 12.0 * t), 0.035)
m.append(float(np.max(np.abs(est.decay_rate / delta - 1.0))))
light = "numba.np.arraymath" not in sys.modules and "scipy.linalg" not in sys.modules
from numba import njit
@njit
def g(a):                      # compiled here: needs the registries the load skipped
    return np.median(a) + np.linalg.norm(a)
print(json.dumps([m, light, g(np.array([3.0, 4.0]))]))
"""


def _run(**env):
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=600, check=True,
                         env={**os.environ, **env})
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_cached_kernel_loads_without_registries_and_later_compiles_work():
    _run()  # the first run may compile _jl_solve into numba's cache (then registries load)
    solved, light, later = _run()
    # [[2, 1], [1, 3]] x = [3, 5]: x = (4/5, 7/5); elimination rounds, so a few ulp
    assert solved[0] is True and solved[1:3] == pytest.approx([0.8, 1.4], rel=1e-15)
    # 200 damped 12 Hz cosines at 1 kHz, decay rates 0.5-3 1/s: the log decrement of the
    # parabola-refined turning points is within 7e-7 of the rate (measured); 1e-5 bound
    assert solved[3] < 1e-5
    assert light, "a cached kernel's load imported numba's lowering registries"
    assert later == 3.5 + 5.0  # median(3, 4) + |(3, 4)|: the later compile had arraymath and linalg


def test_only_judderlab_functions_take_the_short_load():
    def fake(module):
        return types.SimpleNamespace(_py_func=types.SimpleNamespace(__module__=module))

    assert _numba_load._ours(fake("judderlab.bench._fused_kernel"))
    assert _numba_load._ours(fake("_jlgen_topology_0123456789abcdef0123"))
    assert not _numba_load._ours(fake("judderlabextra.kernels"))
    assert not _numba_load._ours(fake("mypackage.kernels"))
    assert not _numba_load._ours(types.SimpleNamespace())


def test_the_full_load_can_be_asked_for():
    solved, light, _ = _run(JUDDERLAB_NUMBA_LOAD="full")
    assert not light  # numba's own load: its registries (and scipy.linalg) imported
    assert solved[0] is True and solved[3] < 1e-5


def test_an_unknown_load_mode_is_refused_by_name(tmp_path):
    # a typo in the variable is not taken as the default: exit 2, the variable named, nothing written
    env = {**os.environ, "JUDDERLAB_NUMBA_LOAD": "ful"}
    out = subprocess.run([sys.executable, "-m", "judderlab", "bench", "--out", str(tmp_path / "run")],
                         capture_output=True, text=True, timeout=600, env=env)
    assert out.returncode == 2, out.stderr
    assert "JUDDERLAB_NUMBA_LOAD" in out.stderr and "'ful'" in out.stderr and "Traceback" not in out.stderr
    assert not any(tmp_path.iterdir())
