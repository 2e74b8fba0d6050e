"""Fits on plain synthetic (v, mu) points with known truth and white Gaussian noise.

Tolerances follow from the noise: for ordinary least squares on n points with residual
standard deviation sigma, SE(gradient) = sigma / (sqrt(n) std(v)); a 5-standard-error
band fails with probability ~6e-7 per parameter, so seeded tests are not flaky.
"""

import numpy as np
import pytest

from judderlab.errors import IdentificationError
from judderlab.friction import LinearFriction, PolynomialFriction, StribeckFriction
from judderlab.identify import fit_linear_lstsq, fit_polynomial_lstsq, fit_stribeck_lstsq, select_model

SIGMA = 0.008  # ~2 % torque noise on mu ~ 0.4, as on the KDK24 synthetic records


def _points(law, n=400, sigma=SIGMA, seed=0):
    rng = np.random.default_rng(seed)
    v = np.linspace(0.2, 13.0, n)
    return v, law.mu(v) + rng.normal(0.0, sigma, n)


def test_linear_exact_without_noise():
    v = np.linspace(0.0, 13.0, 50)
    params, report = fit_linear_lstsq(v, 0.43 + 0.013 * v)
    assert params == pytest.approx({"mu0": 0.43, "gradient": 0.013}, abs=1e-12)
    assert report.r2 == pytest.approx(1.0)
    assert report.n_points == 50 and report.dof == 48


@pytest.mark.parametrize("gradient", [-0.013, -0.003, 0.0, 0.005, 0.013])
def test_linear_recovers_truth_within_standard_errors(gradient):
    v, mu = _points(LinearFriction(0.42, gradient))
    params, report = fit_linear_lstsq(v, mu)
    expected_se = SIGMA / (np.sqrt(v.size) * v.std())
    assert report.standard_errors["gradient"] == pytest.approx(expected_se, rel=0.15)
    assert report.residual_std == pytest.approx(SIGMA, rel=0.15)
    assert params["gradient"] == pytest.approx(gradient, abs=5 * expected_se)
    assert params["mu0"] == pytest.approx(0.42, abs=5 * report.standard_errors["mu0"])
    LinearFriction(**params)  # params plug into the law


def test_linear_interval_coverage_about_95_percent():
    # 400 seeded repetitions: coverage of +-1.96 SE is binomial(400, 0.95): sd 1.1 %,
    # so [0.92, 0.98] is a > 2.7-sd band.
    truth = LinearFriction(0.42, -0.005)
    hits = 0
    for seed in range(400):
        params, report = fit_linear_lstsq(*_points(truth, n=100, seed=seed))
        hits += abs(params["gradient"] - truth.gradient) <= 1.96 * report.standard_errors["gradient"]
    assert 0.92 <= hits / 400 <= 0.98


def test_polynomial_recovers_coefficients():
    truth = PolynomialFriction((0.40, -0.012, 0.0008))
    v, mu = _points(truth, n=1000)
    params, report = fit_polynomial_lstsq(v, mu, degree=2)
    for k, c in enumerate(truth.coefficients):
        assert params["coefficients"][k] == pytest.approx(c, abs=5 * report.standard_errors[f"c{k}"])
    assert report.parameter_names == ("c0", "c1", "c2")
    assert report.covariance.shape == (3, 3)
    PolynomialFriction(**params)


def test_stribeck_recovers_parameters():
    truth = StribeckFriction(mu_coulomb=0.38, mu_static=0.48, stribeck_velocity=2.0, exponent=2.0, viscous=0.002)
    v = np.linspace(0.05, 13.0, 600)
    mu = truth.mu(v) + np.random.default_rng(1).normal(0.0, 0.002, v.size)
    params, report = fit_stribeck_lstsq(v, mu)
    for name in ("mu_coulomb", "mu_static", "stribeck_velocity", "viscous"):
        assert params[name] == pytest.approx(getattr(truth, name), abs=5 * report.standard_errors[name])
    StribeckFriction(**params)


def test_select_model_linear_and_polynomial():
    lin = select_model(*_points(LinearFriction(0.42, -0.003)))
    assert lin.model == "linear" and lin.p_value >= 0.05
    assert set(lin.params) == {"mu0", "gradient"}
    poly = select_model(*_points(PolynomialFriction((0.40, -0.012, 0.0008))))
    assert poly.model == "polynomial" and poly.p_value < 1e-6
    assert set(poly.params) == {"coefficients"}


@pytest.mark.parametrize("fit,n_min", [(fit_linear_lstsq, 3), (lambda v, m: fit_polynomial_lstsq(v, m, 2), 4),
                                       (fit_stribeck_lstsq, 5)])
def test_too_few_points_raise(fit, n_min):
    v = np.linspace(1.0, 2.0, n_min - 1)
    with pytest.raises(IdentificationError, match="need at least"):
        fit(v, 0.4 + 0 * v)


def test_singular_design_raises():
    v = np.full(20, 3.0)
    with pytest.raises(IdentificationError, match="singular"):
        fit_linear_lstsq(v, np.full(20, 0.4))


def test_length_mismatch_raises():
    with pytest.raises(IdentificationError, match="differ in length"):
        fit_linear_lstsq([1.0, 2.0, 3.0], [0.4, 0.4])


def test_non_finite_points_are_left_out():
    v = np.linspace(0.0, 10.0, 11)
    mu = 0.4 + 0.01 * v
    mu[3] = np.nan
    params, report = fit_linear_lstsq(v, mu)
    assert report.n_points == 10
    assert params["gradient"] == pytest.approx(0.01, abs=1e-12)


def test_stribeck_without_curvature_is_singular():
    v = np.linspace(0.2, 13.0, 300)
    with pytest.raises(IdentificationError, match="singular Jacobian"):
        fit_stribeck_lstsq(v, np.full(v.size, 0.4))
