"""Every stick / slip / free transition of Modelica's Rotational Clutch and Brake.

One scenario per transition kind (issue 14, item 1), each on two inertias (or one and
ground) under constant or closed-form loads so that the switching times and the speeds
after them are closed-form:

* forward <-> backward slip through zero (``reverse``), both directions;
* slipping -> stuck (``stick``) and the stuck speeds;
* stuck -> free as F_n falls to zero with no torque to hold (``open`` from mode 0);
* stuck -> slipping -> free as a cosine F_n falls to zero under load (``breakaway``,
  then ``open`` from sliding: the stall of the issue);
* free -> stuck at closing with equal speeds (one ``close`` to mode 0), with a step and
  with a ramp from F_n = 0 (zero capacity holding zero torque);
* free -> slipping at closing with equal speeds and zero capacity under load, then
  stuck when w_rel returns to zero (t* = 2 |a0| / (c k), closed form);
* the issue's model file (cosine F_n, sine drive) and a three-clutch version of it.

Tolerances. Reference: event times are located roots at rtol = atol = 1e-10 of
functions smooth in t, so 1e-9 s; speeds 1e-8 relative to the speed scale (the
integration tolerance times the ~100 steps of a run). Batch: the kernel switches at
step ends (documented contract "within one step", issue 14 item 2 will tighten it), so
event times within one step dt (plus rounding of t = n dt), and speeds within the
change of relative acceleration at the switch times dt (a switch applied up to a step
late), stated per test.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from judderlab.drivetrain import Brake, Clutch, Inertia, Network, Ramp, Sine, Step, TorqueSource, simulate
from judderlab.drivetrain.reference import FORCE_ATOL
from judderlab.friction import LinearFriction

SOLVERS = ["reference", "batch"]
RM, I, MU = 0.1, 2, 0.4  # mean radius [m], surfaces [-], Coulomb mu [-]


def _time_tol(res):
    """Event-time tolerance [s]: located root (reference) or one kernel step (batch)."""
    return 1e-9 if res.metadata["solver"] == "reference" else res.metadata["dt"] * (1 + 1e-9)


def _cosine_zero(F0, f):
    """Where F_n = F0 cos(2 pi f t) falls to FORCE_ATOL [s]: both solvers open a clutch there,
    1 / (4 f) less FORCE_ATOL over the slope F0 2 pi f (4e-8 s for 20 N at 0.2 Hz)."""
    return 1.0 / (4.0 * f) - FORCE_ATOL / (F0 * 2 * math.pi * f)


def _kinds(res):
    return [(e.component, e.kind, e.mode) for e in res.events]


def _run(net, t_end, solver, deadline, output_interval=1e-3):
    # every run here takes < 1 s (the batch kernel's first call compiles it: up to a minute on
    # a loaded machine); the deadline turns a stall or an endless event loop into a failure
    with deadline(20.0 if solver == "reference" else 120.0, f"simulate(solver={solver!r})"):
        res = simulate(net, t_end=t_end, output_interval=output_interval, solver=solver)
    assert res.status == "ok", res.message
    assert res.t[-1] == pytest.approx(t_end)
    return res


# --- forward <-> backward through zero ----------------------------------------------------
@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("sign", [1, -1])  # +1: forward -> backward; -1: backward -> forward
def test_slip_reverses_through_zero_between_two_inertias(sign, solver, deadline):
    """B spins at sign*w0 over A at rest; a load on B larger than the clutch can hold
    drives w_rel through zero and the clutch reverses (no stick: the load needs
    L J_A / (J_A + J_B) > capacity)."""
    JA, JB, w0, F, L = 1.0, 0.5, 10.0, 400.0, 60.0  # [kg m^2], [kg m^2], [rad/s], [N], [N m]
    Tf = I * F * RM * MU  # [N m] sliding = static torque (Coulomb, peak 1): 32 N m
    assert L * JA / (JA + JB) > Tf  # 40 N m to hold > 32 N m capacity: reverses
    net = Network((Inertia("A", JA), Inertia("B", JB, w0=sign * w0),
                   Clutch("c", "A", "B", F, LinearFriction(MU), RM, surfaces=I),
                   TorqueSource("load", "B", -sign * L)))
    res = _run(net, 1.0, solver, deadline)
    # before: w_rel' = -sign ((Tf + L)/JB + Tf/JA); after: -sign ((L - Tf)/JB - Tf/JA)
    a1 = -sign * ((Tf + L) / JB + Tf / JA)
    t0 = w0 / abs(a1)  # [s] 0.0694 s
    assert _kinds(res) == [("c", "close", sign), ("c", "reverse", -sign)]
    assert res.events[1].time == pytest.approx(t0, abs=_time_tol(res))
    a2 = -sign * ((L - Tf) / JB - Tf / JA)
    assert a2 * sign < 0  # keeps going the other way
    t = res.t
    w_rel = np.where(t < t0, sign * w0 + a1 * t, a2 * (t - t0))
    # reference: piecewise-linear, located switch -> rounding (1e-9 of w0); batch: the
    # reversal is applied up to one step late, the error is |a1 - a2| dt at most
    atol = 1e-9 * w0 if solver == "reference" else abs(a1 - a2) * res.metadata["dt"]
    np.testing.assert_allclose(res["c.w_rel"], w_rel, rtol=0, atol=atol)
    assert not np.any(res["c.mode"] == 0)


# --- slipping -> stuck ----------------------------------------------------------------------
@pytest.mark.parametrize("solver", SOLVERS)
def test_slipping_clutch_sticks_at_the_closed_form_time(solver, deadline):
    """A spinning, B at rest, torque T on A within capacity: stick at
    t_s = w0 / (Tf/JB + (Tf - T)/JA); then both run at (T / (JA + JB)) acceleration."""
    JA, JB, w0, F, T = 0.5, 1.5, 50.0, 500.0, 10.0
    Tf = I * F * RM * MU  # 40 N m
    net = Network((Inertia("A", JA, w0=w0), Inertia("B", JB), TorqueSource("T", "A", T),
                   Clutch("c", "A", "B", F, LinearFriction(MU), RM, surfaces=I)))
    res = _run(net, 2.0, solver, deadline)
    t_s = w0 / (Tf / JB + (Tf - T) / JA)  # [s] 0.577 s
    assert _kinds(res) == [("c", "close", -1), ("c", "stick", 0)]
    assert res.events[1].time == pytest.approx(t_s, abs=_time_tol(res))
    w_common = Tf / JB * t_s  # B's speed at lock-up
    t = res.t
    wA = np.where(t < t_s, w0 - (Tf - T) / JA * t, w_common + T / (JA + JB) * (t - t_s))
    wB = np.where(t < t_s, Tf / JB * t, w_common + T / (JA + JB) * (t - t_s))
    # batch: the lock-up projection at the step end after t_s conserves momentum, so the
    # speeds after it are exact to the change of acceleration times the fraction of the
    # step slipped past t_s: (Tf/JB) dt bounds it
    atol = 1e-8 * w0 if solver == "reference" else Tf / JB * res.metadata["dt"]
    np.testing.assert_allclose(res["A.w"], wA, rtol=0, atol=atol)
    np.testing.assert_allclose(res["B.w"], wB, rtol=0, atol=atol)
    stuck = t > t_s + 2e-3
    np.testing.assert_array_equal(res["c.mode"][stuck], 0.0)
    # the stuck clutch transmits what accelerates B: JB T / (JA + JB)
    np.testing.assert_allclose(res["c.tau"][stuck], JB * T / (JA + JB), rtol=1e-9)


# --- stuck -> free ---------------------------------------------------------------------------
@pytest.mark.parametrize("solver", SOLVERS)
def test_stuck_clutch_opens_when_the_force_reaches_zero_with_nothing_to_hold(solver, deadline):
    """Both inertias at one speed, no torque: the clutch closes stuck and opens straight
    from mode 0 when its cosine force reaches zero at t = 1 / (4 f) = 1.25 s."""
    w0 = 10.0
    net = Network((Inertia("A", 1.0, w0=w0), Inertia("B", 2.0, w0=w0),
                   Clutch("c", "A", "B", Sine(20.0, 0.2, phase=math.pi / 2), LinearFriction(0.5), 1.0,
                          surfaces=1)))
    res = _run(net, 2.0, solver, deadline)
    assert _kinds(res) == [("c", "close", 0), ("c", "open", 2)]
    assert res.events[1].time == pytest.approx(_cosine_zero(20.0, 0.2), abs=_time_tol(res))
    np.testing.assert_allclose(res["A.w"], w0, rtol=1e-12)
    np.testing.assert_allclose(res["B.w"], w0, rtol=1e-12)
    np.testing.assert_array_equal(res["c.mode"][res.t > 1.25 + 2e-3], 2.0)


def _breakaway_then_open(JA, JB, T, F0, f, peak):
    """Closed form of two inertias at rest, torque T on A, clutch (Coulomb MU, one surface,
    r_m = RM) with F_n = F0 cos(2 pi f t): stuck, breakaway at t_b, slip until F_n = 0 at
    t_o = 1 / (4 f), then free. Returns t_b, t_o and w_A(t), w_B(t)."""
    omega = 2 * math.pi * f
    lam = T * JB / (JA + JB)  # [N m] held torque (on B) while stuck
    t_b = math.acos(lam / (peak * RM * MU * F0)) / omega
    t_o = 1.0 / (4.0 * f)
    w_c = T * t_b / (JA + JB)
    k = RM * MU * F0 / omega  # [N m s] integral of the sliding torque: k (sin wt - sin wt_b)

    def speeds(t):
        s = np.sin(omega * np.clip(t, t_b, t_o)) - math.sin(omega * t_b)
        tt = np.clip(t, 0.0, None)
        wA = np.where(tt < t_b, T * tt / (JA + JB), w_c + T * (tt - t_b) / JA - k * s / JA)
        wB = np.where(tt < t_b, T * tt / (JA + JB), w_c + k * s / JB)
        return wA, wB

    return t_b, t_o, speeds


@pytest.mark.parametrize("solver", SOLVERS)
def test_stuck_clutch_breaks_away_then_opens_as_its_cosine_force_falls(solver, deadline):
    """Stuck -> breakaway (capacity shrinks below the held torque) -> slipping -> free at
    F_n = 0, then A accelerates freely and B coasts; all closed-form (see _breakaway_then_open)."""
    JA, JB, T, F0, f, peak = 1.0, 1.0, 10.0, 200.0, 0.2, 1.2
    t_b, t_o, speeds = _breakaway_then_open(JA, JB, T, F0, f, peak)
    net = Network((Inertia("A", JA), Inertia("B", JB), TorqueSource("T", "A", T),
                   Clutch("c", "A", "B", Sine(F0, f, phase=math.pi / 2), LinearFriction(MU), RM,
                          surfaces=1, peak=peak)))
    res = _run(net, 2.0, solver, deadline)
    assert _kinds(res) == [("c", "close", 0), ("c", "breakaway", -1), ("c", "open", 2)]
    assert res.events[1].time == pytest.approx(t_b, abs=_time_tol(res))  # 1.17 s
    assert res.events[2].time == pytest.approx(_cosine_zero(F0, f), abs=_time_tol(res))  # 1.25 s
    wA, wB = speeds(res.t)
    # reference: 1e-8 of the speed scale; batch: the breakaway applied up to a step late
    # shifts the speeds by at most the excess relative acceleration then, which is
    # T/JA - (1/JA + 1/JB) * lam / peak < T / JA, times dt; the opening happens with
    # the sliding torque at zero, so it adds no lag of its own
    atol = 1e-8 * float(np.max(wA)) if solver == "reference" else T / JA * res.metadata["dt"]
    np.testing.assert_allclose(res["A.w"], wA, rtol=0, atol=atol)
    np.testing.assert_allclose(res["B.w"], wB, rtol=0, atol=atol)
    free = res.t > t_o + 2e-3
    np.testing.assert_array_equal(res["c.mode"][free], 2.0)
    np.testing.assert_array_equal(res["c.tau"][free], 0.0)


# --- free -> stuck / slipping at closing with equal speeds --------------------------------
@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("force", ["step", "ramp"])
def test_closing_at_equal_speeds_is_one_switch_to_stuck(force, solver, deadline):
    """A and B accelerate alike (T_A / J_A = T_B / J_B = 1 rad/s^2) so their speeds are equal
    when the clutch closes at 0.3 s (a step, or a ramp from F_n = 0: zero capacity holding
    zero torque); at 0.6 s B's torque drops to zero, which the stuck clutch holds
    (J_B T_A / (J_A + J_B) = 0.67 N m << capacity), so both then run at T_A / (J_A + J_B)."""
    JA, JB = 1.0, 2.0
    Fn = Step(500.0, start=0.3) if force == "step" else Ramp(500.0, 0.2, start=0.3)
    net = Network((Inertia("A", JA, w0=5.0), Inertia("B", JB, w0=5.0),
                   TorqueSource("TA", "A", 1.0), TorqueSource("TB", "B", Step(-2.0, offset=2.0, start=0.6)),
                   Clutch("c", "A", "B", Fn, LinearFriction(MU), RM, surfaces=I)))
    res = _run(net, 1.0, solver, deadline)
    assert _kinds(res) == [("c", "close", 0)]
    assert res.events[0].time == pytest.approx(0.3, abs=_time_tol(res))
    t = res.t
    w = np.where(t < 0.6, 5.0 + t, 5.6 + (t - 0.6) / (JA + JB))
    # piecewise-linear speeds, no switch after closing: rounding only on both solvers
    np.testing.assert_allclose(res["A.w"], w, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["B.w"], w, rtol=0, atol=1e-9)


@pytest.mark.parametrize("solver", SOLVERS)
def test_closing_at_equal_speeds_with_zero_capacity_slips_then_sticks(solver, deadline):
    """Equal speeds at closing but different accelerations (a0 = T_B/J_B - T_A/J_A = 2 rad/s^2)
    and F_n = k (t - t_c) from zero: the clutch cannot hold (zero capacity), slips forward
    (w_rel grows), and w_rel = a0 tau - c k tau^2 / 2 (c = i r_m mu (1/J_A + 1/J_B)) returns
    to zero at tau* = 2 a0 / (c k), where the capacity (c k tau* / ...) holds: stuck."""
    JA, JB, TA, TB, k, t_c = 1.0, 1.0, 0.0, 2.0, 1000.0, 0.2  # k [N/s], t_c [s]
    net = Network((Inertia("A", JA), Inertia("B", JB), TorqueSource("TA", "A", TA), TorqueSource("TB", "B", TB),
                   Clutch("c", "A", "B", Ramp(k * 10.0, 10.0, start=t_c), LinearFriction(MU), RM, surfaces=I)))
    # before closing the speeds differ: B accelerates at 2 rad/s^2 from rest. Make them
    # equal at t_c by starting B behind: w_B0 = -a0 t_c
    a0 = TB / JB - TA / JA
    net = Network(tuple(Inertia("B", JB, w0=-a0 * t_c) if getattr(c, "name", "") == "B" else c
                        for c in net.components))
    res = _run(net, 1.0, solver, deadline)
    c = I * RM * MU * (1 / JA + 1 / JB)  # [m/(kg m^2)] relative deceleration per newton of F_n
    tau_star = 2 * a0 / (c * k)  # [s] 0.25 s
    lam = TB * JA / (JA + JB)  # [N m] torque to hold (on B), 1 N m
    assert I * RM * MU * k * tau_star > lam  # capacity at tau* holds it (20 N m)
    assert _kinds(res) == [("c", "close", 1), ("c", "stick", 0)]
    assert res.events[0].time == pytest.approx(t_c, abs=_time_tol(res))
    assert res.events[1].time == pytest.approx(t_c + tau_star, abs=_time_tol(res))
    tau = np.minimum(res.t - t_c, tau_star)  # free before t_c: w_rel = a0 (t - t_c) < 0
    w_rel = a0 * tau - 0.5 * c * k * np.clip(tau, 0.0, None) ** 2
    # reference: 1e-9 rad/s (polynomial in t, located switches); batch: RK4 is exact on
    # this quadratic, the lock-up is applied at the step end after tau*, where w_rel has
    # overshot by at most |dw_rel/dt| dt = a0 dt (dw_rel/dt = -a0 there)
    atol = 1e-9 if solver == "reference" else a0 * res.metadata["dt"]
    np.testing.assert_allclose(res["c.w_rel"], w_rel, rtol=0, atol=atol)


# --- the issue's model file, and with more clutches ----------------------------------------
ISSUE_MODEL = (Path(__file__).resolve().parents[3] / "examples" / "opening_clutch.toml").read_text()

# the issue's model with two more inertias and clutches closing by steps and breaking away
# under the 5 Hz drive; every clutch's force is a cosine or a step that later falls away
THREE_CLUTCHES = ISSUE_MODEL + """\
[components.C]
type = "inertia"
J = 0.5
[components.D]
type = "inertia"
J = 2.0
w0 = "-3 rad/s"
[components.c2]
type = "clutch"
a = "B"
b = "C"
mean_radius = "0.5 m"
surfaces = 2
peak = 1.2
friction = { law = "linear", mu0 = 0.4, gradient = "-0.01 s/m" }
normal_force = { type = "table", times = ["0.2 s", "0.2001 s", "1.6 s", "1.7 s"], values = ["0 N", "15 N", "15 N", "0 N"] }
[components.c3]
type = "brake"
node = "D"
mean_radius = "0.2 m"
surfaces = 2
peak = 1.0
friction = 0.3
normal_force = { type = "step", height = "40 N", start = "0.5 s" }
[components.k]
type = "spring_damper"
a = "C"
b = "D"
stiffness = "40 N*m/rad"
damping = "0.2 N*m*s/rad"
"""


@pytest.mark.parametrize("solver", SOLVERS)
def test_the_issue_model_runs_to_the_end_with_the_clutch_free_after_it_opens(tmp_path, solver, deadline):
    from judderlab.drivetrain.modelfile import load_model

    path = tmp_path / "issue14.toml"
    path.write_text(ISSUE_MODEL)
    model = load_model(path)
    res = _run(model.network, model.t_end, solver, deadline, model.output_interval)
    assert res.events[-1].kind == "open"
    assert res.events[-1].time == pytest.approx(_cosine_zero(20.0, 0.2), abs=_time_tol(res))
    free = res.t > 1.25 + 2e-3
    np.testing.assert_array_equal(res["c.mode"][free], 2.0)
    # free: B coasts, A follows the drive, w_A(t) = w_A(t1) + (cos(w t1) - cos(w t)) 10 / (2 pi 5)
    t1 = res.t[free][0]
    np.testing.assert_allclose(res["B.w"][free], res["B.w"][free][0], rtol=1e-12)
    om = 2 * math.pi * 5.0
    wA = res["A.w"][free][0] + (np.cos(om * t1) - np.cos(om * res.t[free])) * 10.0 / om
    # reference: rtol 1e-10 integration; batch: RK4 on a 5 Hz sine at 1 ms, (om dt)^4 / 120 * om
    np.testing.assert_allclose(res["A.w"][free], wA, rtol=0, atol=1e-8)


def test_the_issue_model_with_three_clutches_runs_on_the_reference_solver(tmp_path, deadline):
    """Several clutches and a brake: stick, breakaway, reverse and open of c while c2 and c3
    switch too; runs to 2 s, c free after 1.25 s, c2 after 1.7 s, and the modes agree with
    the batch kernel's (times within the kernel's 2 dt)."""
    from judderlab.drivetrain.modelfile import load_model

    path = tmp_path / "issue14_three.toml"
    path.write_text(THREE_CLUTCHES)
    model = load_model(path)
    ref = _run(model.network, model.t_end, "reference", deadline, model.output_interval)
    bat = _run(model.network, model.t_end, "batch", deadline, model.output_interval)
    # opened where F_n falls to FORCE_ATOL: the cosine's zero less 4e-8 s, the table's end
    # (150 N/s) less 7e-9 s
    for name, t_open in (("c", _cosine_zero(20.0, 0.2)), ("c2", 1.7 - FORCE_ATOL / 150.0)):
        opened = ref.events_of(name, "open")
        assert len(opened) == 1 and opened[0].time == pytest.approx(t_open, abs=1e-9)
        np.testing.assert_array_equal(ref[f"{name}.mode"][ref.t > t_open + 2e-3], 2.0)
    kinds = {e.kind for e in ref.events}
    assert {"close", "stick", "breakaway", "open"} <= kinds
    assert [(e.component, e.kind, e.mode) for e in bat.events] == _kinds(ref)
    # the kernel switches at step ends: 2 dt allows for one switch following another in a step
    np.testing.assert_allclose([e.time for e in bat.events], [e.time for e in ref.events],
                               rtol=0, atol=2 * bat.metadata["dt"])


@pytest.mark.parametrize("solver", SOLVERS)
def test_closing_at_t0_at_equal_speeds_that_cannot_hold_is_one_close(solver, deadline):
    """Both at rest, T on A beyond what the clutch holds (T J_B / (J_A + J_B) = 25 N m > 16 N m):
    one 'close' at t = 0 to backward slip (w_rel = w_B - w_A < 0), then
    w_rel = -(T / J_A - Tf (1/J_A + 1/J_B)) t, Tf = i F r_m mu."""
    JA, JB, T, F = 1.0, 1.0, 50.0, 200.0
    Tf = I * F * RM * MU  # 16 N m
    net = Network((Inertia("A", JA), Inertia("B", JB), TorqueSource("T", "A", T),
                   Clutch("c", "A", "B", F, LinearFriction(MU), RM, surfaces=I)))
    res = _run(net, 0.5, solver, deadline)
    assert _kinds(res) == [("c", "close", -1)]
    assert res.events[0].time == 0.0
    # constant accelerations: exact to rounding on both solvers (RK4 is exact on them)
    np.testing.assert_allclose(res["c.w_rel"], -(T / JA - Tf * (1 / JA + 1 / JB)) * res.t, rtol=1e-12, atol=1e-12)
