"""Dynamic friction laws (LuGre, Dahl) on clutches and brakes of the drivetrain engine.

Independent references:

* the Canudas de Wit et al. (1995) stick-slip example through the engine (a unit inertia
  on a torsion spring pulled at 0.1 rad/s over a LuGre brake with r_m = 1 m, i = 1,
  F_n = 1 N, so forces equal torques) against the standalone translational solver
  :func:`~judderlab.friction.dynamic.simulate_mass_spring`, a separate implementation;
* LuGre with sigma1 = 0 and fast bristles under a slowly ramped slip against the static
  Stribeck law of :mod:`judderlab.friction.laws` (the curve it reduces to);
* Dahl at constant slip against its closed form mu = mu_C (1 - exp(-sigma x / mu_C));
* the energy balance W_sources = dKE + dPE + E_damper + E_clutch (E_clutch books the
  work of the whole friction torque, so it contains the sigma1 dz/dt v and sigma2 v^2
  terms and the bristle energy i F_n sigma0 z^2 / 2 still stored);
* the model-file syntax and its errors (the batch kernel's LuGre and Dahl:
  test_dynamic_friction_batch.py).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from judderlab.drivetrain import (
    Brake,
    Clutch,
    Damper,
    Inertia,
    Network,
    SpeedSource,
    SpringDamper,
    TorqueSource,
    mean_radius_uniform_wear,
    simulate,
    simulate_batch,
)
from judderlab.drivetrain.modelfile import load_model, parse_model
from judderlab.drivetrain.signals import Ramp, Sum
from judderlab.errors import ModelError
from judderlab.friction.dynamic import CANUDAS_1995, DahlFriction, LuGreFriction, simulate_mass_spring
from judderlab.friction.laws import StribeckFriction

EXAMPLE = Path(__file__).parents[3] / "examples" / "lugre_stick_slip.toml"
P = CANUDAS_1995["law"]
T_END = 21.0  # three slip onsets, two whole stick-slip periods (~6.4 s)


def canudas_network(law=None):
    law = law or LuGreFriction(**P)
    return Network((SpeedSource("pull", "motor", CANUDAS_1995["pull_speed"]),
                    SpringDamper("spring", "motor", "mass", stiffness=CANUDAS_1995["stiffness"]),
                    Inertia("mass", CANUDAS_1995["mass"]),
                    Brake("floor", "mass", 1.0, law, 1.0, surfaces=1)))


@pytest.fixture(scope="module")
def canudas():
    return simulate(canudas_network(), t_end=T_END, output_interval=1e-2)


def slip_onsets(t, w, threshold=1e-2):
    above = np.abs(w) >= threshold
    return t[np.flatnonzero(~above[:-1] & above[1:]) + 1]


def test_canudas_example_through_the_engine_equals_the_standalone_solver(canudas):
    r = canudas
    assert r.status == "ok", r.message
    assert r.metadata["method"] == "Radau"
    # a dynamic clutch has no stick mode: it closes once (F_n = 1 N from t = 0), never switches
    assert [(e.kind, e.component) for e in r.events] == [("close", "floor")]
    ref = simulate_mass_spring(LuGreFriction(**P), mass=1.0, stiffness=2.0, pull_speed=0.1, t_end=T_END,
                               output_interval=1e-2, rtol=1e-10, atol=1e-12)
    assert ref.status == "ok"
    np.testing.assert_allclose(r.t, ref.t, atol=1e-12)
    # Both integrate the same ODE at rtol 1e-10 (Radau); the slip onsets are the most
    # sensitive part (a breakaway-time shift dt moves x by about v_slip dt, v_slip ~ 0.5
    # m/s), so positions agree to 1e-6 m of a 1.5 m travel (observed ~2e-9 m), speeds to
    # 1e-5 m/s and the bristle deflection to 1e-9 m of its ~1.5e-5 m range
    np.testing.assert_allclose(r["mass.phi"], ref.x, rtol=0, atol=1e-6)
    np.testing.assert_allclose(r["mass.w"], ref.v, rtol=0, atol=1e-5)
    np.testing.assert_allclose(r["floor.z"], ref.state[0], rtol=0, atol=1e-9)
    # the torque is -i F_n r_m mu(z, v) = minus the standalone friction force
    np.testing.assert_allclose(r["floor.tau"], -ref.force, rtol=0, atol=1e-5)


def test_canudas_example_sticks_and_slips_periodically(canudas):
    r = canudas
    t, w = r.t, r["mass.w"]
    onsets = slip_onsets(t, w)
    assert onsets.size >= 3
    periods = np.diff(onsets)
    # a limit cycle: the two periods between slip onsets equal to within 2 output steps
    # (20 ms of ~6.4 s; the standalone test finds them equal to 0.1 % at 1 ms output)
    assert 5.0 < periods.mean() < 7.5
    assert periods.max() - periods.min() < 2e-2
    after = t >= onsets[0]
    stuck = np.mean(np.abs(w[after]) < 1e-3)
    assert 0.4 < stuck < 0.8  # long sticks between short slips
    # sticking carried by the bristles: the torque reaches beyond the Coulomb level
    # (mu_C = 1 N m) towards the static level (mu_S = 1.5 N m) before each breakaway
    assert 1.2 < np.max(-r["floor.tau"]) <= 1.5 + 1e-6
    # the reported mode of a dynamic clutch is the sign of w_rel (no stuck mode)
    np.testing.assert_array_equal(r["floor.mode"], np.where(w >= 0, 1.0, -1.0))


def test_energy_balance_of_the_canudas_run(canudas):
    r = canudas
    ke = 0.5 * CANUDAS_1995["mass"] * r["mass.w"] ** 2
    pe = 0.5 * CANUDAS_1995["stiffness"] * (r["mass.phi"] - r["motor.phi"]) ** 2
    lhs = r["W_sources"]
    rhs = ke - ke[0] + pe - pe[0] + r["E_damper"] + r["floor.E"]
    # the integrated energies are states of the same Radau run (rtol = atol = 1e-10):
    # the balance closes to 1e-6 of the source work (the engine's 0.1 % with a margin)
    assert lhs[-1] > 1.0
    np.testing.assert_allclose(rhs, lhs, rtol=0, atol=1e-6 * lhs[-1])
    # E books the whole friction work: dissipation plus the bristle energy
    # U = i F_n sigma0 z^2 / 2 still stored, which is at most mu_S^2 / (2 sigma0) = 1.1e-5 J
    u = 0.5 * 1.0 * P["sigma0"] * r["floor.z"] ** 2
    assert np.max(u) <= P["static"] ** 2 / (2 * P["sigma0"]) * (1 + 1e-6)
    assert np.all(np.diff(r["floor.E"] - u) > -1e-6)  # dissipation (E - U) never falls by more than the tolerance


def test_energy_balance_and_opening_of_a_dynamic_clutch_between_two_inertias():
    # a torque source drives J1, a LuGre clutch (realistic facing: mu_C 0.35, mu_S 0.45,
    # v_s 0.05 m/s, sigma0 1e5 1/m, sigma1 50 s/m, sigma2 0.002 s/m) drags J2, which has a
    # damper to ground; the clamp force ramps to 800 N, is held and released, so the clutch
    # closes, slips, locks up through its bristles, opens
    law = LuGreFriction(1e5, 50.0, 0.002, 0.35, 0.45, 0.05)
    force = Sum((Ramp(800.0, 0.05), Ramp(-800.0, 0.05, start=0.6)))
    net = Network((Inertia("J1", 0.05, w0=50.0), Inertia("J2", 0.2),
                   TorqueSource("drive", "J1", 5.0), Damper("drag", "J2", 0.2),
                   Clutch("c", "J1", "J2", force, law, 0.1, surfaces=2)))
    r = simulate(net, t_end=1.0, output_interval=1e-3)
    assert r.status == "ok", r.message
    kinds = [e.kind for e in r.events]
    assert kinds[0] == "close" and kinds[-1] == "open" and "stick" not in kinds
    t_open = r.events[-1].time
    assert t_open == pytest.approx(0.65, abs=1e-9)  # the ramp reaching zero
    after = r.t > t_open + 1e-9
    assert np.all(r["c.tau"][after] == 0.0) and np.all(r["c.z"][after] == 0.0)
    assert np.all(r["c.mode"][after] == 2)
    # while closed the clutch carried the load through its bristles (w_rel -> ~0)
    held = (r.t > 0.4) & (r.t < 0.6)
    assert np.max(np.abs(r["c.w_rel"][held])) < 1e-2 * 50.0
    ke = 0.5 * 0.05 * r["J1.w"] ** 2 + 0.5 * 0.2 * r["J2.w"] ** 2
    lhs = r["W_sources"]
    rhs = ke - ke[0] + r["E_damper"] + r["c.E"]
    # rtol = atol = 1e-10 on the integrated energies; 1e-6 of the source work
    np.testing.assert_allclose(rhs, lhs, rtol=0, atol=1e-6 * np.max(np.abs(lhs)))


def test_lugre_without_bristle_damping_and_fast_bristles_gives_the_static_stribeck_torque():
    # sigma1 = 0, sigma0 = 1e6 1/m: the bristle time constant g / (sigma0 v) <= 2e-5 s at
    # v >= 0.02 m/s. The slip is ramped slowly (0.5 m/s^2) by a speed source against a
    # practically immovable inertia (J = 1e12 kg m^2: its speed changes by < 1e-9 rad/s)
    mu_c, mu_s, v_s, s2 = 0.35, 0.45, 0.05, 0.002
    law = LuGreFriction(1e6, 0.0, s2, mu_c, mu_s, v_s)
    rm, i, fn = 0.1, 2, 1500.0
    net = Network((SpeedSource("motor", "motor", Ramp(5.0, 1.0, 0.0)), Inertia("drum", 1e12),
                   Clutch("c", "motor", "drum", fn, law, rm, surfaces=i)))
    r = simulate(net, t_end=1.0, output_interval=1e-2)
    assert r.status == "ok", r.message
    v = r["c.v"]
    static = StribeckFriction(mu_c, mu_s, v_s, 2.0, s2)
    m = v >= 0.02
    assert m.sum() > 50
    # w_rel = w_drum - w_motor < 0, so the torque on the drum is +i F_n r_m mu_ss(v)
    expected = i * fn * rm * np.asarray(static.mu(v[m]))
    # quasi-static lag: sigma0 (z - z_ss) ~ -(g / (sigma0 v)) dg/dv a <= 0.45/(1e6 0.02)
    # * 1.7 * 0.5 = 2e-5 in mu, relative 6e-5; plus Radau's rtol 1e-10 -> 1e-4 relative
    np.testing.assert_allclose(r["c.tau"][m], expected, rtol=1e-4)
    # and it is not trivially so: slower bristles (sigma0 = 1e3) lag visibly (> 1 %)
    slow = simulate(Network((SpeedSource("motor", "motor", Ramp(5.0, 1.0, 0.0)), Inertia("drum", 1e12),
                             Clutch("c", "motor", "drum", fn, LuGreFriction(1e3, 0.0, s2, mu_c, mu_s, v_s),
                                    rm, surfaces=i))), t_end=1.0, output_interval=1e-2)
    dev = np.max(np.abs(slow["c.tau"][m] / expected - 1))
    assert dev > 1e-2


def test_dahl_clutch_at_constant_slip_follows_the_closed_form():
    # Dahl, alpha = 1, friction-coefficient form: d mu/dt = sigma (1 - mu/mu_C) v from
    # mu = 0 at constant v > 0: mu(t) = mu_C (1 - exp(-sigma v t / mu_C)).
    sigma, mu_c = 200.0, 0.4
    rm, i, fn, w0 = 0.1, 2, 1000.0, 2.0
    # a brake on an inertia so heavy (1e9 kg m^2) that its speed stays w0 to 1e-10
    net = Network((Inertia("drum", 1e9, w0=w0), Brake("b", "drum", fn, DahlFriction(sigma, mu_c), rm, surfaces=i)))
    r = simulate(net, t_end=0.2, output_interval=1e-3)
    assert r.status == "ok", r.message
    v = rm * w0
    mu = mu_c * (1 - np.exp(-sigma * v * r.t / mu_c))
    # the time constant mu_C / (sigma v) = 0.02 s is resolved by Radau at rtol 1e-10:
    # 1e-7 of mu_C absolute
    np.testing.assert_allclose(r["b.mu_state"], mu, rtol=0, atol=1e-7 * mu_c)
    np.testing.assert_allclose(r["b.tau"], -i * fn * rm * mu, rtol=0, atol=1e-7 * i * fn * rm * mu_c)


def _model(friction):
    return {
        "simulation": {"t_end": "1 s", "output_interval": "10 ms"},
        "components": {
            "pull": {"type": "speed_source", "node": "motor", "speed": "0.1 rad/s"},
            "spring": {"type": "spring_damper", "a": "motor", "b": "mass", "stiffness": "2 N*m/rad"},
            "mass": {"type": "inertia", "J": "1 kg*m^2"},
            "floor": {"type": "brake", "node": "mass", "mean_radius": "1 m", "surfaces": 1,
                      "normal_force": "1 N", "friction": friction},
        },
    }


def test_model_file_lugre_and_dahl():
    m = load_model(EXAMPLE)
    law = m.network.component("floor").friction
    assert isinstance(law, LuGreFriction)
    for key, val in P.items():
        assert getattr(law, key) == pytest.approx(val, rel=1e-9)  # sigma1 written to 9 digits
    lugre = parse_model(_model({"law": "lugre", "sigma0": 2e5, "sigma1": "10 s/m", "coulomb": 0.3,
                                "static": 0.4, "stribeck_velocity": "20 mm/s"})).network.component("floor")
    assert lugre.friction == LuGreFriction(2e5, 10.0, 0.0, 0.3, 0.4, 0.02)
    dahl = parse_model(_model({"law": "dahl", "stiffness": 500, "coulomb": 0.35})).network.component("floor")
    assert dahl.friction == DahlFriction(500.0, 0.35, 1.0)


@pytest.mark.parametrize(("friction", "field", "text"), [
    ({"law": "lugre", "sigma0": -1, "coulomb": 1, "static": 1.5, "stribeck_velocity": "1 mm/s"},
     "components.floor.friction.sigma0", "1/m"),
    ({"law": "lugre", "sigma0": "1e5 N/m", "coulomb": 1, "static": 1.5, "stribeck_velocity": "1 mm/s"},
     "components.floor.friction.sigma0", "plain number"),
    ({"law": "lugre", "sigma0": 1e5, "static": 1.5, "stribeck_velocity": "1 mm/s"},
     "components.floor.friction.coulomb", "missing"),
    ({"law": "lugre", "sigma0": 1e5, "sigma1": "3 rpm", "coulomb": 1, "static": 1.5, "stribeck_velocity": "1 mm/s"},
     "components.floor.friction.sigma1", "friction gradient"),
    ({"law": "lugre", "sigma0": 1e5, "coulomb": 1, "static": 1.5, "stribeck_velocity": 0},
     "components.floor.friction.stribeck_velocity", "> 0"),
    ({"law": "lugre", "sigma0": 1e5, "coulomb": 1, "static": 1.5, "stribeck_velocity": 0.1, "alpha": 2},
     "components.floor.friction.alpha", "unknown key"),
    ({"law": "dahl", "stiffness": 100, "coulomb": 0.3, "exponent": 0.5},
     "components.floor.friction.exponent", ">= 1"),
    ({"law": "dahl", "coulomb": 0.3}, "components.floor.friction.stiffness", "missing"),
])
def test_model_file_errors_name_the_field(friction, field, text):
    with pytest.raises(ModelError) as info:
        parse_model(_model(friction), file="rig.toml")
    assert info.value.field == field
    assert text in str(info.value)
    assert "rig.toml" in str(info.value)



RPM = 2 * math.pi / 60


def wear_dyno(extra=()):
    """motor 1500 rpm -> LuGre clutch (Coulomb level) -> 2 kg m^2 flywheel, + extra parts."""
    # static = coulomb = 0.35, sigma2 = 0: steady state is Coulomb friction; sigma0 = 1e5
    # 1/m, sigma1 = 100 s/m: bristle mode sqrt(i F r_m^2 sigma0 / J) ~ 1100 rad/s with a
    # damping ratio sigma1 sqrt(i F r_m^2) / (2 sqrt(sigma0 J)) ~ 0.6
    law = LuGreFriction(1e5, 100.0, 0.0, 0.35, 0.35, 0.01)
    rm = mean_radius_uniform_wear(0.100, 0.067)
    return Network((SpeedSource("motor", "motor", 1500 * RPM), Inertia("fly", 2.0),
                    Clutch("clutch", "motor", "fly", Ramp(1800.0, 0.05), law, rm, surfaces=2), *extra)), rm


def test_wear_dyno_engagement_with_a_lugre_clutch_matches_the_coulomb_closed_form():
    net, rm = wear_dyno()
    w, J = 1500 * RPM, 2.0
    r = simulate(net, t_end=3.5, output_interval=2e-3)
    assert r.status == "ok", r.message
    # slipping torque T = i F r_m mu after the 50 ms ramp (mean T/2 during it): the
    # flywheel reaches w at t = J w / T + 25 ms = 2.973 s. The bristles take the clutch
    # through lock-up within a few periods of their 5.5 ms mode: 10 ms
    T = 2 * 1800.0 * rm * 0.35
    locked = np.flatnonzero(np.abs(r["clutch.w_rel"]) < 1e-4 * w)
    assert r.t[locked[0]] == pytest.approx(J * w / T + 0.025, abs=1e-2)
    assert np.all(np.abs(r["clutch.w_rel"][r.t > J * w / T + 0.1]) < 1e-4 * w)  # stays locked
    # the source passes the momentum J w at speed w: work J w^2, half dissipated, for any
    # friction law. E still holds the bristle energy (<= i F mu^2 / (2 sigma0) = 2e-3 J,
    # 1e-7 of E) and rtol 1e-10 errors: 1e-6 relative
    assert r["W_sources"][-1] == pytest.approx(J * w * w, rel=1e-6)
    assert r["clutch.E"][-1] == pytest.approx(J * w * w / 2, rel=1e-6)


def test_static_clutch_beside_a_dynamic_one_still_sticks_at_located_events():
    # a second flywheel behind a static Coulomb clutch closing at 1 s: its stick is found
    # by the event finder under Radau, and all three clutches' energies close the balance
    from judderlab.friction.laws import LinearFriction

    extra = (Inertia("fly2", 0.5),
             Clutch("c2", "fly", "fly2", Ramp(2000.0, 0.02, start=1.0), LinearFriction(0.3, 0.0), 0.08, surfaces=2))
    net, _ = wear_dyno(extra)
    w = 1500 * RPM
    r = simulate(net, t_end=4.0, output_interval=2e-3)
    assert r.status == "ok", r.message
    assert r.metadata["method"] == "Radau"
    c2 = [e.kind for e in r.events_of("c2")]
    assert c2[0] == "close" and "stick" in c2
    assert [e.kind for e in r.events_of("clutch")] == ["close"]  # a dynamic clutch never sticks
    assert r["fly.w"][-1] == pytest.approx(w, rel=1e-6) and r["fly2.w"][-1] == pytest.approx(w, rel=1e-6)
    # momentum (J1 + J2) w passed at speed w: W = (J1 + J2) w^2, the clutches dissipate half
    # (bristle energy and tolerances as above: 1e-6 relative)
    assert r["W_sources"][-1] == pytest.approx(2.5 * w * w, rel=1e-6)
    assert r["clutch.E"][-1] + r["c2.E"][-1] == pytest.approx(2.5 * w * w / 2, rel=1e-6)
