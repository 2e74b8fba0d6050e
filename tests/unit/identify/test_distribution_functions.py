"""identify takes the F-test's p-value and the t quantile from scipy.special (fdtrc,
stdtrit: importing scipy.stats costs about half a second of the command's start-up). They
are the functions scipy.stats.f.sf and t.ppf evaluate, so the p-values, intervals and the
linear/polynomial choice are the ones scipy.stats gives: equal to the bit here."""

import numpy as np
from scipy import special, stats


def test_the_f_survival_function_is_scipy_stats():
    rng = np.random.default_rng(0)
    F = np.concatenate([[0.0, 1e-12, 1.0, 1e6], rng.exponential(3.0, 500)])
    for dof in (1, 2, 7, 40, 1000, 123456):
        np.testing.assert_array_equal(special.fdtrc(1, dof, F), stats.f.sf(F, 1, dof))


def test_the_t_quantile_is_scipy_stats():
    for df in range(1, 300):
        assert float(special.stdtrit(df, 0.975)) == float(stats.t.ppf(0.975, df))
