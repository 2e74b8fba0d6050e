"""Free vibration of an inertia on a spring-damper against its closed-form solution.

Model: the judder-bench disc on its torsion bar, decoupled (thesis §5.2, Eqs. 5.1-5.7):
J phi'' + C phi' + K phi = 0 with J = 0.035 kg*m^2, K = 100 N*m/rad and the machine
damping C over the range the bench uses (0.033 ... 0.3 N*m*s/rad).

Independent reference (textbook closed form, not the engine):
    delta   = C / (2 J)                      decay rate [1/s]
    omega_d = sqrt(K/J - delta^2)            damped angular frequency [rad/s]
    phi(t)  = exp(-delta t) (phi0 cos(omega_d t) + (w0 + delta phi0)/omega_d sin(omega_d t))
Successive maxima of phi(t) are exactly one period T_d = 2 pi/omega_d apart and their
ratio is exactly exp(delta T_d), so the log decrement of the peaks measures delta and the
thesis' estimator C_maq = 2 J f_d ln(phi(t)/phi(t + T_d)) (Eq. 5.7) returns C.

Peaks are located from the simulated columns only: a cubic Hermite spline through
(t, phi, w) - the engine's own angle and speed samples - whose derivative roots are the
turning points.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from judderlab.drivetrain import Inertia, Network, SpringDamper, simulate

J = 0.035  # [kg*m^2] disc + bar, thesis §5.2
K = 100.0  # [N*m/rad] bar stiffness, thesis §5.2
PHI0 = 0.1  # [rad] initial twist
W0 = 2.0  # [rad/s] initial speed (makes the phase non-trivial)
T_END = 2.0  # [s] ~17 periods of 0.118 s
OUTPUT = 1e-3  # [s] output interval (the kernel's default step is the same 1 ms)
DAMPINGS = [0.033, 0.066, 0.231, 0.3]  # [N*m*s/rad] first, second, 7th and ~9th bench step

OMEGA_N = math.sqrt(K / J)  # [rad/s]


def _network(C):
    return Network((Inertia("disc", J, phi0=PHI0, w0=W0),
                    SpringDamper("bar", "ground", "disc", stiffness=K, damping=C)))


def _analytic(t, C):
    delta = C / (2 * J)
    wd = math.sqrt(K / J - delta**2)
    b = (W0 + delta * PHI0) / wd
    e = np.exp(-delta * t)
    phi = e * (PHI0 * np.cos(wd * t) + b * np.sin(wd * t))
    w = e * ((b * wd - delta * PHI0) * np.cos(wd * t) - (PHI0 * wd + delta * b) * np.sin(wd * t))
    return phi, w


def _peaks(t, phi, w):
    """Times and values of the maxima of phi, from a Hermite spline through (t, phi, w)."""
    spline = CubicHermiteSpline(t, phi, w)
    roots = spline.derivative().roots(extrapolate=False)
    roots = roots[(roots > t[1]) & (roots < t[-2])]
    curvature = spline.derivative(2)(roots)
    tp = roots[curvature < 0]
    return tp, spline(tp)


# Tolerances per solver, derived from the integrator's accuracy:
# * reference: DOP853 at rtol = atol = 1e-10; the Hermite spline at h = 1 ms adds a
#   relative error of about (omega h)^4/384 ~ 2e-8 to peak values and a smaller one to peak
#   times; a linear fit over ~17 peaks averages these. 1e-6 (frequency) and 1e-5 (decay
#   rate) relative are >= 50x the expected error but would catch any modelling slip (a
#   wrong factor 2 in C/2J, a sign, a missing term).
# * batch: classical RK4 at dt = 1 ms, omega_n dt = 0.053. Its amplification factor
#   R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 gives ln R(z) = z - z^5/120 - z^6/144 + ...,
#   so the relative frequency error is (omega dt)^4/120 ~ 7e-8 and the decay-rate error
#   is below (5/120)(omega dt)^4 + (omega dt)^6/(144 delta dt) ~ 7e-7 for the smallest C.
#   1e-5 / 1e-4 keep a >10x margin over those plus the spline error above.
PEAK_RTOL = {"reference": {"omega": 1e-6, "delta": 1e-5}, "batch": {"omega": 1e-5, "delta": 1e-4}}


@pytest.mark.parametrize("solver", ["reference", "batch"])
@pytest.mark.parametrize("C", DAMPINGS)
def test_frequency_and_log_decrement_match_closed_form(C, solver):
    res = simulate(_network(C), t_end=T_END, output_interval=OUTPUT, solver=solver)
    assert res.status == "ok", res.message
    tp, php = _peaks(res.t, res["disc.phi"], res["disc.w"])
    assert len(tp) >= 10  # enough periods for the fits below

    delta = C / (2 * J)
    omega_d = math.sqrt(K / J - delta**2)
    # period: slope of peak time against peak index; decay: slope of ln(peak) against time
    period = np.polyfit(np.arange(len(tp)), tp, 1)[0]
    decay = -np.polyfit(tp, np.log(php), 1)[0]
    assert 2 * math.pi / period == pytest.approx(omega_d, rel=PEAK_RTOL[solver]["omega"])
    assert decay == pytest.approx(delta, rel=PEAK_RTOL[solver]["delta"])

    # the thesis' machine-damping estimator, Eq. (5.7), on each pair of successive peaks
    c_maq = 2 * J * (1 / np.diff(tp)) * np.log(php[:-1] / php[1:])
    # each pair carries the full per-peak error (no averaging): 10x the fitted tolerance
    np.testing.assert_allclose(c_maq, C, rtol=10 * PEAK_RTOL[solver]["delta"])


@pytest.mark.parametrize("solver", ["reference", "batch"])
@pytest.mark.parametrize("C", DAMPINGS)
def test_trajectory_matches_closed_form(C, solver):
    res = simulate(_network(C), t_end=T_END, output_interval=OUTPUT, solver=solver)
    assert res.status == "ok", res.message
    phi, w = _analytic(res.t, C)
    amplitude = math.hypot(PHI0, W0 / OMEGA_N)  # [rad] initial amplitude
    if solver == "reference":
        # rtol = atol = 1e-10 per step, error growth over ~17 periods: 1e-8 of the amplitude
        # is >= 10x the observed error (~1e-9 relative).
        atol = 1e-8 * amplitude
    else:
        # RK4 phase drift (omega dt)^4/120 per radian of phase, accumulated over
        # omega_n t_end ~ 107 rad, times the amplitude; 3x that as the bound.
        dt = res.metadata["dt"]
        atol = 3 * amplitude * OMEGA_N * T_END * (OMEGA_N * dt) ** 4 / 120
    np.testing.assert_allclose(res["disc.phi"], phi, rtol=0, atol=atol)
    # speeds are omega_n times larger for the same relative error
    np.testing.assert_allclose(res["disc.w"], w, rtol=0, atol=OMEGA_N * atol)
    # the spring torque column is -K phi - C w by definition (to rounding)
    np.testing.assert_allclose(res["bar.tau"], -K * res["disc.phi"] - C * res["disc.w"],
                               rtol=1e-12, atol=1e-12 * K * amplitude)
    # energy: the damper column integrates C w^2, so KE + PE + E_damper is conserved;
    # relative 1e-7 (reference: rtol 1e-10) and 1e-5 (RK4 at omega dt = 0.053).
    e = 0.5 * J * res["disc.w"] ** 2 + 0.5 * K * res["disc.phi"] ** 2 + res["E_damper"]
    np.testing.assert_allclose(e, e[0], rtol=1e-7 if solver == "reference" else 1e-5)
