"""LuGre and Dahl on the batch kernel, against the reference integrator (implicit Radau).

The kernel integrates a dynamic law's state with the exact solution of its state
equation for the stage's sliding velocity held (an exponential update, stable however
fast the bristles relax), the mechanics with RK4; its default step resolves the
bristle spring-damper mode. References: the reference integrator (Radau, rtol = atol =
1e-10) on the Canudas de Wit et al. (1995) example and (1e-8, see there) on a bench
engagement, and
Dahl's closed form at constant slip.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from judderlab.bench import BenchParameters, bench_network
from judderlab.drivetrain import Brake, Inertia, Network, simulate, simulate_batch
from judderlab.drivetrain.modelfile import load_model
from judderlab.friction.dynamic import DahlFriction, LuGreFriction

EXAMPLE = Path(__file__).parents[3] / "examples" / "lugre_stick_slip.toml"
T_END = 21.0  # [s] three slip onsets, two stick-slip periods


def slip_onsets(t, w, threshold=1e-2):
    """Times [s] where |w| rises through threshold [rad/s], linearly interpolated."""
    a = np.abs(w)
    k = np.flatnonzero((a[:-1] < threshold) & (a[1:] >= threshold)) + 1
    return t[k - 1] + (threshold - a[k - 1]) / (a[k] - a[k - 1]) * (t[k] - t[k - 1])


@pytest.fixture(scope="module")
def canudas():
    net = load_model(EXAMPLE).network
    bat = simulate(net, t_end=T_END, output_interval=1e-3, solver="batch")
    ref = simulate(net, t_end=T_END, output_interval=1e-3, solver="reference")
    return bat, ref


def test_canudas_stick_slip_period_on_the_batch_kernel(canudas):
    bat, ref = canudas
    assert bat.status == ref.status == "ok"
    assert bat.metadata["dt"] == pytest.approx(1e-3)  # the bristle mode (316 rad/s) allows 1 ms
    assert [(e.kind, e.component) for e in bat.events] == [("close", "floor")]
    pb = np.diff(slip_onsets(bat.t, bat["mass.w"]))
    pr = np.diff(slip_onsets(ref.t, ref["mass.w"]))
    assert pb.size == pr.size == 2
    # the bound: within 1 % of the reference's 6.36 s (observed 3e-6 relative)
    np.testing.assert_allclose(pr, 6.36, rtol=1e-3)
    np.testing.assert_allclose(pb, pr, rtol=1e-2)
    np.testing.assert_allclose(pb, pr, rtol=1e-4)  # what the scheme reaches at dt = 1 ms


def test_canudas_states_and_energy_on_the_batch_kernel(canudas):
    bat, ref = canudas
    # a slip-onset shift dt moves the mass by about v_slip dt (v_slip ~ 0.5 m/s); the
    # onsets drift apart by ~1e-5 s per period (periods equal to 3e-6 relative), 3e-5 s at
    # the third: 5e-5 m of the 1.5 m travel (observed 1.0e-5 m); the bristle deflection to
    # 1e-7 m of its ~1.5e-5 m range (observed 9e-9 m); the friction work to 1e-5 relative
    # (observed 2e-6)
    np.testing.assert_allclose(bat["mass.phi"], ref["mass.phi"], rtol=0, atol=5e-5)
    np.testing.assert_allclose(bat["floor.z"], ref["floor.z"], rtol=0, atol=1e-7)
    assert bat.units["floor.z"] == "m"
    assert bat.dissipated["floor"] == pytest.approx(ref.dissipated["floor"], rel=1e-5)
    np.testing.assert_array_equal(bat["floor.mode"], np.where(bat["mass.w"] >= 0, 1.0, -1.0))


def test_lugre_bench_engagement_against_the_reference():
    """A LuGre facing on the judder bench (thesis protocol: ramp, 2 s slip, opening at
    2.31 s). sigma0 = 1e4 1/m without bristle damping: the bristle spring
    i F_n r_m^2 sigma0 = 2.6e5 N m/rad on the 0.035 kg m^2 disc is a 2.7 kHz mode, so
    the kernel's default step is 1/omega = 0.37 ms (rounded to divide 1 ms: 0.33 ms)."""
    law = LuGreFriction(sigma0=1e4, sigma1=0.0, sigma2=0.0, coulomb=0.40, static=0.45, stribeck_velocity=0.5)
    net = bench_network(law, BenchParameters())
    bat = simulate(net, t_end=3.0, output_interval=1e-3, solver="batch")
    # the reference at rtol = atol = 1e-8 (a fifth of the cost of 1e-10 on this stiff
    # bristle mode): it moves the angle by 3e-10 of its range against the 1e-10 run and
    # the dissipated energy by 1e-12 relative, far below the bounds checked below
    ref = simulate(net, t_end=3.0, output_interval=1e-3, solver="reference", rtol=1e-8, atol=1e-8)
    assert bat.status == ref.status == "ok"
    assert bat.metadata["dt"] == pytest.approx(1e-3 / 3)
    assert [(e.kind, e.mode) for e in bat.events] == [(e.kind, e.mode) for e in ref.events] == [
        ("close", -1), ("open", 2)]
    assert bat.events[1].time == pytest.approx(ref.events[1].time, abs=1e-5)
    span = float(np.ptp(ref["disc.phi"]))
    # RK4 at the chosen step on the slip dynamics: 1e-6 of the angle range (observed
    # below 1e-7); the energy dissipated over the engagement 1e-6 relative
    np.testing.assert_allclose(bat["disc.phi"], ref["disc.phi"], rtol=0, atol=1e-6 * span)
    assert bat.dissipated["clutch"] == pytest.approx(ref.dissipated["clutch"], rel=1e-6)


def test_dahl_brake_at_constant_slip_follows_the_closed_form():
    """A huge drum turning at w0 through a Dahl brake: v = r_m w0 constant, so
    mu(t) = mu_C (1 - exp(-sigma v t / mu_C)) (alpha = 1); the kernel's update is exact
    for constant v, so only the drum's tiny deceleration separates them."""
    sigma, mu_c, rm, fn, w0 = 200.0, 0.35, 0.1, 100.0, 1.0
    net = Network((Inertia("drum", 1e9, w0=w0), Brake("b", "drum", fn, DahlFriction(sigma, mu_c), rm, surfaces=1)))
    res = simulate_batch([net], t_end=1.0, output_interval=1e-3)[0]
    mu = mu_c * (1 - np.exp(-sigma * rm * w0 * res.t / mu_c))
    np.testing.assert_allclose(res["b.mu_state"], mu, rtol=0, atol=1e-9)


def test_batch_of_lugre_members_matches_single_runs():
    """Lockstep members with different bristle stiffness: each equals its own run."""
    net = load_model(EXAMPLE).network
    batch = simulate_batch(net, {"floor.friction.sigma0": [5e4, 1e5]}, t_end=3.0, output_interval=1e-2, dt=1e-3)
    for i, s0 in enumerate((5e4, 1e5)):
        from judderlab.drivetrain import with_parameters

        solo = simulate(with_parameters(net, {"floor.friction.sigma0": s0}), t_end=3.0, output_interval=1e-2,
                        solver="batch", dt=1e-3)
        np.testing.assert_array_equal(batch[i]["floor.z"], solo["floor.z"])
