"""Numerics never fail silently: a diverging run stops with status "diverged" and a message.

Two independent ways to diverge:

* physical: the judder bench in pure slip with a strongly falling friction law. The
  linearised damping is C + i F r_m^2 mu' (docs/thesis.md, the judder bench); with mu' = -0.01 s/m,
  F = 1800 N, r_m = 0.0845 m it is 0.033 - 0.257 < 0, so the oscillation grows like
  exp(sigma t), sigma = -(C + i F r_m^2 mu') / (2 J) ~ 3.2 1/s, until the speed limit;
* numerical: classical RK4 forced to a step far outside its stability region
  (omega dt = 5.3 > 2.83) on an undamped stiff spring.

In both the result must say "diverged", carry a message naming the time, and hold only
finite numbers up to where the integration stopped.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.drivetrain import Clutch, Inertia, Network, SpeedSource, SpringDamper, simulate, simulate_batch
from judderlab.friction import LinearFriction

J, K, C = 0.035, 100.0, 0.033  # bench disc, bar, lowest machine damping (thesis §5.2)
RM, F = 0.0845, 1800.0
W_MOTOR = 400.0  # [rad/s] fast enough that the disc never catches the motor below the limit
SPEED_LIMIT = 300.0  # [rad/s]


def _unstable_bench(gradient=-0.01):
    # mu0 chosen so that mu stays >= 0.2 over the whole sliding-speed range reached
    mu0 = 0.2 + abs(gradient) * RM * (W_MOTOR + SPEED_LIMIT)
    return Network((SpeedSource("motor", "motor", W_MOTOR),
                    Clutch("clutch", "motor", "disc", F, LinearFriction(mu0, gradient), RM),
                    Inertia("disc", J),
                    SpringDamper("bar", "ground", "disc", stiffness=K, damping=C)))


def _all_finite(res):
    return all(np.all(np.isfinite(v)) for v in res.columns.values())


@pytest.mark.parametrize("solver", ["reference", "batch"])
def test_negative_effective_damping_ends_as_diverged(solver):
    res = simulate(_unstable_bench(), t_end=5.0, output_interval=1e-3, solver=solver, speed_limit=SPEED_LIMIT)
    assert res.status == "diverged"
    assert not res.ok
    assert "300" in res.message and "t = " in res.message  # says which limit and when
    assert _all_finite(res)
    assert len(res.t) > 10 and res.t[-1] < 5.0  # stopped early, but kept the valid part
    assert np.max(np.abs(res["disc.w"])) <= SPEED_LIMIT
    # the speed really was running away: the last stored speed is near the limit (within
    # one output interval of growth at <= 300 rad/s * omega_n ~ 1.6e4 rad/s^2 * 1 ms)
    assert np.max(np.abs(res["disc.w"])) > SPEED_LIMIT - 20.0


def test_both_solvers_diverge_at_the_same_time():
    ref = simulate(_unstable_bench(), t_end=5.0, output_interval=1e-3, solver="reference", speed_limit=SPEED_LIMIT)
    bat = simulate(_unstable_bench(), t_end=5.0, output_interval=1e-3, solver="batch", speed_limit=SPEED_LIMIT)
    # the kernel checks the limit at step ends (dt = 1 ms), so its stop can be one step
    # later than the located crossing; and the trajectories agree well before that
    # (smooth pure-slip dynamics, RK4 at omega dt = 0.053): 2 steps is the tolerance.
    assert bat.t[-1] == pytest.approx(ref.t[-1], abs=2e-3)
    n = min(len(ref.t), len(bat.t))
    np.testing.assert_allclose(bat["disc.w"][:n], ref["disc.w"][:n], rtol=0, atol=1e-3 * SPEED_LIMIT)


def test_rk4_beyond_its_stability_limit_is_reported_not_returned_as_numbers():
    stiff = Network((Inertia("disc", J, phi0=0.1), SpringDamper("bar", "ground", "disc", stiffness=1e6)))
    omega = math.sqrt(1e6 / J)
    dt = 1e-3
    assert omega * dt > 2.83  # outside RK4's stability interval on the imaginary axis
    res = simulate(stiff, t_end=1.0, output_interval=1e-3, solver="batch", dt=dt)
    assert res.status == "diverged"
    assert "t = " in res.message
    assert _all_finite(res)
    assert res.t[-1] < 1.0


def test_a_diverging_member_does_not_disturb_the_rest_of_its_batch():
    stable = _unstable_bench(gradient=+0.003)  # mu' > 0: effective damping > C, decays
    batch = simulate_batch([stable, _unstable_bench(), stable], t_end=2.0, output_interval=1e-3,
                           speed_limit=SPEED_LIMIT)
    assert batch.status == ["ok", "diverged", "ok"]
    solo = simulate(stable, t_end=2.0, output_interval=1e-3, solver="batch", speed_limit=SPEED_LIMIT)
    for i in (0, 2):
        member = batch[i]
        assert member.ok
        assert len(member.t) == len(solo.t)
        # same arithmetic per member in lockstep: identical to the last bit
        for name, col in solo.columns.items():
            np.testing.assert_array_equal(member[name], col, err_msg=name)
    assert _all_finite(batch[1]) and batch[1].t[-1] < 2.0
    # the batch column view must not leak garbage past a member's stop either
    w = batch.column("disc.w")
    assert np.all(np.isfinite(w))
