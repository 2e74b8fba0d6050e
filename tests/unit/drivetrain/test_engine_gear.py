"""Ideal gear (phi_a = ratio * phi_b) against the reflected-inertia closed forms.

With phi_a = r phi_b the two inertias move as one body. Its kinetic energy is
1/2 J_a w_a^2 + 1/2 J_b w_b^2 = 1/2 (J_a + J_b / r^2) w_a^2 and a torque T on node a
does work T w_a, so (Lagrange, generalised coordinate phi_a)

    (J_a + J_b / r^2) dw_a/dt = T_a + T_b / r        (torque T_b on node b: virtual work T_b dphi_b)

and equivalently (J_b + r^2 J_a) dw_b/dt = r T_a + T_b. A spring K from node b to ground
gives the natural frequency sqrt(K / (J_b + r^2 J_a)). These are the independent
references; the engine merges geared nodes into one cluster (network.py), so the tests
check the merge factors and the reflected inertia, for positive and negative ratios.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.drivetrain import (
    Clutch,
    Gear,
    Inertia,
    Network,
    SpeedSource,
    SpringDamper,
    TorqueSource,
    simulate,
)
from judderlab.friction import LinearFriction

SOLVERS = ["reference", "batch"]
J_A, J_B = 0.3, 1.2  # [kg*m^2]
RATIOS = [3.0, -2.5, 0.4]  # [-] reduction, reversing gear, overdrive


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("ratio", RATIOS)
@pytest.mark.parametrize("torque_on", ["a", "b"])
def test_torque_accelerates_the_reflected_inertia(ratio, torque_on, solver):
    T = 10.0  # [N*m]
    node = "Ja" if torque_on == "a" else "Jb"
    net = Network((Inertia("Ja", J_A), Inertia("Jb", J_B), Gear("gear", "Ja", "Jb", ratio),
                   TorqueSource("T", node, T)))
    res = simulate(net, t_end=1.0, output_interval=1e-2, solver=solver)
    assert res.status == "ok", res.message
    T_a, T_b = (T, 0.0) if torque_on == "a" else (0.0, T)
    alpha_a = (T_a + T_b / ratio) / (J_A + J_B / ratio**2)  # [rad/s^2]
    # constant acceleration from rest: both integrators are exact for polynomials of
    # degree <= 4 in t, so only rounding remains; 1e-10 relative is ample.
    np.testing.assert_allclose(res["Ja.w"], alpha_a * res.t, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(res["Ja.phi"], 0.5 * alpha_a * res.t**2, rtol=1e-10, atol=1e-12)
    # the kinematic constraint of the gear holds to rounding in the columns
    np.testing.assert_allclose(res["Ja.w"], ratio * res["Jb.w"], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(res["Ja.phi"], ratio * res["Jb.phi"], rtol=1e-12, atol=1e-12)
    # power balance: the source work equals the kinetic energy of both inertias
    ke = 0.5 * J_A * res["Ja.w"] ** 2 + 0.5 * J_B * res["Jb.w"] ** 2
    np.testing.assert_allclose(res["W_sources"], ke, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("ratio", RATIOS)
def test_geared_spring_oscillates_at_reflected_frequency(ratio, solver):
    K = 500.0  # [N*m/rad] spring from node b to ground
    phi_b0 = 0.05  # [rad]
    net = Network((Inertia("Ja", J_A, phi0=ratio * phi_b0), Inertia("Jb", J_B, phi0=phi_b0),
                   Gear("gear", "Ja", "Jb", ratio), SpringDamper("shaft", "ground", "Jb", stiffness=K)))
    res = simulate(net, t_end=1.0, output_interval=1e-3, solver=solver)
    assert res.status == "ok", res.message
    omega = math.sqrt(K / (J_B + ratio**2 * J_A))  # [rad/s]
    expected = phi_b0 * np.cos(omega * res.t)
    # reference: rtol 1e-10 over < 10 periods, 1e-8 of the amplitude is >= 10x its error;
    # batch: RK4 at dt = 1 ms (omega dt <= 0.03) drifts in phase by (omega dt)^4/120 per
    # radian: over omega t_end radians that is < 1e-7 of the amplitude, bound 1e-6.
    atol = phi_b0 * (1e-8 if solver == "reference" else 1e-6)
    np.testing.assert_allclose(res["Jb.phi"], expected, rtol=0, atol=atol)
    np.testing.assert_allclose(res["Ja.phi"], ratio * res["Jb.phi"], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("ratio", [3.0, -2.5])
def test_clutch_locks_the_reflected_inertia(ratio, solver):
    """Speed source -> clutch -> Ja =gear= Jb: lock-up when the reflected inertia is up to speed."""
    w_motor = 100.0  # [rad/s]
    F, rm, mu, i = 1000.0, 0.08, 0.3, 2  # [N], [m], [-], [-]
    capacity = i * F * rm * mu  # [N*m] sliding torque (constant mu)
    net = Network((SpeedSource("motor", "motor", w_motor),
                   Clutch("clutch", "motor", "Ja", F, LinearFriction(mu), rm, surfaces=i),
                   Inertia("Ja", J_A), Inertia("Jb", J_B), Gear("gear", "Ja", "Jb", ratio)))
    res = simulate(net, t_end=2.0, output_interval=1e-3, solver=solver)
    assert res.status == "ok", res.message
    t_lock = (J_A + J_B / ratio**2) * w_motor / capacity  # [s]
    sticks = res.events_of("clutch", "stick")
    assert len(sticks) == 1
    # reference: the zero of an exactly linear w_rel is located to rounding (1e-9 s);
    # batch: the kernel's contract is event times within one step dt.
    tol = 1e-9 if solver == "reference" else res.metadata["dt"] * (1 + 1e-9)
    assert sticks[0].time == pytest.approx(t_lock, abs=tol)
    after = res.t > t_lock + 2e-3
    np.testing.assert_allclose(res["Ja.w"][after], w_motor, rtol=1e-10)
    np.testing.assert_allclose(res["Jb.w"][after], w_motor / ratio, rtol=1e-10)
