"""judderlab._special against scipy.special (the functions identify used before): the F
distribution's survival function and Student's t quantile over the degrees of freedom,
F values and probabilities stated in the module, to its stated relative tolerances."""

from __future__ import annotations

import math

import pytest
from scipy.special import betainc as scipy_betainc
from scipy.special import fdtrc, stdtr, stdtrit

from judderlab._special import betainc, f_sf, t_cdf, t_ppf

SMALL = [1, 2, 3, 4, 5, 7, 10, 20, 30, 50, 100, 300, 1000]
LARGE = [1e4, 3e4, 1e5, 1e6, 1e7, 1e8]
F_VALUES = [1e-8, 1e-3, 0.1, 0.5, 1.0, 2.0, 4.0, 10.0, 30.0, 100.0, 1e3, 1e6]
P_VALUES = [0.6, 0.75, 0.9, 0.95, 0.975, 0.99, 0.999, 1 - 1e-6, 1 - 1e-9]


@pytest.mark.parametrize("dfs, rtol", [(SMALL, 1e-12), (LARGE, 1e-8)])
def test_f_survival_and_t_quantile_are_scipys(dfs, rtol):
    for d2 in dfs:
        for d1 in (1, 2, 5):
            for f in F_VALUES:
                expected = fdtrc(d1, d2, f)
                if expected > 1e-300:  # (far tails underflow in both)
                    assert f_sf(d1, d2, f) == pytest.approx(expected, rel=rtol), (d1, d2, f)
        for p in P_VALUES:
            assert t_ppf(d2, p) == pytest.approx(stdtrit(d2, p), rel=rtol), (d2, p)
            assert t_ppf(d2, 1 - p) == pytest.approx(stdtrit(d2, 1 - p), rel=rtol), (d2, 1 - p)
        for t in (-10.0, -1.0, 0.3, 2.0, 50.0):
            assert t_cdf(d2, t) == pytest.approx(stdtr(d2, t), rel=rtol), (d2, t)


def test_edges_and_the_incomplete_beta_function():
    assert f_sf(1, 10, 0.0) == 1.0 and f_sf(1, 10, math.inf) == 0.0
    assert math.isnan(f_sf(1, 10, math.nan)) and math.isnan(t_cdf(5, math.nan))  # as scipy's
    assert t_ppf(7, 0.5) == 0.0 and t_cdf(7, 0.0) == 0.5
    for a, b, x in [(0.5, 0.5, 0.3), (2.0, 3.0, 0.9), (50.0, 0.5, 0.99), (0.5, 200.0, 1e-4)]:
        assert betainc(a, b, x) == pytest.approx(scipy_betainc(a, b, x), rel=1e-12), (a, b, x)
    # large a and b: log B(a, b) by Stirling's series (the log-gamma terms would cancel)
    assert betainc(1e3, 1e3, 0.5) == pytest.approx(0.5, rel=1e-13)
    assert betainc(5e7, 5e7, 0.5) == pytest.approx(0.5, rel=2e-8)  # (1.0e-8 off)
    with pytest.raises(ValueError, match="0 < p < 1"):
        t_ppf(3, 1.0)
    with pytest.raises(ValueError, match="a > 0"):
        betainc(0.0, 1.0, 0.5)


def test_identify_no_longer_imports_scipy_special():
    """The reason for the module: identify's command starts without scipy.special (0.2 s)."""
    import subprocess
    import sys

    code = ("import sys; from judderlab.identify import fit, uncertainty; "
            "import judderlab._special; print('scipy.special' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
