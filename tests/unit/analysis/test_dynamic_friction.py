"""Dahl and LuGre laws (judderlab.friction.dynamic) against independent references.

* Dahl, alpha = 1, constant v > 0 from F = 0: the closed form F = F_C (1 - exp(-sigma x / F_C)).
* LuGre at constant velocity: F -> g(v) sgn v + sigma2 v (the Stribeck curve), and with
  ever faster bristle dynamics (sigma0 up) the dynamic force under a varying velocity
  approaches that static curve, the deviation falling like 1/sigma0.
* The Canudas de Wit et al. (1995) benchmark (1 kg, k = 2 N/m, pulled at 0.1 m/s)
  sticks and slips periodically, and its period agrees with the drivetrain engine's
  exact stick/slip switching on the same mass with the static Stribeck law and stiction.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from judderlab.drivetrain import (
    Brake,
    Constant,
    Inertia,
    Network,
    SpeedSource,
    SpringDamper,
    simulate,
)
from judderlab.errors import ModelError
from judderlab.friction.dynamic import (
    CANUDAS_1995,
    DahlFriction,
    LuGreFriction,
    dahl_force_rate,
    lugre_force,
    lugre_steady_state,
    simulate_mass_spring,
)
from judderlab.friction.laws import StribeckFriction

P = CANUDAS_1995["law"]


def test_dahl_constant_velocity_matches_closed_form():
    sigma, fc, v = 2000.0, 3.0, 0.02
    sol = solve_ivp(lambda t, y: [dahl_force_rate(y[0], v, sigma, fc)], (0, 0.5), [0.0],
                    rtol=1e-10, atol=1e-12, dense_output=True)
    t = np.linspace(0, 0.5, 50)
    np.testing.assert_allclose(sol.sol(t)[0], fc * (1 - np.exp(-sigma * v * t / fc)), rtol=1e-7, atol=1e-10)
    assert DahlFriction(sigma, fc).steady_state(-v) == -fc


def test_lugre_steady_state_at_constant_velocity_is_the_stribeck_curve():
    law = LuGreFriction(**P)
    for v in (-0.05, 0.0005, 0.002, 0.3):
        sol = solve_ivp(lambda t, z, v=v: law.state_rate(z, v), (0, 2.0), [0.0], method="Radau", rtol=1e-10, atol=1e-14)
        f = law.force(sol.y[:, -1], v)
        assert f == pytest.approx(float(lugre_steady_state(v, P["sigma2"], P["coulomb"], P["static"],
                                                           P["stribeck_velocity"])), rel=1e-7)
    # the static law it reduces to: the Stribeck law of the engine, same numbers
    stribeck = StribeckFriction(P["coulomb"], P["static"], P["stribeck_velocity"], 2.0, P["sigma2"])
    v = np.linspace(0, 0.01, 11)
    np.testing.assert_allclose(law.mu(v)[1:], stribeck.mu(v)[1:], rtol=1e-12)
    np.testing.assert_allclose(law.dmu_dv(v[1:]), stribeck.dmu_dv(v[1:]), rtol=1e-9)


def test_lugre_with_vanishing_bristle_dynamics_reduces_to_its_static_curve():
    def deviation(sigma0):
        pars = {**P, "sigma0": sigma0, "sigma1": math.sqrt(sigma0)}

        def velocity(t):  # through the Stribeck region (v_s = 1 mm/s), never zero
            return 0.002 + 0.0015 * math.sin(3 * t)

        law = LuGreFriction(**pars)
        sol = solve_ivp(lambda t, z: law.state_rate(z, velocity(t)), (0, 4.0), [0.0], method="Radau",
                        rtol=1e-11, atol=1e-16, dense_output=True)
        t = np.linspace(1.0, 4.0, 400)  # after the bristles' initial loading
        v = np.array([velocity(x) for x in t])
        f = lugre_force(sol.sol(t)[0], v, sigma0, pars["sigma1"], P["sigma2"], P["coulomb"], P["static"],
                        P["stribeck_velocity"])
        f_static = lugre_steady_state(v, P["sigma2"], P["coulomb"], P["static"], P["stribeck_velocity"])
        return float(np.max(np.abs(f - f_static)))

    d = [deviation(s) for s in (1e3, 1e4, 1e5, 1e6)]
    assert d[0] > d[1] > d[2] > d[3]
    # once the bristle time constant g / (sigma0 |v|) is short against the 2 s period of
    # v(t), the deviation has two parts: sigma0 (z - z_ss) ~ 1/sigma0 and sigma1 dz/dt ~
    # sigma1/sigma0 = 1/sqrt(sigma0) (the paper's sigma1 = sqrt(sigma0)), so each decade
    # of stiffness brings the force at least sqrt(10) closer to the static curve
    assert d[1] / d[2] > math.sqrt(10) and d[2] / d[3] > math.sqrt(10)
    assert d[3] < 2e-3 * P["static"]


def test_canudas_de_wit_1995_sticks_and_slips_periodically():
    law = LuGreFriction(**P)
    res = simulate_mass_spring(law, mass=CANUDAS_1995["mass"], stiffness=CANUDAS_1995["stiffness"],
                               pull_speed=CANUDAS_1995["pull_speed"], t_end=25.0, output_interval=1e-3)
    assert res.status == "ok"
    onsets = res.slip_onsets()
    periods = np.diff(onsets)
    assert onsets.size >= 3
    # a limit cycle: consecutive periods equal to 0.1 % (1 ms output of a 6.4 s period)
    assert periods.max() - periods.min() < 1e-3 * periods.mean() + 2e-3
    assert 0.4 < res.stick_fraction(after=onsets[0]) < 0.8  # long sticks between slips
    # the engine's exact stick/slip switching on the same mass (rotational analogue:
    # J = 1 kg m^2, r_m = 1 m, F_n = 1 N, one surface) with the static curve + stiction
    net = Network((SpeedSource("pull", "pull", Constant(0.1)), Inertia("mass", 1.0),
                   SpringDamper("spring", "pull", "mass", stiffness=2.0),
                   Brake("floor", "mass", 1.0, StribeckFriction(P["coulomb"], P["static"], P["stribeck_velocity"],
                                                                2.0, P["sigma2"]), 1.0, 1)))
    ref = simulate(net, t_end=25.0, output_interval=1e-3)
    w = ref["mass.w"]
    above = np.abs(w) >= 1e-2
    ref_onsets = ref.t[np.flatnonzero(~above[:-1] & above[1:]) + 1]
    # LuGre creeps before breakaway (presliding) and breaks loose below F_S at a finite
    # loading rate, so its cycle is a little shorter: within 5 % (observed 2.3 %)
    assert periods.mean() == pytest.approx(np.diff(ref_onsets).mean(), rel=0.05)
    assert res.v.max() == pytest.approx(w.max(), rel=0.05)


def test_bad_parameters_name_the_field():
    with pytest.raises(ModelError, match="lugre.sigma0"):
        LuGreFriction(**{**P, "sigma0": -1.0})
    with pytest.raises(ModelError, match="dahl.exponent"):
        DahlFriction(1.0, 1.0, exponent=0.5)
    with pytest.raises(ModelError, match="mass"):
        simulate_mass_spring(LuGreFriction(**P), mass=0.0, stiffness=1.0, pull_speed=0.1, t_end=1.0)
