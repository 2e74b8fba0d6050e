"""The thesis's bench simulations (Figs. 49-51, thesis §5.2): mu = 0.50 - 0.003 v at 500 rpm.

With i = 2 surfaces the clutch removes i F_n r_m^2 |mu'| = 0.0771 N m s/rad of damping:
at C_maq = 0.066 N m s/rad the bar diverges (Fig. 49), at 0.231 it converges (Fig. 50).
The escalation 0.033 -> 0.066 -> 0.099 therefore measures R at the third level.
The same engagements on the reference (adaptive, event-located) integrator confirm the
kernel's classification and R.
"""

import math

import numpy as np
import pytest

from judderlab.bench import (BenchCase, BenchParameters, EngagementProtocol, bench_network,
                             damping_sinusoid_fit, run_bench)
from judderlab.drivetrain import simulate
from judderlab.friction import LinearFriction

THESIS_LAW = LinearFriction(0.50, -0.003)
R_LIN = 2 * 1800 * 0.0845**2 * 0.003  # 0.0771147 N m s/rad


def _case():
    return BenchCase("thesis", "mu=0.50-0.003v", THESIS_LAW)


def test_fig49_diverges_at_0066():
    (case,) = run_bench([_case()], damping=0.066, traces=False).cases
    assert case.diverged and not case.converged
    assert not case.stuck  # the envelope grows (by ~35 % over the window) but the disc never catches the motor
    assert case.C_coupled == pytest.approx(0.066 - R_LIN, abs=1e-5)  # -0.0111 N m s/rad
    assert "grows" in case.history[-1].reason
    # R from the growth rate, flagged
    assert case.R == pytest.approx(R_LIN, abs=1e-4)
    assert "diverged at the fixed damping" in case.flag


def test_fig50_converges_at_0231():
    (case,) = run_bench([_case()], damping=0.231, traces=False).cases
    assert case.converged and not case.diverged
    assert case.C_coupled == pytest.approx(0.231 - R_LIN, abs=1e-5)
    assert case.R == pytest.approx(R_LIN, abs=1e-4)
    assert case.flag == ""


def test_escalation_measures_at_the_third_level():
    (case,) = run_bench([_case()]).cases
    assert case.escalations == 2 and case.level == 3
    assert case.damping == pytest.approx(0.099, abs=1e-12)
    assert [h.diverged for h in case.history] == [True, True, False]
    assert case.R == pytest.approx(R_LIN, abs=1e-4)
    assert case.verdict == "low judder sensitivity" and case.marginal
    assert case.margin == pytest.approx(0.10 - R_LIN, abs=1e-4)


def test_fig51_trace_coupled_then_free():
    result = run_bench([_case()], damping=0.231)
    tr = result.traces[0]
    w = tr.windows
    slip = (tr.t > w.coupled[0]) & (tr.t < w.coupled[1])
    free = tr.t > w.free[0]
    assert np.all(tr.mode[slip] == -1)  # slipping backwards: w_disc - w_motor < 0
    assert np.all(tr.mode[free] == 2)   # free
    # while slipping the bar oscillates about theta_eq = i F r_m mu(v_op) / K
    mu_op = THESIS_LAW.mu(0.0845 * 500 * 2 * math.pi / 60)
    theta_eq = 2 * 1800 * 0.0845 * mu_op / 100
    assert np.mean(tr.angle[(tr.t > 2.0) & (tr.t < 2.3)]) == pytest.approx(theta_eq, rel=1e-3)
    # free: about zero, starting from about theta_eq
    assert abs(np.mean(tr.angle[tr.t > 4.0])) < 1e-3
    released = tr.t >= w.open_start
    assert np.max(np.abs(tr.angle[released])) == pytest.approx(theta_eq, rel=0.01)  # + the small slip ring


@pytest.mark.parametrize("damping, diverges", [(0.066, True), (0.231, False)])
def test_reference_integrator_agrees(damping, diverges):
    """Independent check on the adaptive DOP853 integrator (rtol = atol = 1e-10)."""
    params = BenchParameters(machine_damping=damping)
    protocol = EngagementProtocol()
    res = simulate(bench_network(THESIS_LAW, params), t_end=protocol.duration, output_interval=1e-3)
    assert res.status == "ok"
    assert not res.events_of("clutch", "stick")
    w = protocol.windows()
    coupled = damping_sinusoid_fit(res.t, res["disc.phi"], params.inertia, window=w.coupled)
    free = damping_sinusoid_fit(res.t, res["disc.phi"], params.inertia, window=w.free)
    assert (coupled.damping < 0) == diverges
    (kernel,) = run_bench([_case()], damping=damping, traces=False).cases
    # both integrators resolve the linear slip dynamics to far better than 1e-5 N m s/rad
    assert coupled.damping == pytest.approx(kernel.C_coupled, abs=1e-5)
    assert free.damping == pytest.approx(kernel.C_free, abs=1e-5)
    assert -(coupled.damping - free.damping) == pytest.approx(R_LIN, abs=1e-5)
