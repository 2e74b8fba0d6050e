"""Bootstrap over engagements: pooled fit, interval coverage, judder flags."""

import numpy as np
import pytest

from judderlab.errors import IdentificationError
from judderlab.identify import fit_linear_lstsq, fit_polynomial_lstsq
from judderlab.identify.uncertainty import BENCH_OPERATING_SPEED, bootstrap_condition


def _condition(rng, gradient=-0.005, mu0=0.42, n=10, mu0_sd=0.005, gradient_sd=0.001, noise=0.0084):
    # KDK24-like engagements (thesis §5.3): ~125 slipping samples over 0.2..12.6 m/s,
    # sigma_mu 0.0084 (2 % torque noise), engagement-to-engagement scatter of mu0 and mu'
    out = []
    for _ in range(n):
        v = np.linspace(12.6, 0.2, 125)
        g = gradient + rng.normal(0, gradient_sd)
        out.append((v, mu0 + rng.normal(0, mu0_sd) + g * v + rng.normal(0, noise, v.size)))
    return out


def test_pooled_fit_equals_ols():
    pts = _condition(np.random.default_rng(1))
    u = bootstrap_condition(pts, seed=3)
    params, rep = fit_linear_lstsq(np.concatenate([p[0] for p in pts]), np.concatenate([p[1] for p in pts]))
    assert u.mu0 == pytest.approx(params["mu0"], abs=1e-12)
    assert u.slope == pytest.approx(params["gradient"], abs=1e-12)
    assert u.r2 == pytest.approx(rep.r2, abs=1e-12)
    assert u.residual_std == pytest.approx(rep.residual_std, rel=1e-9)
    assert u.n_engagements == 10 and u.n_points == 1250
    assert u.slope_ci95[0] < u.slope < u.slope_ci95[1]
    # linear law: the local slope is the gradient
    assert u.local_slope == pytest.approx(u.slope) and u.local_speed == pytest.approx(4.4245, abs=1e-3)
    # same seed, same interval
    assert bootstrap_condition(pts, seed=3).slope_ci95 == u.slope_ci95


def test_interval_covers_truth_in_about_95_percent():
    # 200 seeded conditions of 10 engagements; coverage is binomial(200, 0.95), sd 1.5 %:
    # accept 88-99 % (about -4.5 / +2.5 sd; below 88 % the interval is too narrow)
    rng = np.random.default_rng(2023)
    hits_slope = hits_mu0 = 0
    for rep in range(200):
        u = bootstrap_condition(_condition(rng), n_resamples=400, seed=rep)
        hits_slope += u.slope_ci95[0] <= -0.005 <= u.slope_ci95[1]
        hits_mu0 += u.mu0_ci95[0] <= 0.42 <= u.mu0_ci95[1]
    assert 0.88 <= hits_slope / 200 <= 0.99
    assert 0.88 <= hits_mu0 / 200 <= 0.99


@pytest.mark.parametrize("gradient,critical,certain", [(-0.013, True, True), (-0.003, False, False),
                                                       (0.01, False, False)])
def test_cjme_flags(gradient, critical, certain):
    u = bootstrap_condition(_condition(np.random.default_rng(5), gradient=gradient))
    assert (u.cjme_critical, u.cjme_certain) == (critical, certain)
    assert u.local_slope_negative == (gradient < 0)
    assert u.local_slope_critical == (gradient < -0.005)


def test_polynomial_local_slope_at_bench_speed():
    # F6 at 250 degC shape (thesis ch. 6): negative linear, positive quadratic term
    rng = np.random.default_rng(8)
    c = (0.40, -0.012, 0.0008)
    pts = []
    for _ in range(10):
        v = np.linspace(12.6, 0.2, 125)
        pts.append((v, c[0] + c[1] * v + c[2] * v**2 + rng.normal(0, 0.0084, v.size)))
    u = bootstrap_condition(pts, model="polynomial")
    params, _ = fit_polynomial_lstsq(np.concatenate([p[0] for p in pts]), np.concatenate([p[1] for p in pts]))
    assert u.coefficients == pytest.approx(params["coefficients"], abs=1e-10)
    truth = c[1] + 2 * c[2] * BENCH_OPERATING_SPEED  # -0.00492 s/m
    assert u.local_slope_ci95[0] <= truth <= u.local_slope_ci95[1]
    assert u.local_slope_negative and u.slope == pytest.approx(u.coefficients[1])


def test_errors():
    pts = _condition(np.random.default_rng(0), n=1)
    with pytest.raises(IdentificationError, match="at least 2 engagements"):
        bootstrap_condition(pts)
    with pytest.raises(IdentificationError, match="unknown model"):
        bootstrap_condition(_condition(np.random.default_rng(0)), model="cubic")
