"""Virtual bench, linear friction laws: simulated R against -i F_n r_m^2 mu' (issue 3).

For a linear law mu = mu0 + mu' v the slipping clutch adds exactly i F_n r_m^2 mu' to the
bar's damping (the equation of motion stays linear while the disc slips), so
R = -(C_coupled - C_free) must equal R_lin = -i F_n r_m^2 mu' = -25.7049 mu' at every
machine-damping level (docs/thesis.md, the judder bench). The grid spans the thesis's gradients,
-0.01 ... +0.01 s/m, at all 11 levels of the bench's damping control.
"""

import numpy as np
import pytest

from judderlab.bench import BenchCase, DampingEscalation, clutch_damping_factor, BenchParameters, run_bench
from judderlab.friction import LinearFriction

GRADIENTS = np.round(np.linspace(-0.01, 0.01, 11), 6)  # [s/m]
LEVELS = DampingEscalation().levels  # 0.033 ... 0.363 N m s/rad
FACTOR = clutch_damping_factor(BenchParameters())  # 25.7049 N m^2


@pytest.fixture(scope="module")
def grid():
    cases = [BenchCase("grid", f"{g:+.3f}", LinearFriction(0.45, float(g))) for g in GRADIENTS]
    return {level: run_bench(cases, damping=level, traces=False) for level in LEVELS}


def test_r_matches_the_linear_prediction_wherever_the_measurement_converges(grid):
    checked = 0
    for level, result in grid.items():
        for g, case in zip(GRADIENTS, result.cases):
            R_lin = -FACTOR * g
            assert case.R_lin == pytest.approx(R_lin, rel=1e-12)
            if not case.converged:
                continue
            checked += 1
            # issue 3: within 2 % or 0.002 N m s/rad
            tol = max(0.02 * abs(R_lin), 0.002)
            assert abs(case.R - R_lin) <= tol, (level, g, case.R, R_lin)
            assert abs(case.R_logdec - R_lin) <= tol, (level, g, case.R_logdec, R_lin)
            # tighter regression bound: RK4 at 1 ms adds ~1e-8 N m s/rad of numerical
            # damping and the fit model is exact, so 1e-4 N m s/rad leaves a wide margin
            assert abs(case.R - R_lin) <= 1e-4, (level, g, case.R, R_lin)
    # every (gradient, level) with C_maq > R_lin converges: 88 of the 121 pairs
    assert checked == sum(level - (-FACTOR * g) > 0 for level in LEVELS for g in GRADIENTS)


def test_divergence_happens_exactly_where_the_linear_damping_is_negative(grid):
    for level, result in grid.items():
        for g, case in zip(GRADIENTS, result.cases):
            margin = level + FACTOR * g  # C_maq - R_lin: the coupled damping
            if abs(margin) < 2e-3:  # too close to neutral to call either way
                continue
            assert case.diverged == (margin < 0), (level, g, margin, case.history[-1].reason)


def test_free_damping_is_the_machine_damping(grid):
    for level, result in grid.items():
        for case in result.cases:
            if case.converged:
                # the free ring-down is the bar on the eddy-current brake alone
                assert case.C_free == pytest.approx(level, abs=1e-5)
                assert case.f_free == pytest.approx(np.sqrt(100 / 0.035 - (level / 0.07) ** 2) / (2 * np.pi),
                                                    rel=1e-5)
