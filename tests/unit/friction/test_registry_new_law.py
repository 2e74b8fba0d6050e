"""CONTRIBUTING.md, "Adding a friction law", followed: a law defined in this module only.

The exponential-decay law mu(v) = mu_k + (mu_s - mu_k) exp(-v / v_d) is declared here
(dataclass, numpy function, kernel evaluation, registration) and nowhere else; it then
runs through a model file, a material file, the ``--law`` text form, the programme's
scatter, the bench (``run_bench`` on the fused kernel) and the engine's batch kernel.

References, independent of the kernels' numba code:

* the closed form of a disc dragged from rest by a clutch with constant normal force
  against a motor at constant speed (below): the slip speed v = r (W - w) obeys
  dv/dt = -a mu(v), a = i F_n r^2 / J, so with d = mu_s - mu_k
  t(v) = (f(v0) - f(v)) / (a mu_k),  f(v) = v + v_d ln(mu_k + d exp(-v / v_d))
  (f'(v) = mu_k / mu(v));
* the event-located reference solver (``solver="reference"``, DOP853, which evaluates
  the law's Python function) for the bench's R, as tests/unit/bench/test_fused_kernel.py
  checks the built-in laws.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from judderlab.errors import ModelError
from judderlab.friction import (Param, describe_law, law_to_mapping, parse_law, register_law, scatter_law,
                                unregister_law)


# --- the law: everything a contributor writes ------------------------------------------------
def friction_expdecay(v, mu_k, mu_s, decay_velocity):
    """mu = mu_k + (mu_s - mu_k) exp(-|v| / v_d) and dmu/dv [s/m], v [m/s]."""
    v = np.abs(np.asarray(v, dtype=float))
    e = np.exp(-v / decay_velocity)
    return mu_k + (mu_s - mu_k) * e, -(mu_s - mu_k) * e / decay_velocity


@dataclass(frozen=True)
class ExpDecayFriction:
    """Exponential decay from mu_s at rest to mu_k: mu_k, mu_s [-], decay_velocity v_d [m/s]."""

    mu_k: float
    mu_s: float
    decay_velocity: float

    def __post_init__(self):
        if not self.decay_velocity > 0:
            raise ValueError(f"expdecay.decay_velocity must be > 0 m/s, got {self.decay_velocity!r}")


def _kernel_expdecay(p, v):
    """Kernel evaluation: p = (mu_k, mu_s, decay_velocity), v >= 0 [m/s] -> (mu, dmu/dv)."""
    e = math.exp(-v / p[2])
    return p[0] + (p[1] - p[0]) * e, -(p[1] - p[0]) * e / p[2]


def _scatter_expdecay(law, d_mu0, d_gradient):
    if d_gradient != 0.0:
        raise ModelError("cannot scatter an expdecay law by a gradient")
    return ExpDecayFriction(law.mu_k + d_mu0, law.mu_s + d_mu0, law.decay_velocity)


SPEC = None  # the law's LawSpec while this module's tests run


@pytest.fixture(scope="module", autouse=True)
def _registered():
    """The law is registered for this module's tests only: the rest of the suite (run in
    the same process, e.g. by the same xdist worker) runs the shipped set of laws and the
    kernels compiled for it."""
    global SPEC
    SPEC = register_law(
        ExpDecayFriction, name="expdecay", function=friction_expdecay, kernel=_kernel_expdecay,
        scatter=_scatter_expdecay, params=(
            Param("mu_k", "dimensionless", doc="level at high speed"),
            Param("mu_s", "dimensionless", doc="level at rest"),
            Param("decay_velocity", "linear_velocity", gt=0, doc="v_d"),
        ))
    yield SPEC
    unregister_law("expdecay")
LAW = ExpDecayFriction(0.38, 0.45, 2.0)  # falling: mu' = -0.035 s/m at rest, -0.013 at 2 m/s


# --- the registry's derived pieces ---------------------------------------------------------------
def test_registered_with_a_code_and_its_python_methods():
    from judderlab.friction import kernel_codes

    assert kernel_codes()["expdecay"] == SPEC.code and LAW._compiled() == (SPEC.code, [0.38, 0.45, 2.0])
    v = np.array([0.0, 1.0, 5.0])
    np.testing.assert_allclose(LAW.mu(v), 0.38 + 0.07 * np.exp(-v / 2.0), rtol=1e-15)
    np.testing.assert_allclose(LAW.dmu_dv(v), -0.035 * np.exp(-v / 2.0), rtol=1e-15)


def test_text_form_describe_and_mapping():
    assert parse_law('expdecay(mu_k=0.38, mu_s=0.45, decay_velocity="2000 mm/s")') == LAW
    assert parse_law("expdecay(0.38, 0.45, 2.0)") == LAW
    assert parse_law(describe_law(LAW)) == LAW
    assert law_to_mapping(LAW) == {"law": "expdecay", "mu_k": 0.38, "mu_s": 0.45, "decay_velocity": 2.0}
    with pytest.raises(ModelError, match="unknown key 'decay'; expected one of: mu_k, mu_s, decay_velocity"):
        parse_law("expdecay(mu_k=0.38, mu_s=0.45, decay=2.0)")
    with pytest.raises(ModelError, match="expected a velocity > 0 m/s"):
        parse_law("expdecay(0.38, 0.45, 0)")


def test_scatter_for_programmes():
    assert scatter_law(LAW, 0.01, 0.0) == ExpDecayFriction(0.39, 0.46, 2.0)
    with pytest.raises(ModelError, match="by a gradient"):
        scatter_law(LAW, 0.0, 0.001)


def test_material_file(tmp_path):
    from judderlab.friction.materials import load_material, write_material

    path = tmp_path / "x.toml"
    path.write_text('name = "X"\n[conditions.60C]\nlaw = "expdecay"\nmu_k = 0.38\nmu_s = 0.45\n'
                    'decay_velocity = "2 m/s"\ntemperature = 60\n')
    m = load_material(path)
    assert m.law("60C") == LAW and m.condition("60C").temperature == 60.0
    assert load_material(write_material(tmp_path / "back.toml", m)).law("60C") == LAW
    path.write_text('name = "X"\n[conditions.60C]\nlaw = "expdecay"\nmu_k = 0.38\nmu_s = 0.45\n')
    with pytest.raises(ModelError, match="required key 'decay_velocity' is missing") as info:
        load_material(path)
    assert info.value.field == "conditions.60C.decay_velocity"


# --- the engine: model file, batch kernel and reference solver -----------------------------------
J, R, FN, W = 0.05, 0.1, 100.0, 20.0  # disc [kg m^2], mean radius [m], normal force [N], motor [rad/s]
MODEL = f"""
[simulation]
t_end = "0.5 s"
output_interval = "1 ms"
[components.motor]
type = "speed_source"
speed = {W}
[components.disc]
type = "inertia"
J = {J}
[components.c]
type = "clutch"
a = "motor"
b = "disc"
normal_force = {FN}
friction = {{ law = "expdecay", mu_k = 0.38, mu_s = 0.45, decay_velocity = "2 m/s" }}
mean_radius = {R}
surfaces = 1
"""


def _closed_form_time(v):
    """t(v) of the slip speed v [m/s] falling from v0 = r W (module doc). [s]"""
    a = FN * R * R / J
    d = LAW.mu_s - LAW.mu_k
    f = lambda x: x + LAW.decay_velocity * np.log(LAW.mu_k + d * np.exp(-x / LAW.decay_velocity))  # noqa: E731
    return (f(R * W) - f(v)) / (a * LAW.mu_k)


@pytest.mark.parametrize("solver", ["batch", "reference"])
def test_model_file_runs_on_both_solvers_as_the_closed_form(tmp_path, solver):
    from judderlab.drivetrain import simulate
    from judderlab.drivetrain.modelfile import load_model

    path = tmp_path / "m.toml"
    path.write_text(MODEL)
    model = load_model(path)
    assert model.network.component("c").friction == LAW
    res = simulate(model.network, t_end=model.t_end, output_interval=model.output_interval, solver=solver)
    assert res.status == "ok"
    v = R * (W - res["disc.w"])
    sliding = v > 0.05  # the disc locks to the motor at t(0) = 0.236 s; compare while it slides
    assert sliding[:220].all() and not sliding[-50:].any()
    assert _closed_form_time(0.0) == pytest.approx(0.2359, abs=1e-4)
    # the time the closed form needs to reach each simulated slip speed equals the
    # simulated time: RK4 at the kernel's default step and DOP853 at 1e-10 both resolve
    # this smooth deceleration (time scale 0.3 s) to far below 1e-7 s; the bound is
    # loose against round-off in f(v0) - f(v) (1e-16 relative, over 0.3 s)
    np.testing.assert_allclose(_closed_form_time(v[sliding]), res.t[sliding], rtol=0, atol=1e-7)


def test_batch_kernel_equals_the_reference_solver(tmp_path):
    from judderlab.drivetrain import simulate
    from judderlab.drivetrain.modelfile import load_model

    path = tmp_path / "m.toml"
    path.write_text(MODEL)
    model = load_model(path)
    ref = simulate(model.network, t_end=0.5, output_interval=1e-3, solver="reference")
    bat = simulate(model.network, t_end=0.5, output_interval=1e-3, solver="batch")
    (t_ref,) = [e.time for e in ref.events if e.kind == "stick"]
    (t_bat,) = [e.time for e in bat.events if e.kind == "stick"]
    # event located by both to the root bracket and the integrators' error (docs/engine.md: ~1e-10 s)
    assert t_bat == pytest.approx(t_ref, abs=1e-8)
    # the disc speed [rad/s ~ 20]: both integrators' error, far below 1e-8 rad/s
    np.testing.assert_allclose(bat["disc.w"], ref["disc.w"], rtol=0, atol=1e-8)


# --- the bench -------------------------------------------------------------------------------------
def test_bench_runs_it_on_the_fused_kernel_as_the_reference_solver():
    from judderlab.bench import BenchCase, BenchParameters, EngagementProtocol, bench_network, run_bench
    from judderlab.bench import damping_sinusoid_fit
    from judderlab.bench.fast import covers
    from judderlab.drivetrain import simulate

    assert covers([LAW])  # a registered static law runs on the fused kernel
    windows = EngagementProtocol().windows()
    c = 0.231
    (case,) = run_bench([BenchCase("new", "expdecay", LAW)], damping=c, traces=False).cases
    p = BenchParameters().with_(machine_damping=c)
    res = simulate(bench_network(LAW, p), t_end=windows.end, output_interval=1e-3)
    assert not [e for e in res.events_of("clutch", "stick") if e.time <= windows.open_start]
    coupled = damping_sinusoid_fit(res.t, res["disc.phi"], p.inertia, window=windows.coupled)
    free = damping_sinusoid_fit(res.t, res["disc.phi"], p.inertia, window=windows.free)
    # RK4 at 1 ms against DOP853 at 1e-10 through the same fit: 1e-5 N m s/rad, the bound
    # tests/unit/bench/test_fused_kernel.py uses for the built-in laws
    assert case.C_coupled == pytest.approx(coupled.damping, abs=1e-5)
    assert case.R == pytest.approx(-(coupled.damping - free.damping), abs=1e-5)
    # and the thesis's linearisation: R_lin = -i F_n r_m^2 mu'(v_op) = 0.0987 N m s/rad here;
    # the bar's swing (+-0.09 rad at 8.5 Hz: +-0.5 m/s of slip speed) sees the curvature of
    # mu(v) only at second order, (0.5 m/s / 2 m/s)^2 / 8 < 1 %: 2 %
    assert case.R == pytest.approx(case.R_lin, rel=0.02) and case.R > 0
