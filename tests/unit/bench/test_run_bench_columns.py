"""run_bench_columns (the programme's columnar path) against run_bench's CaseResults.

The columns are computed element by element with the same arithmetic as _case_result, so
they must equal the records to the bit (tolerance 0), on a set that exercises every
branch: R measurable and not, engagements that diverge (a steep falling mu at a low fixed
damping), escalation, both estimators and a non-linear law (R_lin from dmu_dv).
"""

import numpy as np
import pytest

from judderlab.bench.preset import RPM
from judderlab.bench.run import BenchCase, run_bench, run_bench_columns
from judderlab.friction.laws import LinearFriction, PolynomialFriction
from judderlab.programme.runner import _VERDICT_CODE

_CASES = [BenchCase("c", str(k), law, w * RPM) for k, (law, w) in enumerate([
    (LinearFriction(0.45, 0.004), 500.0),  # rising mu: low sensitivity
    (LinearFriction(0.45, -0.003), 200.0),
    (LinearFriction(0.45, -0.02), 800.0),  # steep fall: diverges at low damping
    (LinearFriction(0.45, -0.03), 200.0),
    (PolynomialFriction((0.45, -0.02, 0.0018)), 500.0),
])]


def _columns_of_records(cases):
    return {
        "R": np.array([c.R for c in cases]), "R_lin": np.array([c.R_lin for c in cases]),
        "R_logdec": np.array([c.R_logdec for c in cases]), "C_coupled": np.array([c.C_coupled for c in cases]),
        "C_free": np.array([c.C_free for c in cases]),
        "verdict": np.array([_VERDICT_CODE[c.verdict] for c in cases]),
        "converged": np.array([c.converged for c in cases]), "level": np.array([c.level for c in cases]),
        "damping": np.array([c.damping for c in cases]),
    }


@pytest.mark.parametrize("damping,estimator", [(0.033, "fit"), (0.099, "log-decrement"), (None, "fit")])
def test_columns_equal_the_records_to_the_bit(damping, estimator):
    kw = dict(damping=damping, estimator=estimator, output_interval=1e-2, dt=1e-3,
              strategy="sequential" if damping is None else "all-levels")
    records = _columns_of_records(run_bench(_CASES, traces=False, **kw).cases)
    columns = run_bench_columns(_CASES, **kw)
    assert set(columns) == set(records)
    for key, expected in records.items():
        np.testing.assert_array_equal(columns[key], expected, err_msg=key)  # NaN == NaN here
    if damping == 0.033:  # the set exercises the divergence branches
        assert not columns["converged"].all() and columns["converged"].any()


def test_law_check_of_the_columns_path_names_the_first_bad_case():
    from judderlab.errors import ModelError

    bad = [_CASES[0], BenchCase("c", "bad", LinearFriction(0.05, -0.05), 500.0 * RPM)]
    with pytest.raises(ModelError, match="must stay > 0") as err:
        run_bench_columns(bad, damping=0.363)
    assert err.value.field == "c.bad"


@pytest.mark.parametrize("damping,estimator", [(0.033, "fit"), (0.099, "log-decrement"), (None, "fit")])
def test_linear_columns_equal_the_cases_columns_to_the_bit(damping, estimator):
    # the programme's path for linear laws (arrays in, no LinearFriction or BenchCase per
    # engagement) against run_bench_columns of the same cases: the same arithmetic, so
    # tolerance 0, on laws that diverge at the low levels, escalate and converge
    from judderlab.bench.run import run_bench_linear_columns

    linear = [c for c in _CASES if isinstance(c.friction, LinearFriction)]
    mu0 = np.array([c.friction.mu0 for c in linear])
    gradient = np.array([c.friction.gradient for c in linear])
    speeds = np.array([c.motor_speed for c in linear])
    kw = dict(damping=damping, estimator=estimator, output_interval=1e-2, dt=1e-3)
    expected = run_bench_columns(linear, strategy="sequential" if damping is None else "all-levels", **kw)
    columns = run_bench_linear_columns(mu0, gradient, speeds, **kw)
    assert set(columns) == set(expected)
    for key, value in expected.items():
        assert columns[key].dtype == value.dtype, key
        np.testing.assert_array_equal(columns[key], value, err_msg=key)
    if damping is None:  # escalated: some cases measured above the first level
        assert (columns["level"] > 1).any() and (columns["level"] == 1).any()


def test_linear_columns_leave_a_bad_law_to_the_cases_path():
    # None (the caller then builds the cases, which raise their own located error)
    from judderlab.bench.run import run_bench_linear_columns

    speeds = np.full(2, 500.0 * RPM)
    assert run_bench_linear_columns(np.array([0.45, 0.05]), np.array([0.0, -0.05]), speeds, damping=0.363) is None
    assert run_bench_linear_columns(np.array([0.45, np.nan]), np.zeros(2), speeds, damping=0.363) is None
    assert run_bench_linear_columns(np.array([0.45, 0.45]), np.zeros(2), np.array([50.0, 0.0]), damping=0.363) is None


def test_the_warm_up_calls_the_kernels_with_the_linear_columns_argument_types():
    # linear_columns_warmup's two steps call the fused kernel and the damping estimators as
    # run_bench_linear_columns does: after a run, the warm-up adds no specialisation (a
    # different argument type would compile or load another one, the cost it is there to
    # move off the tasks' threads), and a run after it gives the same numbers
    from judderlab.bench import _fitkernel
    from judderlab.bench.fast import _fused_module
    from judderlab.bench.run import linear_columns_warmup, run_bench_linear_columns

    kernels = (_fused_module()._jlb_bench_serial, _fitkernel._jl_logdec_serial, _fitkernel._jl_fit,
               _fitkernel._jl_logdec)
    mu0, grad, speeds = np.array([0.45, 0.46, 0.44]), np.array([0.004, -0.003, -0.001]), np.array([20.9, 52.4, 83.8])
    run = dict(damping=0.363, dt=1e-3, output_interval=0.01, threads=1)
    before = run_bench_linear_columns(mu0, grad, speeds, **run)
    used = [list(k.signatures) for k in kernels]
    linear_columns_warmup(dt=1e-3, output_interval=0.01)()
    assert [list(k.signatures) for k in kernels] == used and all(used[:3])
    after = run_bench_linear_columns(mu0, grad, speeds, **run)
    for key in before:
        np.testing.assert_array_equal(after[key], before[key])
