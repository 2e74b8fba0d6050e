"""linearize / linear_modes against closed-form eigenvalues of small chains.

The references are hand-derived (characteristic polynomials solved with the quadratic
formula, textbook chain frequencies), independent of the numpy eigen-solver used inside.
Tolerances: rtol 1e-9 on frequencies - the eigen-solver is accurate to ~1e-14 relative
on these well-conditioned 2x2 to 6x6 problems; 1e-9 leaves room for the state-space
formulation without hiding any modelling error (which would show at the percent level).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.analysis import linear_modes, linearize
from judderlab.drivetrain import (
    Clutch,
    Constant,
    Damper,
    Gear,
    Inertia,
    Network,
    SpeedSource,
    SpringDamper,
    Table,
)
from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction, StribeckFriction

RTOL = 1e-9


def _hz(omega):
    return omega / (2 * math.pi)


def test_free_free_two_inertias_one_mode_rigid_body_excluded():
    J1, J2, k = 0.2, 0.05, 300.0
    net = Network((Inertia("a", J1), Inertia("b", J2), SpringDamper("s", "a", "b", stiffness=k)))
    modes = linear_modes(net)
    assert len(modes) == 1  # the rigid-body pair lambda = 0 is excluded
    omega = math.sqrt(k * (1 / J1 + 1 / J2))
    assert modes[0].frequency_hz == pytest.approx(_hz(omega), rel=RTOL)
    assert modes[0].damping_ratio == pytest.approx(0.0, abs=1e-12)
    # momentum is conserved in the mode: J1 x1 + J2 x2 = 0, largest entry normalised to 1
    shape = modes[0].shape
    assert shape["b"] == pytest.approx(1.0)
    assert shape["a"] == pytest.approx(-J2 / J1, rel=RTOL)


def test_grounded_two_dof_chain_matches_quadratic_formula():
    J1, J2, k1, k2 = 0.3, 0.1, 200.0, 50.0
    net = Network((Inertia("J1", J1), Inertia("J2", J2),
                   SpringDamper("k1", "ground", "J1", stiffness=k1),
                   SpringDamper("k2", "J1", "J2", stiffness=k2)))
    # det(K - w^2 M) = 0:  J1 J2 w^4 - (J1 k2 + J2 (k1 + k2)) w^2 + k1 k2 = 0
    a, b, c = J1 * J2, -(J1 * k2 + J2 * (k1 + k2)), k1 * k2
    roots = sorted(((-b - s * math.sqrt(b * b - 4 * a * c)) / (2 * a)) for s in (1, -1))
    got = [m.frequency_hz for m in linear_modes(net)]
    assert got == pytest.approx([_hz(math.sqrt(r)) for r in roots], rel=RTOL)


def test_three_equal_inertias_fixed_fixed_chain():
    J, k = 0.01, 40.0
    comps = [Inertia(f"J{i}", J) for i in range(3)]
    ends = ["ground", "J0", "J1", "J2", "ground"]
    comps += [SpringDamper(f"k{i}", ends[i], ends[i + 1], stiffness=k) for i in range(4)]
    modes = linear_modes(Network(tuple(comps)))
    # textbook: w^2 = (k/J) (2 - sqrt2), 2 k/J, (k/J) (2 + sqrt2)
    expected = [_hz(math.sqrt(k / J * x)) for x in (2 - math.sqrt(2), 2.0, 2 + math.sqrt(2))]
    assert [m.frequency_hz for m in modes] == pytest.approx(expected, rel=RTOL)
    # the first mode is in phase with the middle inertia largest: (1/sqrt2, 1, 1/sqrt2)
    s = modes[0].shape
    assert [s["J0"].real, s["J1"].real, s["J2"].real] == pytest.approx([2**-0.5, 1.0, 2**-0.5], rel=1e-9)


def test_gear_reflects_inertia_with_ratio_squared():
    J1, J2, k, n = 0.02, 0.5, 80.0, 3.5
    net = Network((Inertia("engine", J1), Inertia("wheel", J2), Gear("g", "engine", "wheel", n),
                   SpringDamper("shaft", "wheel", "ground", stiffness=k)))
    model = linearize(net)
    assert model.n_dof == 1  # gear-joined nodes are one degree of freedom
    # phi_engine = n phi_wheel: kinetic energy (J1 n^2 + J2) w_wheel^2 / 2
    (mode,) = linear_modes(net)
    assert mode.frequency_hz == pytest.approx(_hz(math.sqrt(k / (J2 + J1 * n * n))), rel=RTOL)
    assert abs(mode.shape["engine"] / mode.shape["wheel"]) == pytest.approx(n, rel=RTOL)


def _bench_like(gradient, C=0.05, force=1000.0, J=0.04, K=120.0, r=0.1, i=2, law=None):
    law = LinearFriction(0.4, gradient) if law is None else law
    return Network((SpeedSource("motor", "motor", Constant(50.0)), Inertia("disc", J),
                    SpringDamper("bar", "disc", "ground", stiffness=K), Damper("brake", "disc", C),
                    Clutch("clutch", "motor", "disc", force, law, r, i)))


@pytest.mark.parametrize("gradient", [-0.01, -0.002, 0.0, 0.004])
def test_slipping_clutch_is_a_damper_of_i_F_r2_gradient(gradient):
    C, F, J, K, r, i = 0.05, 1000.0, 0.04, 120.0, 0.1, 2
    (mode,) = linear_modes(_bench_like(gradient, C, F, J, K, r, i))
    c_eff = C + i * F * r * r * gradient
    # J s^2 + c_eff s + K = 0
    lam = complex(-c_eff / (2 * J), math.sqrt(K / J - (c_eff / (2 * J)) ** 2))
    assert mode.eigenvalue.real == pytest.approx(lam.real, rel=RTOL, abs=1e-12)
    assert mode.eigenvalue.imag == pytest.approx(lam.imag, rel=RTOL)
    assert mode.frequency_hz == pytest.approx(_hz(math.sqrt(K / J)), rel=RTOL)
    assert mode.damping_ratio == pytest.approx(c_eff / (2 * math.sqrt(K * J)), rel=RTOL, abs=1e-12)


def test_nonlinear_law_uses_the_local_slope_at_the_operating_speed():
    law = StribeckFriction(0.35, 0.5, 2.0, exponent=2.0)
    v_op = 0.1 * 50.0  # r_m * motor speed, disc at rest
    model = linearize(_bench_like(0.0, law=law))
    assert model.sliding_speeds["clutch"] == pytest.approx(v_op)
    assert model.clutch_damping["clutch"] == pytest.approx(2 * 1000.0 * 0.01 * float(law.dmu_dv(v_op)), rel=1e-12)
    # an explicit operating speed overrides the default
    model2 = linearize(_bench_like(0.0, law=law), sliding_speed={"clutch": 1.0})
    assert model2.clutch_damping["clutch"] == pytest.approx(20.0 * float(law.dmu_dv(1.0)), rel=1e-12)


def test_stuck_clutch_merges_its_nodes_and_is_never_linearised():
    J1, J2, k = 0.3, 0.1, 500.0
    law = LinearFriction(0.4, -5.0)  # a steep gradient that must not leak into the stuck model
    net = Network((Inertia("J1", J1), Inertia("J2", J2), SpringDamper("k", "J2", "ground", stiffness=k),
                   Clutch("c", "J1", "J2", 1000.0, law, 0.1)))
    model = linearize(net, clutch_states={"c": "stuck"})
    assert model.n_dof == 1
    np.testing.assert_array_equal(model.C, 0.0)
    (mode,) = modes = linear_modes(net, clutch_states={"c": "stuck"})
    assert mode.frequency_hz == pytest.approx(_hz(math.sqrt(k / (J1 + J2))), rel=RTOL)
    assert mode.shape["J1"] == pytest.approx(1.0) and mode.shape["J2"] == pytest.approx(1.0)
    # default state: both at rest (v_op = 0) with a clamp load -> stuck
    assert linearize(net).clutch_states == {"c": "stuck"}
    # open: J1 floats free (rigid body, excluded), J2 rings alone
    (open_mode,) = linear_modes(net, clutch_states={"c": "open"})
    assert open_mode.frequency_hz == pytest.approx(_hz(math.sqrt(k / J2)), rel=RTOL)
    assert len(modes) == 1


def test_default_state_follows_the_normal_force_at_time():
    ramp = Table((0.0, 0.3, 2.3), (0.0, 1000.0, 1000.0))
    net = Network((SpeedSource("motor", "motor", Constant(50.0)), Inertia("disc", 0.04),
                   SpringDamper("bar", "disc", "ground", stiffness=120.0),
                   Clutch("clutch", "motor", "disc", ramp, LinearFriction(0.4, -0.01), 0.1)))
    assert linearize(net).clutch_states == {"clutch": "open"}  # F_n(0) = 0
    m = linearize(net, time=0.15)  # half the clamp load
    assert m.clutch_states == {"clutch": "slipping"}
    assert m.clutch_factor["clutch"] == pytest.approx(2 * 500.0 * 0.01)


def test_stuck_to_a_speed_source_leaves_no_degree_of_freedom_and_tie_up_is_an_error():
    net = _bench_like(-0.01)
    assert linear_modes(net, clutch_states={"clutch": "stuck"}) == []
    tied = Network((SpeedSource("m1", "m1", Constant(50.0)), SpeedSource("m2", "m2", Constant(40.0)),
                    Inertia("d", 0.1), SpringDamper("s", "d", "ground", stiffness=10.0),
                    Clutch("c1", "m1", "d", 100.0, LinearFriction(0.3), 0.1),
                    Clutch("c2", "m2", "d", 100.0, LinearFriction(0.3), 0.1)))
    with pytest.raises(ModelError, match="tie-up"):
        linearize(tied, clutch_states={"c1": "stuck", "c2": "stuck"})


@pytest.mark.parametrize("kwargs, match", [
    ({"clutch_states": {"nope": "stuck"}}, "no clutch or brake 'nope'"),
    ({"clutch_states": {"clutch": "locked"}}, "expected a clutch state"),
    ({"sliding_speed": {"clutch": -1.0}}, "sliding speed >= 0"),
    ({"time": float("nan")}, "finite time"),
])
def test_bad_input_names_the_field(kwargs, match):
    with pytest.raises(ModelError, match=match):
        linearize(_bench_like(0.0), **kwargs)
