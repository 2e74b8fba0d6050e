"""Every scatter draw of a law gives a law of one structure, so a batch of launches compiles
as one topology: a constant polynomial ``(c0,)`` stayed ``(c0,)`` at a draw of (0, 0) and
became ``(c0 + d, g)`` at any other, and a launch-mc chunk holding both failed
(compile_variants: "a different topology")."""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.friction import scatter_law
from judderlab.friction.dynamic import DahlFriction, LuGreFriction
from judderlab.friction.laws import LinearFriction, PolynomialFriction, StribeckFriction, TableFriction
from judderlab.friction.registry import spec_of

LAWS = {
    "linear": LinearFriction(0.43, -0.0015),
    "constant": PolynomialFriction((0.4,)),
    "polynomial": PolynomialFriction((0.4, -0.01, 0.001)),
    "stribeck": StribeckFriction(0.38, 0.45, 0.5),
    "table": TableFriction((0.0, 1.0, 5.0), (0.45, 0.42, 0.40)),
    "lugre": LuGreFriction(1e5, 300.0, 0.01, 0.38, 0.45, 0.5),
    "dahl": DahlFriction(1e5, 0.4),
}
DRAWS = [(0.0, 0.0), (0.01, 0.0), (0.0, 0.002), (-0.01, 0.001)]


def _size(law) -> int:
    return len(spec_of(law).kernel_params(law))


@pytest.mark.parametrize("name", sorted(LAWS))
def test_every_draw_gives_one_kernel_structure(name):
    law = LAWS[name]
    draws = DRAWS if name != "dahl" else [(0.0, 0.0), (0.01, 0.0)]  # Dahl takes no gradient
    laws = [scatter_law(law, a, b) for a, b in draws]
    assert len({(type(x), _size(x)) for x in laws}) == 1


@pytest.mark.parametrize("name", sorted(set(LAWS) - {"constant"}))
def test_zero_scatter_is_the_law_itself_when_it_keeps_the_structure(name):
    assert scatter_law(LAWS[name], 0.0, 0.0) is LAWS[name]


def test_a_constant_law_at_zero_scatter_is_the_same_constant():
    law = scatter_law(PolynomialFriction((0.4,)), 0.0, 0.0)
    assert law.coefficients == (0.4, 0.0)
    v = np.array([0.0, 0.1, 4.4, 30.0])
    assert np.array_equal(law.mu(v), np.full(4, 0.4)) and np.array_equal(law.dmu_dv(v), np.zeros(4))


def test_a_launch_chunk_of_a_constant_law_with_a_zero_draw_runs():
    """The (0, 0) member rates as the constant law alone does, and the chunk as the same
    constant written as a linear law with zero gradient (the same mu to the bit: the extra
    coefficient adds 0 * v); 1e-10 relative is the rating's own reproducibility between a
    batch and single launches (launch_ratings)."""
    from judderlab.friction.laws import LinearFriction
    from judderlab.programme.montecarlo import _LaunchChunk, compute_launch_chunk
    from judderlab.vehicle.preset import c180

    def chunk(law, dm, dg):
        payload = _LaunchChunk(law, c180(), None, None, np.array(dm, float), np.array(dg, float), (),
                               np.zeros((len(dm), 0)))
        return compute_launch_chunk(payload)

    dm, dg = [0.0, 0.01, 0.0], [0.0, 0.0, 0.002]
    got = chunk(PolynomialFriction((0.4,)), dm, dg)
    alone = chunk(PolynomialFriction((0.4,)), [0.0], [0.0])
    linear = chunk(LinearFriction(0.4, 0.0), dm, dg)
    assert list(got["status"]) == ["ok"] * 3
    np.testing.assert_allclose(got["amplitude_ms2"][0], alone["amplitude_ms2"][0], rtol=1e-10)
    np.testing.assert_allclose(got["amplitude_ms2"], linear["amplitude_ms2"], rtol=1e-10)
    assert got["amplitude_ms2"][1] != got["amplitude_ms2"][0]  # the draws did scatter the law
