"""Virtual bench, nonlinear friction laws: R follows the local slope at v_op (issue 3).

For a polynomial law the damping the clutch adds is set by the first harmonic of
mu(v_op + dv); for a quadratic that is exactly the local slope mu'(v_op) (the v^2 term
only adds a mean and a second harmonic), for higher degrees it differs by terms of the
order of c3 * dv^2 with dv ~ r_m * 9 rad/s ~ 0.8 m/s here. Tolerance: 5 % (issue 3).
"""

import pytest

from judderlab.bench import RPM, BenchCase, run_bench
from judderlab.friction import LinearFriction, PolynomialFriction, StribeckFriction, TableFriction

# the thesis's F6 at 250 °C is of this form: negative linear, positive quadratic term
QUADRATIC = PolynomialFriction((0.45, -0.02, 0.0018))
CUBIC = PolynomialFriction((0.45, -0.01, 0.001, -0.0001))


@pytest.mark.parametrize("law", [QUADRATIC, CUBIC], ids=["quadratic", "cubic"])
def test_polynomial_r_follows_the_local_slope(law):
    cases = [BenchCase("poly", "p", law, rpm * RPM) for rpm in (200.0, 500.0, 800.0)]
    result = run_bench(cases, traces=False)
    for c in result.cases:
        assert c.converged, (c.speed_rpm, c.flag)
        slope = float(law.dmu_dv(0.0845 * c.speed_rpm * RPM))
        assert c.dmu_dv == pytest.approx(slope, rel=1e-12)
        assert c.R == pytest.approx(c.R_lin, rel=0.05), (c.speed_rpm, c.R, c.R_lin)


def test_mixed_law_kinds_share_one_batch_per_family():
    """Linear laws run as polynomials next to polynomial ones; tables are padded."""
    lin = LinearFriction(0.45, -0.004)
    table_a = TableFriction((0.0, 2.0, 7.0, 10.0), (0.45, 0.44, 0.43, 0.44))  # slope -0.002 on [2, 7] m/s
    table_b = TableFriction((0.0, 2.0, 7.0), (0.45, 0.44, 0.445))              # slope +0.001 on [2, 7] m/s
    cases = [BenchCase("m", "lin", lin), BenchCase("m", "quad", QUADRATIC),
             BenchCase("m", "table_a", table_a), BenchCase("m", "table_b", table_b)]
    mixed = run_bench(cases, traces=False)
    assert mixed.metadata["batches"] == [4 * 11]  # one call with every engagement ...
    assert mixed.metadata["kernel_batches"] == 2  # ... run as one kernel batch per family (polynomial, table)
    alone = run_bench([BenchCase("m", "lin", lin)], traces=False)
    # running the linear law as a polynomial changes nothing beyond round-off
    assert mixed.cases[0].R == pytest.approx(alone.cases[0].R, abs=1e-9)
    for c in mixed.cases:
        assert c.converged
        # tables: the disc's sliding speed stays inside the segment [2, 7] m/s around v_op = 4.42 m/s,
        # where the law is exactly linear, so the linear tolerance applies
        assert abs(c.R - c.R_lin) <= max(0.05 * abs(c.R_lin), 0.002), (c.condition, c.R, c.R_lin)
    assert mixed.cases[2].R_lin == pytest.approx(-25.7049 * -0.002, rel=1e-6)


def test_stribeck_law():
    law = StribeckFriction(mu_coulomb=0.40, mu_static=0.48, stribeck_velocity=3.0, exponent=2.0)
    (c,) = run_bench([BenchCase("s", "stribeck", law)], traces=False).cases
    assert c.converged
    assert c.R_lin > 0  # falling branch at v_op = 4.4 m/s
    # a Gaussian Stribeck curve is curved on the scale of the 0.8 m/s swing: 10 %
    assert c.R == pytest.approx(c.R_lin, rel=0.10)
