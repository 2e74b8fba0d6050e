"""Uncertainty of a condition's friction law: bootstrap over engagements, and judder flags.

Method (:func:`bootstrap_condition`): the pooled least-squares fit (linear mu0 + mu' v,
or a polynomial) of a condition's engagements is repeated on ``n_resamples`` resamples
*of whole engagements* drawn with replacement (seeded ``numpy.random.default_rng``), so
the interval carries engagement-to-engagement scatter (force, wear state, offsets) and
not only the point noise that the OLS standard errors see. Each resample is solved from
per-engagement normal equations (X^T X, X^T mu summed with the resample counts), which
makes 2000 resamples cost milliseconds.

Interval: est ± t(0.975, n - 1) * sqrt(n / (n - 1)) * sd_boot, with n engagements and
sd_boot the standard deviation of the bootstrap estimates. The factor sqrt(n/(n-1))
undoes the bootstrap's (n-1)/n variance bias and the t quantile its small-sample
optimism (with 10 engagements a plain percentile interval covers only ~90 %). The
percentile interval is reported too (``percentile_ci95``).

Flags (:class:`ConditionUncertainty`):

* ``cjme_critical``: the fitted gradient dmu/dv < -0.005 s/m, the judder criterion of
  CJME 2023; ``cjme_certain``: the whole 95 % interval is below it.
* ``local_slope``: dmu/dv of the fitted law at the bench operating speed
  v_op = r_m,bench * omega (0.0845 m * 500 rpm = 4.42 m/s, the thesis's comparison
  speed); ``local_slope_negative`` when < 0 (the clutch then feeds the oscillation,
  its damping being -i F_n r_m^2 dmu/dv, docs/thesis.md, the judder bench), ``local_slope_critical`` when
  below -0.005 s/m. For a linear law the local slope is the gradient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from judderlab.errors import IdentificationError
from judderlab.units import RPM

__all__ = ["CJME_GRADIENT_LIMIT", "BENCH_OPERATING_SPEED", "ConditionUncertainty", "bootstrap_condition"]

CJME_GRADIENT_LIMIT = -0.005  # [s/m] CJME 2023 criterion: judder-prone when dmu/dv < this
BENCH_OPERATING_SPEED = 0.0845 * 500.0 * RPM  # [m/s] r_m,bench * 500 rpm = 4.42


@dataclass(frozen=True)
class ConditionUncertainty:
    """Pooled fit of a condition and its bootstrap uncertainty.

    Attributes
    ----------
    model : str  ``"linear"`` or ``"polynomial"``.
    coefficients : tuple  c0 (= mu0) [-], c1 (= slope) [s/m], c2 [s^2/m^2] ... pooled fit.
    mu0 : float  c0. [-]
    slope : float  c1, the linear gradient (for a polynomial: the linear term). [s/m]
    mu0_ci95, slope_ci95 : tuple  (low, high) 95 % interval (module docstring). [-], [s/m]
    percentile_ci95 : dict  name -> (low, high) bootstrap percentile interval.
    standard_errors : dict  name -> bootstrap standard error (bias-corrected as above).
    r2 : float  coefficient of determination of the pooled fit. [-]
    residual_std : float  sqrt(RSS / (n_points - p)) of the pooled fit. [-]
    n_engagements, n_points : int
    n_resamples : int
    seed : int or None
    local_speed : float  v_op the local slope is taken at. [m/s]
    local_slope : float  dmu/dv of the pooled law at v_op. [s/m]
    local_slope_ci95 : tuple  [s/m]
    cjme_critical, cjme_certain, local_slope_negative, local_slope_critical : bool
    """

    model: str
    coefficients: tuple
    mu0: float
    slope: float
    mu0_ci95: tuple
    slope_ci95: tuple
    percentile_ci95: dict
    standard_errors: dict
    r2: float
    residual_std: float
    n_engagements: int
    n_points: int
    n_resamples: int
    seed: int | None
    local_speed: float
    local_slope: float
    local_slope_ci95: tuple
    cjme_critical: bool
    cjme_certain: bool
    local_slope_negative: bool
    local_slope_critical: bool

    def law_params(self) -> dict:
        """Keyword arguments of LinearFriction / PolynomialFriction."""
        if self.model == "linear":
            return {"mu0": self.mu0, "gradient": self.slope}
        return {"coefficients": tuple(self.coefficients)}

    def to_record(self) -> dict:
        """Plain JSON-ready dict (tuples as lists)."""
        out = {}
        for k, v in self.__dict__.items():
            if isinstance(v, tuple):
                v = list(v)
            elif isinstance(v, dict):
                v = {a: list(b) if isinstance(b, tuple) else b for a, b in v.items()}
            out[k] = v
        return out


def _pairs(points):
    out = []
    for p in points:
        v, mu = (p.v, p.mu) if hasattr(p, "v") else p
        v = np.asarray(v, dtype=float).ravel()
        mu = np.asarray(mu, dtype=float).ravel()
        ok = np.isfinite(v) & np.isfinite(mu)
        out.append((v[ok], mu[ok]))
    return out


def bootstrap_condition(points, *, model: str = "linear", degree: int = 2, n_resamples: int = 2000,
                        seed: int | None = 0, local_speed: float = BENCH_OPERATING_SPEED,
                        gradient_limit: float = CJME_GRADIENT_LIMIT) -> ConditionUncertainty:
    """Pooled fit of one condition with a bootstrap over engagements (module docstring).

    Parameters
    ----------
    points : sequence of MuPoints or (v, mu) pairs
        one entry per engagement; v [m/s], mu [-].
    model : "linear" or "polynomial"
    degree : int  polynomial degree (model "polynomial").
    n_resamples : int  bootstrap resamples. [-] (2000)
    seed : int or None  seed of the resampling.
    local_speed : float  v_op for the local slope. [m/s] (4.42)
    gradient_limit : float  CJME criterion. [s/m] (-0.005)

    Returns
    -------
    ConditionUncertainty

    Raises
    ------
    IdentificationError
        fewer than 2 engagements, or too few points for the model.
    """
    from judderlab._special import t_ppf  # Student's t quantile (scipy.special.stdtrit)

    if model == "linear":
        p = 2
    elif model == "polynomial":
        p = int(degree) + 1
        if p < 2:
            raise IdentificationError("a polynomial for the uncertainty needs degree >= 1")
    else:
        raise IdentificationError(f"unknown model {model!r}; expected 'linear' or 'polynomial'")
    pairs = _pairs(points)
    n = len(pairs)
    if n < 2:
        raise IdentificationError(f"the bootstrap over engagements needs at least 2 engagements, got {n}")
    if int(n_resamples) < 10:
        raise IdentificationError(f"n_resamples must be >= 10, got {n_resamples!r}")
    n_points = sum(v.size for v, _ in pairs)
    if n_points <= p:
        raise IdentificationError(f"{n_points} finite points for {p} parameters")
    # per-engagement normal equations, axis convention (engagement, row, column)
    scale = max(float(max((np.abs(v).max() for v, _ in pairs if v.size), default=1.0)), 1e-12)
    xtx = np.zeros((n, p, p))
    xty = np.zeros((n, p))
    for k, (v, mu) in enumerate(pairs):
        X = np.vander(v / scale, p, increasing=True)
        xtx[k] = X.T @ X
        xty[k] = X.T @ mu
    unscale = scale ** -np.arange(p)

    def solve(weights):  # weights (b, n) -> coefficients (b, p)
        a = np.einsum("bn,nij->bij", weights, xtx)
        y = np.einsum("bn,ni->bi", weights, xty)
        ok = np.linalg.cond(a) < 1e12
        beta = np.full((weights.shape[0], p), np.nan)
        if ok.any():
            beta[ok] = np.linalg.solve(a[ok], y[ok][..., None])[..., 0]
        return beta * unscale

    full = solve(np.ones((1, n)))[0]
    if not np.all(np.isfinite(full)):
        raise IdentificationError("the sliding speeds do not determine the coefficients (singular design)")
    rng = np.random.default_rng(seed)
    counts = rng.multinomial(n, np.full(n, 1.0 / n), size=int(n_resamples)).astype(float)
    boot = solve(counts)
    boot = boot[np.all(np.isfinite(boot), axis=1)]
    if boot.shape[0] < 10:
        raise IdentificationError("too few bootstrap resamples determine the fit (speeds too alike?)")

    # residuals and R^2 of the pooled fit
    v_all = np.concatenate([v for v, _ in pairs])
    mu_all = np.concatenate([mu for _, mu in pairs])
    resid = mu_all - np.polynomial.polynomial.polyval(v_all, full)
    rss = float(resid @ resid)
    tss = float(np.sum((mu_all - mu_all.mean()) ** 2))
    r2 = 1.0 - rss / tss if tss > 0 else float("nan")
    residual_std = math.sqrt(rss / (v_all.size - p))

    q = t_ppf(n - 1, 0.975) * math.sqrt(n / (n - 1))
    sd = boot.std(axis=0, ddof=1)
    names = [f"c{k}" for k in range(p)]
    names[0], names[1] = "mu0", "slope"
    ci = {nm: (float(full[k] - q * sd[k]), float(full[k] + q * sd[k])) for k, nm in enumerate(names)}
    pct = {nm: tuple(float(x) for x in np.percentile(boot[:, k], [2.5, 97.5])) for k, nm in enumerate(names)}
    se = {nm: float(math.sqrt(n / (n - 1)) * sd[k]) for k, nm in enumerate(names)}

    powers = np.arange(1, p)

    def slope_at(c):  # c (..., p)
        return np.sum(c[..., 1:] * powers * local_speed ** (powers - 1), axis=-1)

    local = float(slope_at(full))
    local_sd = float(np.std(slope_at(boot), ddof=1))
    local_ci = (local - q * local_sd, local + q * local_sd)
    return ConditionUncertainty(
        model=model, coefficients=tuple(float(c) for c in full), mu0=float(full[0]), slope=float(full[1]),
        mu0_ci95=ci["mu0"], slope_ci95=ci["slope"], percentile_ci95=pct, standard_errors=se, r2=r2,
        residual_std=residual_std, n_engagements=n, n_points=int(v_all.size), n_resamples=int(boot.shape[0]),
        seed=seed, local_speed=float(local_speed), local_slope=local, local_slope_ci95=local_ci,
        cjme_critical=bool(full[1] < gradient_limit), cjme_certain=bool(ci["slope"][1] < gradient_limit),
        local_slope_negative=bool(local < 0), local_slope_critical=bool(local < gradient_limit))
