"""The Stribeck law's slope dmu/dv against a finite difference, at v = 0 included.

At v = 0 the law's derivative is the right-sided one (v is a sliding speed >= 0): for the
exponent delta = 1 it is -(mu_S - mu_C)/v_s (the exponential's own slope), for delta > 1
zero. A central difference cannot straddle v = 0, so the check there is a forward
difference of step h, whose error is O(h) times the curvature: h = 1e-7 m/s with
v_s = 0.01 m/s gives about 1e-5 relative, so 1e-4 is the tolerance.
"""

import numpy as np
import pytest

from judderlab.friction.laws import friction_stribeck

MU_C, MU_S, V_S = 0.4, 0.5, 0.01


@pytest.mark.parametrize(("exponent", "v"), [(d, v) for d in (1.0, 1.5, 2.0, 3.0) for v in (0.0, 0.003, 0.02)
                                              # for 1 < delta < 2 the slope at 0 is right but has an
                                              # infinite second derivative: a difference converges
                                              # only as h^(delta - 1), no test of the slope
                                              if not (v == 0.0 and 1.0 < d < 2.0)])
def test_slope_matches_forward_difference(exponent, v):
    h = 1e-7
    mu0, dmu = friction_stribeck(v, MU_C, MU_S, V_S, exponent)
    mu1, _ = friction_stribeck(v + h, MU_C, MU_S, V_S, exponent)
    scale = (MU_S - MU_C) / V_S
    assert float(dmu) == pytest.approx(float(mu1 - mu0) / h, abs=1e-4 * scale)


def test_slope_at_zero_for_exponent_one_is_the_exponentials():
    _, dmu = friction_stribeck(0.0, MU_C, MU_S, V_S, 1.0)
    assert float(dmu) == pytest.approx(-(MU_S - MU_C) / V_S, rel=1e-12)
    _, dmu2 = friction_stribeck(np.array([0.0]), MU_C, MU_S, V_S, 2.0)
    assert float(dmu2[0]) == 0.0
