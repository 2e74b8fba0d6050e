"""The reference integrator clamps a static law's mu at zero, as the batch kernel does.

A brake holds a disc (J = 1 kg m^2) driven by 50 N*m; the brake's linear law
mu = 0.3 - 0.05 v (r_m = 0.1 m, F_n = 500 N, one surface) falls through zero at
v = 6 m/s (w = 60 rad/s). While mu > 0 the disc obeys J dw/dt = 50 - 50 mu = 35 + 0.25 w,
so w(t) = 140 (exp(t / 4) - 1) reaches 60 rad/s at t1 = 4 ln(10/7) = 1.4267 s; from there
the clamped brake gives no torque and w = 60 + 50 (t - t1). Unclamped, the brake would
push the disc forward (mu = -0.14 at the end) and it would run away exponentially.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.drivetrain import Brake, Inertia, Network, TorqueSource, simulate
from judderlab.drivetrain.signals import Constant
from judderlab.friction import LinearFriction

T1 = 4.0 * math.log(10.0 / 7.0)  # [s] mu reaches zero
T_END = 2.0


def _net(law=LinearFriction(0.3, -0.05)):
    return Network((Inertia("disc", 1.0), TorqueSource("drive", "disc", Constant(50.0)),
                    Brake("b", "disc", Constant(500.0), law, 0.1, surfaces=1)))


def _exact(t):
    return np.where(t < T1, 140.0 * (np.exp(t / 4.0) - 1.0), 60.0 + 50.0 * (t - T1))


@pytest.fixture(scope="module")
def runs():
    return {s: simulate(_net(), t_end=T_END, output_interval=1e-3, solver=s) for s in ("reference", "batch")}


def test_reference_clamps_mu_at_zero_as_the_closed_form(runs):
    ref = runs["reference"]
    assert ref.status == "ok", ref.message
    # DOP853 at rtol = atol = 1e-10 on speeds up to 89 rad/s: 1e-7 rad/s leaves a factor
    # ~10 over its global error (the kink at t1 is inside a step: the clamp is not an event)
    np.testing.assert_allclose(ref["disc.w"], _exact(ref.t), rtol=0, atol=1e-7)
    past = ref["b.v"] > 6.0 + 1e-9
    assert past.sum() > 500  # ~0.57 s of the run is beyond the zero of mu
    np.testing.assert_array_equal(ref["b.tau"][past], 0.0)
    # the lowest mu is at the end: v = 0.1 * w(2 s) = 8.87 m/s, mu = 0.3 - 0.05 v = -0.1436
    low = 0.3 - 0.05 * 0.1 * float(_exact(np.array([T_END]))[0])
    assert ref.warnings == [f"clutch b: its friction law gave mu down to {low:.3g} at the sliding speeds reached; "
                            "mu was clamped at 0 there"]


def test_reference_and_batch_agree_on_the_clamp(runs):
    ref, bat = runs["reference"], runs["batch"]
    assert bat.status == "ok", bat.message
    # RK4 at dt = 1 ms: the kink of mu at t1 inside a step costs O(dt^2 * d(torque)/dt)
    # ~ 1e-6 .. 1e-5 rad/s; away from it RK4's error is ~(dt/4 s)^4 w, negligible. 1e-4 rad/s
    # (1e-6 of the final speed) bounds that with a factor ~10
    np.testing.assert_allclose(bat["disc.w"], ref["disc.w"], rtol=0, atol=1e-4)
    np.testing.assert_allclose(bat["b.tau"], ref["b.tau"], rtol=0, atol=1e-4)
    # both warn with the same clutch and lowest mu (3 significant digits)
    assert bat.warnings == ref.warnings


def test_no_warning_while_the_law_stays_positive():
    res = simulate(_net(LinearFriction(0.3, -0.001)), t_end=0.5, output_interval=1e-3, solver="reference")
    assert res.status == "ok" and res.warnings == []
