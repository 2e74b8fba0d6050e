"""A batch over parameters that share a compiled entry gets each member's own floats.

``simulate_batch(network, parameters)`` stacks the floats as the base's plus each
parameter's own affine change (drivetrain.simulate._affine_probe). That sum is exact only
when no compiled entry couples two parameters; a clutch's i r_m is the product of its
surfaces and mean radius, so moving both from the base adds (s - s0)(r - r0) that the
sum misses. The reference here is every member compiled whole (compile_network of the
member's own network), which shares no code with the stacking; floats must agree to
1e-12 relative (a few ulps of the compiled arithmetic: the stacking adds differences).
"""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.bench.preset import bench_network
from judderlab.drivetrain.network import compile_network, with_parameters
from judderlab.drivetrain.simulate import _affine_floats, _batch_members
from judderlab.friction.laws import LinearFriction

NET = bench_network(LinearFriction(0.45, -0.004))


def _members_match(values):
    _, floats, B = _batch_members(NET, values)
    for i in range(B):
        whole = compile_network(with_parameters(NET, {k: float(v[i]) for k, v in values.items()})).floats
        for k in whole:
            np.testing.assert_allclose(floats[k][..., i], whole[k], rtol=1e-12, atol=1e-15, err_msg=f"{k}, member {i}")


def test_surfaces_and_mean_radius_both_moved_from_the_base():
    # the reviewer's case: the member with the most parameters off member 0 has only one off
    # the base, so a superposition check at that member alone passes; member 0 is wrong
    _members_match({"clutch.surfaces": np.array([1.0, 2.0]), "clutch.mean_radius": np.array([0.08, 0.08])})


def test_a_grid_of_coupled_and_uncoupled_parameters():
    rng = np.random.default_rng(5)
    B = 12
    _members_match({
        "clutch.mean_radius": rng.uniform(0.07, 0.1, B),
        "clutch.surfaces": rng.choice([1.0, 2.0, 4.0], B),
        "disc.J": rng.uniform(0.01, 0.03, B),
        "brake.damping": rng.uniform(0.05, 0.5, B),
    })


def test_coupled_pair_moved_together_only_in_some_members():
    # no member moves one of them alone, and the member farthest from member 0 moves a third
    values = {"clutch.surfaces": np.array([2.0, 1.0, 2.0, 2.0]),
              "clutch.mean_radius": np.array([0.0845, 0.09, 0.0845, 0.0845]),
              "brake.damping": np.array([0.1, 0.1, 0.3, 0.5])}
    _members_match(values)


@pytest.mark.parametrize("values", [
    {"brake.damping": np.linspace(0.05, 0.5, 6), "clutch.friction.gradient": np.linspace(-0.01, 0.01, 6)},
    {"brake.damping": np.linspace(0.05, 0.5, 6)},
])
def test_uncoupled_parameters_still_take_the_stacked_path(values):
    # the cheap path stays in use where it is exact (a map's damping x gradient grid)
    assert _affine_floats(NET, values, 6) is not None
    _members_match(values)
