"""Pooled identification per condition (thesis §5.3).

The thesis averages the least-squares lines of 10 engagements per condition. Both
readings are given: the *pooled* fit of all points together, and the *mean of the
per-engagement fits* with their spread (standard deviation over engagements) and the
standard error of that mean (spread / sqrt(n_engagements)), which, unlike the pooled
fit's standard errors, accounts for engagement-to-engagement scatter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from judderlab.errors import IdentificationError
from judderlab.identify.fit import fit_linear_lstsq, fit_polynomial_lstsq

__all__ = ["ConditionFit", "fit_condition"]


@dataclass(frozen=True)
class ConditionFit:
    """Fits of one condition.

    Attributes
    ----------
    model : str  ``"linear"`` or ``"polynomial"``.
    pooled : tuple  (params, report) of the fit of all points.
    per_engagement : tuple of (params, report)  one per engagement.
    mean : dict  parameter name -> mean over engagements.
    spread : dict  parameter name -> standard deviation over engagements (ddof = 1; nan
        for one engagement).
    standard_error : dict  parameter name -> spread / sqrt(n_engagements).
    n_engagements : int
    """

    model: str
    pooled: tuple
    per_engagement: tuple
    mean: dict
    spread: dict
    standard_error: dict
    n_engagements: int

    def mean_params(self) -> dict:
        """Keyword arguments of the law from the mean of the per-engagement fits."""
        if self.model == "linear":
            return {"mu0": self.mean["mu0"], "gradient": self.mean["gradient"]}
        names = sorted(self.mean, key=lambda k: int(k[1:]))
        return {"coefficients": tuple(self.mean[k] for k in names)}


def _flat(params):
    if "coefficients" in params:
        return {f"c{k}": c for k, c in enumerate(params["coefficients"])}
    return dict(params)


def fit_condition(points, *, model: str = "linear", degree: int = 2) -> ConditionFit:
    """Pooled and mean-of-engagements fits of one condition.

    Parameters
    ----------
    points : sequence of MuPoints (or of (v, mu) pairs)
        one entry per engagement; v [m/s], mu [-].
    model : "linear" or "polynomial"
    degree : int
        polynomial degree when ``model == "polynomial"``.

    Returns
    -------
    ConditionFit
    """
    if model == "linear":
        fit = fit_linear_lstsq
    elif model == "polynomial":
        def fit(v, mu):
            return fit_polynomial_lstsq(v, mu, degree)
    else:
        raise IdentificationError(f"unknown model {model!r}; expected 'linear' or 'polynomial'")
    pairs = [(np.asarray(p.v), np.asarray(p.mu)) if hasattr(p, "v") else (np.asarray(p[0]), np.asarray(p[1]))
             for p in points]
    if not pairs:
        raise IdentificationError("no engagements to fit")
    per = []
    for k, (v, mu) in enumerate(pairs):
        try:
            per.append(fit(v, mu))
        except IdentificationError as exc:
            raise IdentificationError(f"engagement {k}: {exc}") from None
    pooled = fit(np.concatenate([v for v, _ in pairs]), np.concatenate([mu for _, mu in pairs]))
    flat = [_flat(p) for p, _ in per]
    names = list(flat[0])
    n = len(per)
    mean = {k: float(np.mean([f[k] for f in flat])) for k in names}
    spread = {k: float(np.std([f[k] for f in flat], ddof=1)) if n > 1 else float("nan") for k in names}
    sem = {k: spread[k] / np.sqrt(n) for k in names}
    return ConditionFit(model, pooled, tuple(per), mean, spread, sem, n)
