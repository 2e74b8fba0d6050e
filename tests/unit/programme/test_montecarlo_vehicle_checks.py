"""A launch Monte Carlo validates every scattered vehicle it cannot bound at its extremes.

The chunk's launch vehicles are copied without validation only when every scattered
value is one the launch variants rebuild (clamp load, dampings, mass), each bounded on its
own, so that the chunk's smallest and largest values cover every launch. A value that
enters a check coupling two fields (the facing's inner radius must stay below its outer
radius) is validated per launch: a scatter that crosses the two must raise the same
ModelError as VehicleParameters.replace.
"""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction
from judderlab.programme.montecarlo import LaunchScatter, _chunk_cases, _LaunchChunk
from judderlab.vehicle import c180
from judderlab.vehicle.scenario import LaunchScenario


def _payload(names, factors):
    n = factors.shape[0]
    return _LaunchChunk(law=LinearFriction(0.43, -0.0015), vehicle=c180(), scenario=LaunchScenario(), dt=None,
                        d_mu0=np.zeros(n), d_gradient=np.zeros(n), names=tuple(names), factors=factors)


def test_crossed_facing_radii_are_refused_per_launch():
    v = c180()
    ratio = v.facing_outer_radius / v.facing_inner_radius
    # launch 1: inner radius raised above the outer one; the chunk's extremes taken field by
    # field (inner max with outer max, inner min with outer min) are both valid
    factors = np.array([[1.0, 1.0], [ratio * 1.05, 1.0], [1.0, 1.3], [0.9, 0.9]])
    with pytest.raises(ModelError) as err:
        _chunk_cases(_payload(("facing_inner_radius", "facing_outer_radius"), factors))
    with pytest.raises(ModelError) as direct:
        v.replace(facing_inner_radius=v.facing_inner_radius * ratio * 1.05)
    assert err.value.field == direct.value.field


def test_bounded_values_are_copied_with_their_factors():
    v = c180()
    factors = np.array([[1.0, 1.0], [1.1, 0.9], [0.95, 1.2]])
    cases = _chunk_cases(_payload(("clamp_load", "vehicle_mass"), factors))
    for case, (fc, fm) in zip(cases, factors):
        assert case.vehicle.clamp_load == v.clamp_load * fc
        assert case.vehicle.vehicle_mass == v.vehicle_mass * fm


def test_the_default_scatter_is_bounded():
    from judderlab.vehicle.preset import VARIANT_PARAMETERS

    assert all(name in VARIANT_PARAMETERS for name, _ in LaunchScatter().relative)
