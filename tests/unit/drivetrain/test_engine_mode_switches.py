"""Mode switches as events: closing, opening, reversal, and the stuck invariant.

Each scenario has a closed form; event times are compared with abs 1e-9 s for the
reference (located roots of functions that are linear in t here) and one kernel step dt
(plus rounding of t = n dt) for the batch kernel, its documented contract.
"""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.drivetrain import Brake, Clutch, Inertia, Network, Ramp, SpeedSource, Table, TorqueSource, simulate
from judderlab.friction import LinearFriction

RM, I = 0.1, 2  # [m], [-]


def _time_tol(res):
    return 1e-9 if res.metadata["solver"] == "reference" else res.metadata["dt"] * (1 + 1e-9)


def _kinds(res):
    return [(e.component, e.kind, e.mode) for e in res.events]


@pytest.mark.parametrize("solver", ["reference", "batch"])
def test_sliding_clutch_reverses_when_the_load_exceeds_its_capacity(solver):
    """Inertia spinning forward against a brake and a larger opposing torque: w passes
    through zero and the brake cannot hold it (load > static capacity), so it reverses."""
    J, w0, F, mu = 0.4, 20.0, 500.0, 0.3
    T_f = I * F * RM * mu  # [N*m] 30 N*m sliding (= static, peak 1, constant mu)
    T_load = 45.0  # [N*m] > T_f
    net = Network((Inertia("J", J, w0=w0), Brake("brake", "J", F, LinearFriction(mu), RM, surfaces=I),
                   TorqueSource("load", "J", -T_load)))
    res = simulate(net, t_end=1.0, output_interval=1e-3, solver=solver)
    assert res.status == "ok", res.message
    t0 = J * w0 / (T_load + T_f)  # [s] zero crossing, decelerating at (T_load + T_f)/J
    assert _kinds(res) == [("brake", "close", 1), ("brake", "reverse", -1)]
    assert res.events[1].time == pytest.approx(t0, abs=_time_tol(res))
    # closed form: w = w0 - (T_load + T_f) t / J before, -(T_load - T_f)(t - t0)/J after
    expected = np.where(res.t < t0, w0 - (T_load + T_f) / J * res.t, -(T_load - T_f) / J * (res.t - t0))
    # reference: piecewise-linear w, located switch: rounding only (1e-9 of w0).
    # batch: the reversal is applied at the step end/start after t0, so w lags by at most
    # the change of acceleration (2 T_f / J) times dt.
    atol = 1e-9 * w0 if solver == "reference" else 2 * T_f / J * res.metadata["dt"]
    np.testing.assert_allclose(res["J.w"], expected, rtol=0, atol=atol)
    assert not np.any(res["brake.mode"] == 0)  # never stuck at an output time


@pytest.mark.parametrize("solver", ["reference", "batch"])
def test_clutch_opens_when_the_normal_force_reaches_zero(solver):
    """Speed source -> clutch -> inertia; the clamp load ramps to zero at 0.35 s: the
    inertia accelerates while the clutch slips, then coasts at constant speed."""
    J, F0, mu, w_m = 0.2, 400.0, 0.3, 200.0
    force = Table((0.0, 0.25, 0.35), (F0, F0, 0.0))
    net = Network((SpeedSource("motor", "motor", w_m), Clutch("clutch", "motor", "J", force, LinearFriction(mu), RM),
                   Inertia("J", J)))
    res = simulate(net, t_end=0.6, output_interval=1e-3, solver=solver)
    assert res.status == "ok", res.message
    assert _kinds(res) == [("clutch", "close", -1), ("clutch", "open", 2)]
    assert res.events[1].time == pytest.approx(0.35, abs=_time_tol(res))
    # speed gained: integral of i F(t) r_m mu / J = i r_m mu / J * (F0 * 0.25 + F0 * 0.1 / 2)
    w_end = I * RM * mu / J * (F0 * 0.25 + F0 * 0.05)
    free = res.t > 0.35 + 2e-3
    # reference rtol 1e-10 -> 1e-8 relative; batch: RK4 is exact on the piecewise-linear
    # load except in the step containing the force corner, where F is continuous: 1e-6.
    np.testing.assert_allclose(res["J.w"][free], w_end, rtol=1e-8 if solver == "reference" else 1e-6)
    np.testing.assert_array_equal(res["clutch.mode"][free], 2.0)
    np.testing.assert_array_equal(res["clutch.tau"][free], 0.0)




@pytest.mark.parametrize("solver", [
    "reference",
    "batch",
])
def test_closing_at_zero_slip_is_one_event(solver):
    net = Network((Inertia("J", 0.5), Brake("brake", "J", 1000.0, LinearFriction(0.4), RM),
                   TorqueSource("T", "J", 10.0)))  # 10 N*m << 80 N*m capacity: stays stuck
    res = simulate(net, t_end=0.1, output_interval=1e-3, solver=solver)
    assert res.status == "ok", res.message
    assert _kinds(res) == [("brake", "close", 0)]
    assert res.events[0].time == 0.0
    np.testing.assert_array_equal(res["J.w"], 0.0)




@pytest.mark.parametrize("solver", [
    "reference",
    "batch",
])
def test_stuck_clutch_follows_a_ramped_speed_source_exactly(solver):
    """Motor ramps 0 -> 100 rad/s in 0.5 s; the clutch (capacity 400 N*m >> the 40 N*m
    needed) is stuck from t = 0, so the flywheel follows the ramp exactly."""
    net = Network((SpeedSource("motor", "motor", Ramp(100.0, 0.5)),
                   Clutch("clutch", "motor", "fly", 5000.0, LinearFriction(0.4), RM),
                   Inertia("fly", 0.2)))
    res = simulate(net, t_end=1.0, output_interval=1e-3, solver=solver)
    assert res.status == "ok", res.message
    np.testing.assert_array_equal(res["clutch.mode"], 0.0)
    expected = 100.0 * np.clip(res.t / 0.5, 0.0, 1.0)
    # both solvers integrate a piecewise-linear speed: exact to rounding (1e-9 of 100 rad/s)
    np.testing.assert_allclose(res["fly.w"], expected, rtol=0, atol=1e-7)
    np.testing.assert_allclose(res["clutch.w_rel"], 0.0, atol=1e-7)


@pytest.mark.parametrize("solver", ["reference", "batch"])
def test_step_normal_force_on_a_segment_end_closes_the_clutch(solver):
    """A Step on a breakpoint: the force event is located a rounding error before the jump.

    Closed form: the clutch closes at 0.5 s and accelerates J = 1 kg*m^2 at
    i F r_m mu / J = 2 * 100 * 0.1 * 0.4 = 8 rad/s^2, so w(1 s) = 4 rad/s. The slip never
    ends (motor at 100 rad/s), so the only error is the integrator's: 1e-9 relative for
    the reference (rtol 1e-10), and RK4 is exact for constant acceleration (1e-12).
    """
    from judderlab.drivetrain import Step

    net = Network((SpeedSource("motor", "motor", 100.0), Inertia("J", 1.0),
                   Clutch("clutch", "motor", "J", Step(100.0, start=0.5), LinearFriction(0.4), 0.1)))
    res = simulate(net, t_end=1.0, output_interval=1e-3, solver=solver)
    assert res.status == "ok", res.message
    assert [(e.kind, e.mode) for e in res.events] == [("close", -1)]
    assert res.events[0].time == pytest.approx(0.5, abs=1e-12)
    assert res["J.w"][-1] == pytest.approx(4.0, rel=1e-9)
