"""Least-squares fits of friction laws to mu(v) points: ``fit_<law>_lstsq(v, mu)``.

Each returns ``(params, report)``: ``params`` are the keyword arguments of the
:mod:`judderlab.friction` law (``LinearFriction(**params)`` etc.), ``report`` a
:class:`FitReport`. A fit the data cannot support raises
:class:`~judderlab.errors.IdentificationError`.

Uncertainty: ordinary least squares with independent residuals of equal variance; the
covariance is s^2 (X^T X)^-1 with s^2 = RSS / (n - p) (linear in the parameters), or
s^2 (J^T J)^-1 at the optimum (Stribeck, Gauss-Newton approximation). Pooling points of
several engagements that scatter from each other makes these standard errors too small;
:func:`~judderlab.identify.fit_condition` also gives the spread over engagements.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from judderlab.errors import IdentificationError

__all__ = ["FitReport", "ModelChoice", "fit_linear_lstsq", "fit_polynomial_lstsq", "fit_stribeck_lstsq",
           "select_model"]


@dataclass(frozen=True)
class FitReport:
    """Quality and uncertainty of a fit.

    Attributes
    ----------
    method : str  e.g. ``"linear_lstsq"``.
    n_points : int  points used.
    parameter_names : tuple of str  order of ``covariance`` rows.
    standard_errors : dict  name -> standard error (units of the parameter).
    covariance : ndarray (p, p)  parameter covariance.
    residual_std : float  sqrt(RSS / (n - p)). [-]
    rss : float  residual sum of squares. [-]
    r2 : float  coefficient of determination 1 - RSS / TSS (nan if TSS = 0). [-]
    dof : int  n - p.
    aic : float  n ln(RSS / n) + 2 p (Gaussian AIC up to a constant).
    v_range : tuple  (min, max) sliding speed of the points. [m/s]
    """

    method: str
    n_points: int
    parameter_names: tuple
    standard_errors: dict
    covariance: np.ndarray
    residual_std: float
    rss: float
    r2: float
    dof: int
    aic: float
    v_range: tuple


def _points(v, mu, n_params, what):
    v = np.asarray(v, dtype=float).ravel()
    mu = np.asarray(mu, dtype=float).ravel()
    if v.shape != mu.shape:
        raise IdentificationError(f"{what}: v and mu differ in length ({v.size} vs {mu.size})")
    ok = np.isfinite(v) & np.isfinite(mu)
    v, mu = v[ok], mu[ok]
    if v.size <= n_params:
        raise IdentificationError(f"{what}: {v.size} finite points for {n_params} parameters; "
                                  f"need at least {n_params + 1}")
    return v, mu


def _report(method, names, v, mu, resid, cov):
    n, p = v.size, len(names)
    rss = float(resid @ resid)
    tss = float(np.sum((mu - mu.mean()) ** 2))
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    return FitReport(method, int(n), tuple(names), {k: float(s) for k, s in zip(names, se)}, cov,
                     math.sqrt(rss / (n - p)), rss, 1.0 - rss / tss if tss > 0 else float("nan"), n - p,
                     n * math.log(max(rss, 1e-300) / n) + 2 * p, (float(v.min()), float(v.max())))


def _poly_lstsq(v, mu, degree, method):
    p = degree + 1
    v, mu = _points(v, mu, p, method)
    X = np.vander(v, p, increasing=True)
    scale = np.max(np.abs(X), axis=0)
    scale[scale == 0] = 1.0
    Xs = X / scale
    if np.linalg.matrix_rank(Xs) < p:
        raise IdentificationError(f"{method}: the sliding speeds do not determine {p} coefficients "
                                  f"(singular design: {np.unique(v).size} distinct speeds)")
    beta_s, *_ = np.linalg.lstsq(Xs, mu, rcond=None)
    beta = beta_s / scale
    resid = mu - X @ beta
    s2 = float(resid @ resid) / (v.size - p)
    xtx_inv = np.linalg.inv(Xs.T @ Xs) / np.outer(scale, scale)
    return v, mu, beta, resid, s2 * xtx_inv


def fit_linear_lstsq(v, mu):
    """Fit mu = mu0 + gradient * v by ordinary least squares (the thesis's law, thesis §5.3).

    Parameters
    ----------
    v : array_like
        sliding speed at the mean radius. [m/s]
    mu : array_like
        friction coefficient. [-]

    Returns
    -------
    params : dict
        ``mu0`` [-], ``gradient`` [s/m]: keyword arguments of
        :class:`~judderlab.friction.LinearFriction`.
    report : FitReport
    """
    v, mu, beta, resid, cov = _poly_lstsq(v, mu, 1, "linear_lstsq")
    return {"mu0": float(beta[0]), "gradient": float(beta[1])}, _report(
        "linear_lstsq", ("mu0", "gradient"), v, mu, resid, cov)


def fit_polynomial_lstsq(v, mu, degree: int = 2):
    """Fit mu = sum_k c_k v^k, k = 0..degree, by ordinary least squares.

    Parameters
    ----------
    v : array_like  [m/s]
    mu : array_like  [-]
    degree : int
        polynomial degree (the thesis needed 2 for F6 at 250 °C, thesis §6.1).

    Returns
    -------
    params : dict
        ``coefficients``: tuple in increasing power (c_k in s^k/m^k), keyword argument of
        :class:`~judderlab.friction.PolynomialFriction`.
    report : FitReport
        parameter names ``c0 .. c<degree>``.
    """
    if int(degree) != degree or degree < 0:
        raise IdentificationError(f"polynomial degree must be a whole number >= 0, got {degree!r}")
    degree = int(degree)
    v, mu, beta, resid, cov = _poly_lstsq(v, mu, degree, "polynomial_lstsq")
    names = tuple(f"c{k}" for k in range(degree + 1))
    return {"coefficients": tuple(float(b) for b in beta)}, _report("polynomial_lstsq", names, v, mu, resid, cov)


def fit_stribeck_lstsq(v, mu, *, exponent: float | None = 2.0, initial=None):
    """Fit the Stribeck law (3.6) in mu by nonlinear least squares (scipy ``least_squares``).

    mu = mu_coulomb + (mu_static - mu_coulomb) exp(-(v / stribeck_velocity)^exponent) + viscous v

    Parameters
    ----------
    v : array_like  sliding speed, >= 0. [m/s]
    mu : array_like  [-]
    exponent : float or None
        fixed Stribeck exponent delta_s (>= 1); None fits it too. [-] (2)
    initial : dict, optional
        starting values by parameter name.

    Returns
    -------
    params : dict
        keyword arguments of :class:`~judderlab.friction.StribeckFriction`.
    report : FitReport

    Raises
    ------
    IdentificationError
        too few points, no convergence, or a singular Jacobian (e.g. no curvature in
        the data, so the Stribeck velocity is not identifiable).
    """
    from scipy.optimize import least_squares

    names = ["mu_coulomb", "mu_static", "stribeck_velocity", "viscous"] + (["exponent"] if exponent is None else [])
    v, mu = _points(v, mu, len(names), "stribeck_lstsq")
    v = np.abs(v)
    if v.max() <= 0:
        raise IdentificationError("stribeck_lstsq: all sliding speeds are zero")
    lo = v <= np.quantile(v, 0.1)
    hi = v >= np.quantile(v, 0.9)
    guess = {"mu_coulomb": float(np.mean(mu[hi])), "mu_static": float(np.mean(mu[lo])),
             "stribeck_velocity": 0.2 * float(v.max()), "viscous": 0.0, "exponent": 2.0}
    guess.update(initial or {})
    x0 = np.array([guess[k] for k in names], dtype=float)
    lower = np.array([-np.inf, -np.inf, 1e-6 * v.max(), -np.inf] + ([1.0] if exponent is None else []))
    upper = np.array([np.inf, np.inf, 100.0 * v.max(), np.inf] + ([20.0] if exponent is None else []))
    x0 = np.clip(x0, lower, upper)

    def model(x):
        d = x[4] if exponent is None else exponent
        return x[0] + (x[1] - x[0]) * np.exp(-(v / x[2]) ** d) + x[3] * v

    sol = least_squares(lambda x: model(x) - mu, x0, bounds=(lower, upper), x_scale="jac")
    if not sol.success:
        raise IdentificationError(f"stribeck_lstsq: no convergence ({sol.message})")
    J = sol.jac
    if np.linalg.matrix_rank(J, tol=1e-10 * np.abs(J).max()) < len(names):
        raise IdentificationError("stribeck_lstsq: singular Jacobian at the optimum; the data do not "
                                  "determine all Stribeck parameters (no curvature in mu(v)?)")
    resid = mu - model(sol.x)
    s2 = float(resid @ resid) / (v.size - len(names))
    try:
        cov = s2 * np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        raise IdentificationError("stribeck_lstsq: singular normal matrix at the optimum") from None
    params = {k: float(x) for k, x in zip(names, sol.x)}
    if exponent is not None:
        params["exponent"] = float(exponent)
    return params, _report("stribeck_lstsq", tuple(names), v, mu, resid, cov)


@dataclass(frozen=True)
class ModelChoice:
    """Linear vs 2nd-degree polynomial (:func:`select_model`).

    Attributes
    ----------
    model : str  ``"linear"`` or ``"polynomial"``.
    params : dict  keyword arguments of the chosen law.
    report : FitReport  of the chosen fit.
    f_statistic, p_value : float  the nested-model F-test.
    alpha : float  significance level used.
    linear, polynomial : tuple  (params, report) of both fits.
    """

    model: str
    params: dict
    report: FitReport
    f_statistic: float
    p_value: float
    alpha: float
    linear: tuple
    polynomial: tuple


def select_model(v, mu, *, alpha: float = 0.05) -> ModelChoice:
    """Choose between mu0 + mu' v and a 2nd-degree polynomial by an F-test at ``alpha``.

    F = (RSS_lin - RSS_poly) / (RSS_poly / (n - 3)), compared with F(1, n - 3); the
    polynomial is chosen when p < alpha (5 % by default).

    Why an F-test: the models are nested (the quadratic coefficient is zero for the
    linear law), so the F-test is the exact test of "is there curvature" under
    independent Gaussian residuals, and alpha states directly how often a truly linear
    material is called polynomial (the thesis's default is the linear law and it
    needed the polynomial only where the curvature was evident, F6 at 250 °C). AIC would
    amount to the same test at a fixed alpha of about 16 % for one extra parameter.
    Caveat: with correlated residuals (engagement-to-engagement offsets in pooled
    points, drifting sensors) the test is over-confident; judge curvature per
    engagement too (:func:`~judderlab.identify.fit_condition`).
    """
    from judderlab._special import f_sf  # the F distribution's survival function (scipy.special.fdtrc)

    lin = fit_linear_lstsq(v, mu)
    poly = fit_polynomial_lstsq(v, mu, 2)
    rss_l, rss_p, dof = lin[1].rss, poly[1].rss, poly[1].dof
    if rss_p <= 0:
        F, p = (math.inf, 0.0) if rss_l > 0 else (0.0, 1.0)
    else:
        F = max(rss_l - rss_p, 0.0) / (rss_p / dof)
        p = f_sf(1, dof, F)
    chosen = poly if p < alpha else lin
    return ModelChoice("polynomial" if p < alpha else "linear", chosen[0], chosen[1], float(F), p, alpha, lin, poly)
