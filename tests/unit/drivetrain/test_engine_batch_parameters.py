"""Batch parameters by dotted path: validation, coupled constraints, fast path = slow path."""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.drivetrain import (Clutch, Constant, Damper, Inertia, Network, Ramp, SpeedSource, SpringDamper,
                                  simulate_batch, with_parameters)
from judderlab.errors import ModelError
from judderlab.friction import LinearFriction, TableFriction


def _bench(law):
    return Network([SpeedSource("motor", "motor", Constant(52.0)), Inertia("disc", 0.035),
                    SpringDamper("bar", "disc", "ground", stiffness=100.0), Damper("brake", "disc", 0.231),
                    Clutch("clutch", "motor", "disc", Ramp(1800.0, 0.1), law, 0.0845, 2)])


def test_coupled_table_speeds_are_set_together():
    net = _bench(TableFriction((0.0, 2.0, 7.0), (0.45, 0.44, 0.43)))
    # member 1 moves both breakpoints: (0, 8, 9) is increasing, though (0, 8, 7) is not
    res = simulate_batch(net, {"clutch.friction.speeds.1": [2.0, 8.0], "clutch.friction.speeds.2": [7.0, 9.0]},
                         t_end=0.01)
    assert res.status == ["ok", "ok"]


def test_an_invalid_member_is_named():
    net = _bench(LinearFriction(0.5, -0.003))
    with pytest.raises(ModelError, match="batch member 1") as err:
        simulate_batch(net, {"disc.J": [0.03, -1.0]}, t_end=0.01)
    assert err.value.field == "disc.J"
    with pytest.raises(ModelError, match="batch member 2: expected a finite value"):
        simulate_batch(net, {"disc.J": [0.03, 0.04, np.nan]}, t_end=0.01)


def test_affine_fast_path_equals_compiling_every_member():
    """The probed affine map must give the kernel the same parameters as compiling each
    member's network, up to the rounding of a + slope * (v - a) (a few ulps), so the runs
    agree to 1e-13 -- far below any integrator error."""
    net = _bench(LinearFriction(0.5, -0.003))
    rng = np.random.default_rng(7)
    params = {"brake.damping": rng.uniform(0.03, 0.3, 6), "clutch.friction.gradient": rng.uniform(-0.01, 0.01, 6),
              "disc.J": rng.uniform(0.02, 0.05, 6), "clutch.mean_radius": rng.uniform(0.07, 0.09, 6)}
    fast = simulate_batch(net, params, t_end=0.5, output_interval=1e-3)
    members = [with_parameters(net, {k: float(v[i]) for k, v in params.items()}) for i in range(6)]
    slow = simulate_batch(members, t_end=0.5, output_interval=1e-3)
    for name in ("disc.phi", "disc.w", "clutch.tau", "clutch.v"):
        np.testing.assert_allclose(fast.column(name), slow.column(name), rtol=1e-13, atol=1e-13)
