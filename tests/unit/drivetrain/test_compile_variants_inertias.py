"""compile_variants writes a changed inertia wherever compile_network puts it.

An inertia on a node a speed source drives is not a degree of freedom: its J goes to the
kinematic masses ``Mk`` (its inertial torque counts in the source's work), not to ``M``.
The reference is each network compiled whole; the floats must be equal to the bit (the
same sums in the same order).
"""

from __future__ import annotations

import numpy as np

from judderlab.drivetrain import Clutch, Inertia, Network, Ramp, SpeedSource, simulate_batch
from judderlab.drivetrain.network import compile_network, compile_variants, with_parameters
from judderlab.friction import LinearFriction

NET = Network([
    SpeedSource("drive", "motor", Ramp(100.0, 1.0)),
    Inertia("motor", J=1.0),
    Inertia("flywheel", J=2.0),
    Clutch("clutch", "motor", "flywheel", Ramp(1800.0, 0.05), LinearFriction(0.35, -0.003), mean_radius=0.0846),
])


def test_a_driven_inertias_J_reaches_Mk():
    members = [NET, with_parameters(NET, {"motor.J": 3.0}), with_parameters(NET, {"motor.J": 3.0, "flywheel.J": 2.5})]
    _, stacked, B = compile_variants(members)
    assert B == 3
    for b, net in enumerate(members):
        whole = compile_network(net).floats
        for k, v in whole.items():
            np.testing.assert_array_equal(stacked[k][..., b], v, err_msg=f"{k}, member {b}")


def test_the_source_work_of_a_batch_is_each_members_own():
    b = with_parameters(NET, {"motor.J": 3.0})
    both = simulate_batch([NET, b], t_end=0.5, output_interval=0.01, outputs=["W_sources"], energy=True)
    alone = simulate_batch([b], t_end=0.5, output_interval=0.01, outputs=["W_sources"], energy=True)
    np.testing.assert_array_equal(both.column("W_sources")[1], alone.column("W_sources")[0])
