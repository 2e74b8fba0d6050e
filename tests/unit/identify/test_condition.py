"""Pooled fit vs mean of per-engagement fits (the thesis's average of 10 lines)."""

import numpy as np
import pytest

from judderlab.errors import IdentificationError
from judderlab.identify import fit_condition


def _engagements(n=10, seed=0, gradient_sd=0.001):
    rng = np.random.default_rng(seed)
    out, grads = [], []
    for _ in range(n):
        g = -0.005 + rng.normal(0.0, gradient_sd)
        v = np.linspace(0.2, 13.0, 120)
        out.append((v, 0.42 + g * v + rng.normal(0.0, 0.008, v.size)))
        grads.append(g)
    return out, np.array(grads)


def test_mean_and_spread_of_engagement_fits():
    pts, grads = _engagements()
    cf = fit_condition(pts)
    assert cf.n_engagements == 10 and len(cf.per_engagement) == 10
    # per-engagement fit SE ~ 0.008 / (sqrt(120) * 3.7) = 2e-4, small against the 1e-3 scatter
    assert cf.mean["gradient"] == pytest.approx(grads.mean(), abs=3 * 2e-4 / np.sqrt(10))
    assert cf.spread["gradient"] == pytest.approx(grads.std(ddof=1), rel=0.2)
    assert cf.standard_error["gradient"] == pytest.approx(cf.spread["gradient"] / np.sqrt(10))
    # equal speeds per engagement: the pooled OLS line is the mean line
    assert cf.pooled[0]["gradient"] == pytest.approx(cf.mean["gradient"], abs=1e-12)
    assert cf.mean_params().keys() == {"mu0", "gradient"}


def test_polynomial_condition():
    pts, _ = _engagements(gradient_sd=0.0)
    cf = fit_condition(pts, model="polynomial", degree=2)
    assert len(cf.mean_params()["coefficients"]) == 3


def test_errors_name_the_engagement():
    pts, _ = _engagements(n=3)
    pts[1] = (np.array([1.0]), np.array([0.4]))
    with pytest.raises(IdentificationError, match="engagement 1"):
        fit_condition(pts)
    with pytest.raises(IdentificationError, match="unknown model"):
        fit_condition(pts, model="cubic")
    with pytest.raises(IdentificationError, match="no engagements"):
        fit_condition([])
