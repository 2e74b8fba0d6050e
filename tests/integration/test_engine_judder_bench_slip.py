"""The judder bench in pure slip is a linear oscillator with effective damping.

Bench (thesis §5.2): motor at 500 rpm (speed source) -> clutch (i = 2, F_n = 1800 N,
r_m = 0.0845 m) -> disc J = 0.035 kg*m^2 on a torsion bar K = 100 N*m/rad to ground with
machine damping C. While the clutch slips backwards (disc slower than motor) its torque
on the disc is +i F r_m mu(v) with v = r_m (w_motor - w_disc), so for a linear law
mu = mu0 + mu' v

    J phi'' + (C + i F r_m^2 mu') phi' + K phi = i F r_m (mu0 + mu' r_m w_motor)  (= T0)

exactly (docs/thesis.md, the judder bench, the sliding-speed reading of Eq. 4.2). Independent references:
* the closed-form solution of that ODE (equilibrium T0/K plus a damped oscillation with
  delta = C_eff/(2J), C_eff = C + i F r_m^2 mu');
* the thesis' classification of Figs. 49/50: mu = 0.50 - 0.003 v diverges at
  C = 0.066 N*m*s/rad and converges at 0.231 N*m*s/rad;
* the R factor (Eq. 5.8) from the log decrements with the clutch coupled and decoupled
  (Eq. 5.7): for a linear law R = -(C_coupled - C_decoupled) = -i F r_m^2 mu'.
The clutch load is held for 1.5 s and then ramped off in 0.1 s so that the bar rings down
freely, as on the real bench.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from judderlab.drivetrain import GROUND, Clutch, Inertia, Network, SpeedSource, SpringDamper, Table, simulate
from judderlab.friction import LinearFriction

J, K = 0.035, 100.0  # [kg*m^2], [N*m/rad]
RM, F, I = 0.0845, 1800.0, 2  # [m], [N], [-]
W_MOTOR = 500 * 2 * math.pi / 60  # [rad/s]
T_OPEN = 1.5  # [s] the load starts to come off
T_END = 3.0  # [s]
A0 = 0.1  # [rad] initial offset from the slip equilibrium (keeps |w| << w_motor: no stick)

LAWS = {  # name: (mu0, mu') - the thesis' bench example and the dyno example of §2/5.3
    "falling": (0.50, -0.003),
    "rising": (0.418, 0.013),
}


def _bench(C, mu0, grad):
    T0 = I * F * RM * (mu0 + grad * RM * W_MOTOR)
    return Network((SpeedSource("motor", "motor", W_MOTOR),
                    Clutch("clutch", "motor", "disc", Table((0.0, T_OPEN, T_OPEN + 0.1), (F, F, 0.0)),
                           LinearFriction(mu0, grad), RM, surfaces=I),
                    Inertia("disc", J, phi0=T0 / K + A0),
                    SpringDamper("bar", GROUND, "disc", stiffness=K, damping=C))), T0


def _peaks(t, phi, w, t0, t1, offset=0.0):
    spline = CubicHermiteSpline(t, phi - offset, w)
    roots = spline.derivative().roots(extrapolate=False)
    roots = roots[(roots > t0) & (roots < t1)]
    tp = roots[spline.derivative(2)(roots) < 0]
    return tp, spline(tp)


def _c_maq(tp, php):
    """Eq. (5.7) averaged by a fit: C_maq = 2 J f_d ln(phi(t)/phi(t + T_d))."""
    decay = -np.polyfit(tp, np.log(php), 1)[0]  # = ln ratio / T_d
    return 2 * J * decay


_CACHE: dict = {}


def _run(C, law, solver):
    key = (C, law, solver)
    if key not in _CACHE:
        net, T0 = _bench(C, *LAWS[law])
        _CACHE[key] = (simulate(net, t_end=T_END, output_interval=1e-3, solver=solver), T0)
    return _CACHE[key]


@pytest.mark.parametrize("solver", ["reference", "batch"])
@pytest.mark.parametrize("law", list(LAWS))
@pytest.mark.parametrize("C", [0.066, 0.231])
def test_slip_phase_matches_the_linear_oscillator(C, law, solver):
    res, T0 = _run(C, law, solver)
    assert res.status == "ok", res.message
    assert [(e.kind, e.mode) for e in res.events] == [("close", -1), ("open", 2)]
    mu0, grad = LAWS[law]
    c_eff = C + I * F * RM**2 * grad
    delta = c_eff / (2 * J)
    wd = math.sqrt(K / J - delta**2)
    t = res.t[res.t <= T_OPEN]
    x = np.exp(-delta * t) * A0 * (np.cos(wd * t) + delta / wd * np.sin(wd * t))
    w = -np.exp(-delta * t) * A0 * (wd + delta**2 / wd) * np.sin(wd * t)
    n = t.size
    # tolerances as for the free vibration (test_engine_free_vibration.py): reference at
    # rtol 1e-10 -> 1e-8 of the amplitude; RK4 at omega dt = 0.053 -> 3x its phase drift
    # (omega dt)^4/120 per radian over omega T_OPEN radians (the amplitude grows by at most
    # exp(0.16 * 1.5) here, covered by the 3x).
    omega = math.sqrt(K / J)
    if solver == "reference":
        atol = 1e-8 * A0
    else:
        atol = 3 * A0 * omega * T_OPEN * (omega * res.metadata["dt"]) ** 4 / 120
    np.testing.assert_allclose(res["disc.phi"][:n], T0 / K + x, rtol=0, atol=atol)
    np.testing.assert_allclose(res["disc.w"][:n], w, rtol=0, atol=omega * atol)
    # the clutch torque is the friction law at the simulated sliding speed
    v = RM * (W_MOTOR - res["disc.w"][:n])
    np.testing.assert_allclose(res["clutch.v"][:n], v, rtol=1e-12)
    np.testing.assert_allclose(res["clutch.tau"][:n], I * F * RM * (mu0 + grad * v), rtol=1e-12)


@pytest.mark.parametrize("solver", ["reference", "batch"])
def test_figs_49_50_and_the_r_factor(solver):
    """mu = 0.50 - 0.003 v: C = 0.066 diverges, C = 0.231 converges; R = -i F r_m^2 mu'."""
    mu0, grad = LAWS["falling"]
    R_expected = -I * F * RM**2 * grad  # 0.0771 N*m*s/rad
    for C, grows in ((0.066, True), (0.231, False)):
        res, T0 = _run(C, "falling", solver)
        coupled = _c_maq(*_peaks(res.t, res["disc.phi"], res["disc.w"], 0.01, T_OPEN, offset=T0 / K))
        free = _c_maq(*_peaks(res.t, res["disc.phi"], res["disc.w"], T_OPEN + 0.2, T_END - 0.01))
        assert (coupled < 0) == grows  # negative measured damping = growing oscillation
        # Eq. (5.7) on the simulated peaks against its closed-form value: 1e-5 of C, as in
        # the free-vibration test (the fitted decay rates err by < 1e-6 relative for the
        # reference and < 7e-7 for RK4 at omega dt = 0.053); R is a difference of two such
        # estimates, hence 2e-5 of C.
        assert free == pytest.approx(C, rel=1e-5)
        assert coupled == pytest.approx(C - R_expected, abs=1e-5 * C)
        R = -(coupled - free)  # Eq. (5.8)
        assert R == pytest.approx(R_expected, abs=2e-5 * C)
