"""simulate_evaluate (the fused kernel and the estimates task by task on every core)
against simulate_arrays (one parallel launch) and the estimates of its whole result.

Both run the same _jlb_chunk on the same lockstep chunks of 256 members (a task is a
whole number of chunks), and the estimators are per member, so the results must be
equal to the bit (tolerance 0) whatever the task size and the number of threads. The set
exercises the kernel's branches: slipping throughout, a stick before the opening and mu
clamped at zero (steep falling mu), growing oscillations (a falling mu at low damping) and a
rising mu.
"""

import numpy as np
import pytest

from judderlab.bench import BenchParameters, EngagementProtocol
from judderlab.bench.damping import _inputs, _log_decrement, damping_both_batch
from judderlab.bench.fast import linear_code, simulate_arrays, simulate_evaluate
from judderlab.bench.preset import RPM
from judderlab.bench.run import _evaluate_windows

B = 700  # three lockstep chunks (256, 256, 188): tasks of 256 and 512 split it differently


def _batch():
    rng = np.random.default_rng(17)
    mu0 = 0.43 + 0.02 * rng.standard_normal(B)
    grad = rng.choice([0.004, -0.003, -0.02, -0.06], B) + 1e-3 * rng.standard_normal(B)
    speeds = rng.choice([200.0, 500.0, 800.0], B) * RPM
    damps = rng.choice([0.033, 0.363], B)
    return np.stack([mu0, grad]), speeds, damps


def _raw(ew):
    return {"c": ew.angle_coupled, "f": ew.angle_free, "stick": ew.stick, "status": ew.status,
            "n_valid": ew.n_valid, "mu_min": ew.mu_min}


@pytest.mark.parametrize("threads,task", [(1, None), (2, None), (2, 512), (3, 300)])
def test_tasks_on_threads_equal_one_parallel_launch_to_the_bit(threads, task):
    lp, speeds, damps = _batch()
    par, prot = BenchParameters(), EngagementProtocol()
    kw = dict(dt=1e-3, output_interval=1e-2)
    whole = simulate_arrays(linear_code(), 0, lp, speeds, damps, par, prot, **kw)
    # the set reaches the branches: stuck before the opening, mu clamped at zero, and clean members
    assert np.any(np.isfinite(whole.stick)) and np.any(whole.mu_min < 0) and np.any(~np.isfinite(whole.stick))
    got = simulate_evaluate(linear_code(), 0, lp, speeds, damps, par, prot, _raw, threads=threads, task=task, **kw)
    for key, expected in _raw(whole).items():
        np.testing.assert_array_equal(got[key], expected, err_msg=key)  # NaN == NaN here
    est = simulate_evaluate(linear_code(), 0, lp, speeds, damps, par, prot,
                            lambda ew: _evaluate_windows(ew, par, prot, 1), threads=threads, task=task, **kw)
    ref = _evaluate_windows(whole, par, prot, None)
    assert np.sum(ref["C_fit"] > 0) > B // 4 and np.sum(ref["C_fit"] < 0) > B // 4  # decaying and growing
    for key, expected in ref.items():
        np.testing.assert_array_equal(est[key], expected, err_msg=key)


def test_an_error_in_a_task_reaches_the_caller():
    lp, speeds, damps = _batch()

    def evaluate(ew):
        raise RuntimeError("evaluation failed")

    with pytest.raises(RuntimeError, match="evaluation failed"):
        simulate_evaluate(linear_code(), 0, lp, speeds, damps, BenchParameters(), EngagementProtocol(), evaluate,
                          dt=1e-3, output_interval=1e-2, threads=2)


def test_serial_log_decrement_and_fit_equal_the_parallel_ones_to_the_bit():
    # damped and growing 12-40 Hz cosines with noise: the same member functions on one
    # thread (threads=1: _jl_logdec_serial, one fit thread) and on all cores
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 1.9, 1e-2)
    n = 300
    delta = rng.uniform(-1.0, 6.0, n)
    f = rng.uniform(12.0, 40.0, n)
    x = np.exp(-delta[:, None] * t) * np.cos(2 * np.pi * f[:, None] * t + rng.uniform(0, 6, n)[:, None])
    x += 1e-4 * rng.standard_normal(x.shape)
    stop = rng.uniform(0.5, 1.9, n)  # windows of different lengths
    tt, xx, JJ, mask = _inputs(t, x, 0.035, (np.zeros(n), stop))
    one = _log_decrement(tt, xx, JJ, mask, None, 2.0, 1e-3, 1e-9, threads=1)
    every = _log_decrement(tt, xx, JJ, mask, None, 2.0, 1e-3, 1e-9)
    assert one.measurable.sum() > n // 2
    for key in ("damping", "decay_rate", "frequency", "equilibrium", "amplitude", "cycles", "measurable"):
        np.testing.assert_array_equal(getattr(one, key), getattr(every, key), err_msg=key)
    assert one.reason == every.reason
    ld1, fit1 = damping_both_batch(t, x, 0.035, window=(np.zeros(n), stop), threads=1)
    ld2, fit2 = damping_both_batch(t, x, 0.035, window=(np.zeros(n), stop), threads=2)
    np.testing.assert_array_equal(ld1.damping, ld2.damping)
    np.testing.assert_array_equal(fit1.damping, fit2.damping)
    assert fit1.reason == fit2.reason


@pytest.mark.parametrize("n", [1, 255, 256, 257, 700, 5000, 60001])
@pytest.mark.parametrize("threads", [1, 2, 3])
def test_default_tasks_are_whole_chunks_covering_the_batch(n, threads):
    from judderlab.bench.fast import _task_bounds

    bounds = _task_bounds(n, 256, None, threads)
    assert bounds[0][0] == 0 and bounds[-1][1] == n
    assert all(a[1] == b[0] for a, b in zip(bounds, bounds[1:]))  # consecutive, no gap or overlap
    assert all(a % 256 == 0 and (b - a) in (256, 512) for a, b in bounds[:-1])  # one or two lockstep chunks
    if len(bounds) > 2 * threads:  # the last 2 threads tasks are one chunk (the threads end together)
        assert all(b - a <= 256 for a, b in bounds[-2 * threads:])


_CACHE_SCRIPT = r"""
import json, numpy as np
from judderlab.bench import BenchParameters, EngagementProtocol, _fitkernel
from judderlab.bench._fused_kernel import for_registered_laws
from judderlab.bench.fast import linear_code, simulate_evaluate
from judderlab.bench.run import _evaluate_windows
par, prot = BenchParameters(), EngagementProtocol()
lp = np.array([[0.43] * 300, [-0.001] * 300])
simulate_evaluate(linear_code(), 0, lp, np.full(300, 50.0), np.full(300, 0.363), par, prot,
                  lambda ew: _evaluate_windows(ew, par, prot, 1), dt=1e-3, output_interval=1e-2, threads=2)
fs = [for_registered_laws()._jlb_bench_serial, _fitkernel._jl_logdec_serial]
print(json.dumps([[sum(f.stats.cache_hits.values()), sum(f.stats.cache_misses.values())] for f in fs]))
"""


def test_the_serial_kernels_load_from_numbas_cache():
    import json
    import subprocess
    import sys

    def run():
        out = subprocess.run([sys.executable, "-c", _CACHE_SCRIPT], capture_output=True, text=True, timeout=900,
                             check=True)
        return json.loads(out.stdout.strip().splitlines()[-1])

    run()  # the first run may compile them into the cache
    assert run() == [[1, 0], [1, 0]]  # a later process loads each from it, compiles none


def test_an_empty_batch_gives_empty_results():
    """No members: the same keys as a batch's, each empty (one empty task, no kernel work)."""
    par, prot = BenchParameters(), EngagementProtocol()
    kw = dict(dt=1e-3, output_interval=1e-2)
    got = simulate_evaluate(linear_code(), 0, np.zeros((2, 0)), np.zeros(0), np.zeros(0), par, prot, _raw, **kw)
    lp, speeds, damps = _batch()
    one = simulate_evaluate(linear_code(), 0, lp[:, :1], speeds[:1], damps[:1], par, prot, _raw, **kw)
    assert set(got) == set(one)
    assert all(len(v) == 0 for v in got.values())


def test_calls_sharing_a_pool_equal_calls_of_their_own_to_the_bit():
    """Two calls on one executor (their tasks queued one behind the other, as a programme's
    chunks run) give each call's own numbers; an error in one call's task reaches its caller."""
    from concurrent.futures import ThreadPoolExecutor

    lp, speeds, damps = _batch()
    par, prot = BenchParameters(), EngagementProtocol()
    kw = dict(dt=1e-3, output_interval=1e-2, threads=2)
    halves = [(lp[:, :300], speeds[:300], damps[:300]), (lp[:, 300:], speeds[300:], damps[300:])]
    own = [simulate_evaluate(linear_code(), 0, *h, par, prot, _raw, **kw) for h in halves]
    with ThreadPoolExecutor(2) as pool, ThreadPoolExecutor(2) as callers:
        shared = [f.result() for f in [callers.submit(simulate_evaluate, linear_code(), 0, *h, par, prot, _raw,
                                                      pool=pool, **kw) for h in halves]]

        def fails(ew):
            raise RuntimeError("task failed")

        with pytest.raises(RuntimeError, match="task failed"):
            simulate_evaluate(linear_code(), 0, *halves[0], par, prot, fails, pool=pool, **kw)
    for got, expected in zip(shared, own):
        for key in expected:
            np.testing.assert_array_equal(got[key], expected[key], err_msg=key)
