"""launch-mc's scatter names (``LaunchScatter.relative``): a derived quantity of the vehicle
(a property such as ``mean_radius``) or a parameter that is not a number (``name``,
``tyre_road_contact``) is refused with a ModelError naming it, before any launch runs
(they raised TypeError from inside the chunk: VehicleParameters.__init__() got an
unexpected keyword argument, can't multiply sequence by non-int of type 'float')."""

import pytest

from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction
from judderlab.programme import montecarlo as mc
from judderlab.vehicle.launch import LaunchScenario


@pytest.mark.parametrize("name, message", [("mean_radius", "derived from the vehicle's parameters"),
                                           ("grade_torque", "derived from the vehicle's parameters"),
                                           ("name", "is not a number"),
                                           ("tyre_road_contact", "is not a number"),
                                           ("nowhere", "has no parameter")])
def test_a_scatter_name_that_is_not_a_numeric_parameter_is_refused(name, message):
    with pytest.raises(ModelError, match=message) as err:
        mc.vehicle_monte_carlo(LinearFriction(0.43, -0.0015), 2, scenario=LaunchScenario(t_end=0.2),
                               scatter=mc.LaunchScatter(relative=((name, 0.05),)))
    assert err.value.field == f"scatter.relative.{name}"
