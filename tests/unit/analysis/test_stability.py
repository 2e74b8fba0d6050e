"""critical_slope on the judder bench against mu'_crit = -C_maq / (i F_n r_m^2).

The bench's only mode has the damping C_maq + i F_n r_m^2 mu' (docs/thesis.md, the judder bench), so
the closed form is exact for the linear model; the issue asks for 1 %, and we assert
1e-6 relative (Brent's method runs to xtol 1e-14 s/m) so that a factor error such as a
missing surface count i (a factor 2) or r_m instead of r_m^2 (a factor 12) fails loudly.
"""

from __future__ import annotations

import math

import pytest

from judderlab.analysis import critical_slope
from judderlab.bench.preset import BenchParameters, bench_network, clutch_damping_factor
from judderlab.drivetrain import (
    Clutch,
    Constant,
    Damper,
    Inertia,
    Network,
    SpeedSource,
    SpringDamper,
)
from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction, StribeckFriction


@pytest.mark.parametrize("C_maq, force, speed_rpm", [
    (0.033, 1800.0, 500.0), (0.066, 1800.0, 500.0), (0.231, 1800.0, 500.0),
    (0.1, 900.0, 200.0), (0.363, 2500.0, 800.0),
])
def test_bench_critical_slope_and_margin_closed_form(C_maq, force, speed_rpm):
    p = BenchParameters(machine_damping=C_maq, normal_force=force, motor_speed=speed_rpm * math.pi / 30)
    law = LinearFriction(0.5, -0.003)
    res = critical_slope(bench_network(law, p))  # the protocol's clamp-load ramp: analysed at full load
    factor = clutch_damping_factor(p)
    assert res.damping_factor == pytest.approx(factor, rel=1e-12)
    assert res.critical_slope == pytest.approx(-C_maq / factor, rel=1e-6)
    assert res.margin == pytest.approx(C_maq + factor * law.gradient, rel=1e-6)
    assert res.stable == (res.margin > 0)
    # the crossing mode is the bar mode, sqrt(K/J) / 2 pi = 8.5 Hz
    assert res.critical_mode.frequency_hz == pytest.approx(math.sqrt(p.stiffness / p.inertia) / (2 * math.pi),
                                                           rel=1e-9)


def test_thesis_figures_49_50_verdicts():
    law = LinearFriction(0.5, -0.003)
    diverges = critical_slope(bench_network(law, BenchParameters(machine_damping=0.066)))
    converges = critical_slope(bench_network(law, BenchParameters(machine_damping=0.231)))
    assert diverges.margin < 0 < converges.margin  # Fig. 49 diverges, Fig. 50 converges


def test_nonlinear_law_margin_uses_local_slope():
    law = StribeckFriction(0.4, 0.55, 3.0, exponent=1.0)
    p = BenchParameters(machine_damping=0.05)
    res = critical_slope(bench_network(law, p, normal_force=1800.0))
    v_op = p.mean_radius * p.motor_speed
    assert res.sliding_speed == pytest.approx(v_op)
    assert res.operating_slope == pytest.approx(float(law.dmu_dv(v_op)), rel=1e-12)
    assert res.margin == pytest.approx(0.05 + clutch_damping_factor(p) * res.operating_slope, rel=1e-6)


def test_no_slipping_clutch_is_an_error():
    net = bench_network(LinearFriction(0.5, -0.003), normal_force=1800.0)
    with pytest.raises(ModelError, match="exactly one slipping clutch"):
        critical_slope(net, clutch_states={"clutch": "open"})


def test_instability_from_another_clutch_reports_no_critical_slope():
    # a second slipping clutch with a steep negative gradient drives an oscillator the
    # first clutch does not touch: no gradient of the first restabilises the network
    net = Network((SpeedSource("motor", "motor", Constant(50.0)), Inertia("disc", 0.04),
                   SpringDamper("bar", "disc", "ground", stiffness=120.0), Damper("brake", "disc", 0.05),
                   Clutch("clutch", "motor", "disc", 1000.0, LinearFriction(0.4, 0.01), 0.1),
                   Inertia("other", 0.1), SpringDamper("s", "other", "ground", stiffness=10.0),
                   Clutch("other_clutch", "motor", "other", 1000.0, LinearFriction(0.4, -0.005), 0.1)))
    res = critical_slope(net, clutch="clutch")
    assert res.critical_slope is None and res.margin is None
    assert "does not come from this clutch" in res.message
    assert res.growth_rate > 0
    with pytest.raises(ModelError, match="exactly one slipping clutch"):
        critical_slope(net)
