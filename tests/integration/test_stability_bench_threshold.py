"""The bench's linear critical gradient against the time-domain threshold.

The linear analysis gives mu'_crit = -C_maq / (i F_n r_m^2); independently, batched
simulations of the bench engagement (protocol ramp, then slip) over gradients
around it measure the growth of the bar's oscillation (d ln A / dt over whole periods
of the slip window). The issue asks the time-domain threshold to bracket mu'_crit within
5 %: members at 0.95 and 1.05 mu'_crit must decay and grow respectively, and the zero
crossing of the measured growth (linear interpolation between members) must lie within
5 % of mu'_crit. Observed: within 0.2 % (the RK4 kernel at 1 ms adds a numerical
damping of order (omega dt)^3 omega, far below what 5 % of C_maq represents).
"""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.analysis import critical_slope
from judderlab.analysis.timedomain import simulate_growth
from judderlab.bench.preset import (
    BenchParameters,
    bench_network,
    clutch_damping_factor,
    natural_frequency,
)
from judderlab.friction.laws import LinearFriction


def _crossing(s, g):
    k = np.flatnonzero(np.diff(np.sign(g)) != 0)
    assert k.size == 1, f"expected one sign change of the growth rate, got {g}"
    k = int(k[0])
    return s[k] - g[k] * (s[k + 1] - s[k]) / (g[k + 1] - g[k])


@pytest.mark.parametrize("C_maq", [0.033, 0.066, 0.231])
def test_time_domain_threshold_brackets_linear_critical_gradient(C_maq):
    p = BenchParameters(machine_damping=C_maq)
    net = bench_network(LinearFriction(0.5, -0.003), p)
    crit = critical_slope(net).critical_slope
    assert crit == pytest.approx(-C_maq / clutch_damping_factor(p), rel=0.01)  # the 1 %
    factors = np.array([0.8, 0.9, 0.95, 1.05, 1.1, 1.2])  # |mu'| / |mu'_crit|, decaying first
    s = crit * factors
    est = simulate_growth(net, {"clutch.friction.gradient": s}, column="disc.phi",
                          period=1.0 / natural_frequency(p), window=(0.4, 2.3))
    assert est.status == ["ok"] * s.size  # pure slip: the linear regime the comparison needs
    g = est.growth
    assert np.all(g[factors < 1] < 0) and np.all(g[factors > 1] > 0), g
    assert _crossing(s, g) == pytest.approx(crit, rel=0.05)
    # the growth itself follows Re(lambda) = -(C_maq + i F_n r_m^2 mu') / (2 J) to 2 % of
    # its range (segment RMS of a slowly modulated sine; the ramp's transient is over)
    lam = -(C_maq + clutch_damping_factor(p) * s) / (2 * p.inertia)
    np.testing.assert_allclose(g, lam, atol=0.02 * np.max(np.abs(lam)))
