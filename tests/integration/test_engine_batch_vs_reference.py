"""Batch kernel against the reference integrator over randomly drawn parameter sets.

Style guide habit 7: the fast fixed-step kernel (RK4, events located inside the step)
is checked against the slow readable reference (adaptive DOP853 at rtol 1e-10 with every
mode switch located) over many parameter sets. Each model is run ONCE through
``simulate_batch(network, parameters=...)`` with all members in one lockstep batch, so
that members with different mode histories share kernel calls (per-member mode handling,
parameter routing by dotted path), and every member is then compared with its own
``simulate(..., solver="reference")`` run.

Parameter draws: ``numpy.random.default_rng(SEED)`` with a fixed SEED, uniform in the
ranges stated next to each draw, N_MEMBERS = 25 members per model (deterministic: the same
sets on every run and machine). ``make test`` compares the first N_FAST = 8 members of each
model with their references, ``make test-slow`` the other 17 (the same check on more
draws; a reference run costs about a second, the 50 of them were a tenth of ``make test``).
"""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.drivetrain import (
    GROUND,
    Clutch,
    Constant,
    Damper,
    Inertia,
    Network,
    Ramp,
    SpeedSource,
    SpringDamper,
    simulate,
    simulate_batch,
    with_parameters,
)
from judderlab.friction import LinearFriction

SEED = 20100  # fixed seed of numpy.random.default_rng
N_MEMBERS = 25
N_FAST = 8  # members compared in `make test`; the rest are marked slow (module doc)
RM = 0.0845  # [m] bench mean radius (thesis §5.2)
SURFACES = 2

# ------------------------------------------------------------------------------------------
# Model 1: the judder bench (speed source -> clutch -> disc on bar + machine damper)
BENCH = Network((
    SpeedSource("motor", "motor", Constant(52.36)),
    Clutch("clutch", "motor", "disc", Ramp(1800.0, 0.5), LinearFriction(0.45, -0.003), RM, surfaces=SURFACES),
    Inertia("disc", 0.035),
    SpringDamper("bar", GROUND, "disc", stiffness=100.0, damping=0.1),
))
BENCH_T_END = 1.5  # [s]


def _bench_draws(rng, n, stick_slip=False):
    """Bench parameters. Pure-slip domain: effective damping C + i F r_m^2 mu' > 0.02
    N*m*s/rad (docs/thesis.md, the judder bench), so the clutch never sticks. Stick-slip domain: a fast load
    rise and effective damping < -0.05, so the disc catches the motor and sticks."""
    rows = []
    while len(rows) < n:
        d = {
            "disc.J": rng.uniform(0.02, 0.06),  # [kg*m^2] around the bench's 0.035
            "bar.stiffness": rng.uniform(60.0, 150.0),  # [N*m/rad] around 100
            "bar.damping": rng.uniform(0.033, 0.363),  # [N*m*s/rad] the bench's C_maq range
            "clutch.normal_force.height": rng.uniform(800.0, 2000.0),  # [N]
            "clutch.normal_force.duration": rng.uniform(0.3, 0.6) if not stick_slip else rng.uniform(0.02, 0.06),
            "clutch.friction.mu0": rng.uniform(0.30, 0.50),  # [-]
            "clutch.friction.gradient": rng.uniform(-0.01, 0.01),  # [s/m] thesis range of mu'
            "motor.speed.value": rng.uniform(30.0, 90.0),  # [rad/s] ~290-860 rpm (200-800 rpm programme)
        }
        c_eff = d["bar.damping"] + SURFACES * d["clutch.normal_force.height"] * RM**2 * d["clutch.friction.gradient"]
        if (not stick_slip and c_eff > 0.02) or (stick_slip and c_eff < -0.05):
            rows.append(d)
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


# ------------------------------------------------------------------------------------------
# Model 2: two clutches in series (motor -> c1 -> J1 -> c2 -> J2 + load damper)
TWO = Network((
    SpeedSource("motor", "motor", Constant(100.0)),
    Clutch("c1", "motor", "J1", Ramp(3000.0, 0.2), LinearFriction(0.4, 0.0), 0.09, surfaces=SURFACES),
    Inertia("J1", 0.1),
    Clutch("c2", "J1", "J2", Ramp(1000.0, 0.2, start=0.3), LinearFriction(0.4, 0.0), 0.08, surfaces=SURFACES),
    Inertia("J2", 0.5),
    Damper("load", "J2", 0.2),
))
TWO_T_END = 1.5  # [s]


def _two_draws(rng, n):
    """c1 is 2.5-8x stronger than c2, so once stuck it never breaks away (no breakaways)."""
    return {
        "motor.speed.value": rng.uniform(50.0, 150.0, n),  # [rad/s]
        "J1.J": rng.uniform(0.05, 0.2, n),  # [kg*m^2]
        "J2.J": rng.uniform(0.2, 1.0, n),  # [kg*m^2]
        "load.damping": rng.uniform(0.0, 0.5, n),  # [N*m*s/rad]
        "c1.normal_force.height": rng.uniform(2500.0, 4000.0, n),  # [N]
        "c1.normal_force.duration": rng.uniform(0.05, 0.3, n),  # [s]
        "c1.normal_force.start": rng.uniform(0.0, 0.1, n),  # [s]
        "c2.normal_force.height": rng.uniform(500.0, 1200.0, n),  # [N]
        "c2.normal_force.duration": rng.uniform(0.1, 0.4, n),  # [s]
        "c2.normal_force.start": rng.uniform(0.1, 0.5, n),  # [s]
        "c1.friction.mu0": rng.uniform(0.30, 0.45, n),
        "c2.friction.mu0": rng.uniform(0.30, 0.45, n),
        "c1.friction.gradient": rng.uniform(-0.01, 0.01, n),  # [s/m]
        "c2.friction.gradient": rng.uniform(-0.01, 0.01, n),  # [s/m]
    }


# ------------------------------------------------------------------------------------------
_RNG = np.random.default_rng(SEED)
BENCH_PARAMS = _bench_draws(_RNG, N_MEMBERS)
TWO_PARAMS = _two_draws(_RNG, N_MEMBERS)
STICK_SLIP_PARAMS = _bench_draws(_RNG, 5, stick_slip=True)

_BATCHES: dict = {}


def _batch(name):
    """One simulate_batch call per model, shared by all member tests."""
    if name not in _BATCHES:
        net, params, t_end = {
            "bench": (BENCH, BENCH_PARAMS, BENCH_T_END),
            "two": (TWO, TWO_PARAMS, TWO_T_END),
            "stick_slip": (BENCH, STICK_SLIP_PARAMS, BENCH_T_END),
        }[name]
        _BATCHES[name] = simulate_batch(net, parameters=params, t_end=t_end, output_interval=1e-3)
    return _BATCHES[name]


def _member(params, i):
    return {k: float(v[i]) for k, v in params.items()}


_REFERENCES: dict = {}


def _two_reference(i):
    """Reference run of two-clutch member i (shared by the speed and the energy tests)."""
    if i not in _REFERENCES:
        _REFERENCES[i] = simulate(with_parameters(TWO, _member(TWO_PARAMS, i)), t_end=TWO_T_END,
                                  output_interval=1e-3, solver="reference")
    return _REFERENCES[i]


def _events(res):
    return [(e.component, e.kind, e.mode) for e in res.events]


def _members():
    """Member indices: the first N_FAST in `make test`, the rest in `make test-slow`."""
    return [i if i < N_FAST else pytest.param(i, marks=pytest.mark.slow) for i in range(N_MEMBERS)]


def test_batch_routes_each_parameter_set_to_its_member():
    batch = _batch("bench")
    assert len(batch) == N_MEMBERS
    for i in (0, N_MEMBERS - 1):
        solo = simulate(with_parameters(BENCH, _member(BENCH_PARAMS, i)), t_end=BENCH_T_END,
                        output_interval=1e-3, solver="batch")
        # same kernel arithmetic member by member: identical to the last bit
        np.testing.assert_array_equal(batch[i]["disc.w"], solo["disc.w"])


@pytest.mark.parametrize("i", _members())
def test_bench_member_matches_reference(i):
    p = _member(BENCH_PARAMS, i)
    bat = _batch("bench")[i]
    ref = simulate(with_parameters(BENCH, p), t_end=BENCH_T_END, output_interval=1e-3, solver="reference")
    assert ref.status == bat.status == "ok", (ref.message, bat.message)
    # pure slip by construction: the clutch closes at t = 0 and nothing else happens
    assert _events(ref) == _events(bat) == [("clutch", "close", -1)]
    dt = bat.metadata["dt"]
    span = float(np.ptp(ref["disc.w"]))
    # Tolerance: RK4 on the smooth slip dynamics errs by ~(omega dt)^4 ~ 1e-5 of the span;
    # the load ramp ends inside a step (random duration), where RK4 integrates across a
    # kink of F_n(t) with a local error of about dt^2/8 * |dF_n/dt| * i r_m mu_max / J in
    # speed. The sum of both is the bound.
    mu_max = p["clutch.friction.mu0"] + max(p["clutch.friction.gradient"], 0.0) * RM * p["motor.speed.value"]
    kink = dt**2 / 8 * p["clutch.normal_force.height"] / p["clutch.normal_force.duration"] \
        * SURFACES * RM * mu_max / p["disc.J"]
    np.testing.assert_allclose(bat["disc.w"], ref["disc.w"], rtol=0, atol=1e-5 * span + kink)
    # dissipated energy over a smooth run: relative 1e-5 (observed ~1e-7)
    assert bat.dissipated["clutch"] == pytest.approx(ref.dissipated["clutch"], rel=1e-5)


@pytest.mark.parametrize("i", _members())
def test_two_clutch_member_matches_reference(i):
    bat = _batch("two")[i]
    ref = _two_reference(i)
    assert ref.status == bat.status == "ok", (ref.message, bat.message)
    assert _events(bat) == _events(ref)
    assert ("c1", "stick", 0) in _events(ref)  # every member locks c1 at least
    dt = bat.metadata["dt"]
    # kernel contract: every event located inside the step (closings at a random ramp
    # start, lock-ups): 1e-5 s = 1 % of dt (observed 2.1e-7 s over the members, the
    # RK4 error of the motion divided by the relative acceleration).
    assert dt == pytest.approx(1e-3)
    np.testing.assert_allclose([e.time for e in bat.events], [e.time for e in ref.events], rtol=0, atol=1e-5)
    # speeds: 1e-4 of the speed range. The ramps end at random times inside a step,
    # where RK4 integrates across a kink of F_n(t) with a local speed error of about
    # dt^2/8 |dF_n/dt| i r_m mu / J (up to ~1e-4 of the span here; observed 4e-6); a
    # wrong mode or a switch one step off would move them by alpha dt ~ 1-6 rad/s
    # (1e-2 - 1e-1 of the span), a switch at the step end by ~1e-3.
    span = max(float(np.ptp(ref[n])) for n in ("J1.w", "J2.w"))
    for name in ("J1.w", "J2.w", "c1.w_rel", "c2.w_rel"):
        np.testing.assert_allclose(bat[name], ref[name], rtol=0, atol=1e-4 * span, err_msg=name)




@pytest.mark.parametrize("n", [N_FAST, pytest.param(N_MEMBERS, marks=pytest.mark.slow)])
def test_two_clutch_dissipated_energy_matches_reference(n):
    """The first n members (their reference runs shared with the speed test above)."""
    batch = _batch("two")
    worst = {}
    for i in range(n):
        ref = _two_reference(i)
        for c in ("c1", "c2"):
            worst[(i, c)] = batch[i].dissipated[c] / ref.dissipated[c] - 1.0
    # events located inside the step keep RK4's order in the slip energy: the ramp
    # corners inside steps dominate (observed 7e-8 relative); 1e-6 is the bound (a
    # lock-up a step late cost ~T alpha dt^2 / E ~ 1e-4)
    bad = {k: v for k, v in worst.items() if abs(v) > 1e-6}
    assert not bad, f"relative dissipation errors above 1e-6: {bad}"




def test_bench_stick_slip_members_match_reference(deadline):
    batch = _batch("stick_slip")
    assert all(batch[i].status == "ok" for i in range(len(batch)))
    # the domain is stick-slip: most members break away repeatedly
    assert sum(any(e.kind == "breakaway" for e in batch[i].events) for i in range(len(batch))) >= 3
    for i in range(len(batch)):
        bat = batch[i]
        with deadline(10.0, f"reference run of stick-slip member {i}"):  # < 1 s when correct
            ref = simulate(with_parameters(BENCH, _member(STICK_SLIP_PARAMS, i)), t_end=BENCH_T_END,
                           output_interval=1e-3, solver="reference")
        assert ref.status == "ok", ref.message
        assert _events(bat) == _events(ref), i
        dt = bat.metadata["dt"]
        np.testing.assert_allclose([e.time for e in bat.events], [e.time for e in ref.events],
                                   rtol=0, atol=2 * dt)
        # Up to ~35 stick/breakaway switches here, each leaving a second-order error
        # (~1e-4 of the span at dt = 1 ms, shrinking ~4x per halving of dt); they
        # accumulate over the run, hence 5e-3 of the span. A single switch one step off
        # would cost alpha dt ~ 5 rad/s ~ 3e-2 of the span.
        span = float(np.ptp(ref["disc.w"]))
        np.testing.assert_allclose(bat["disc.w"], ref["disc.w"], rtol=0, atol=5e-3 * span, err_msg=str(i))
