"""C180 launch: linear critical gradient against the time-domain onset (within 10 %).

The linear analysis (judderlab.analysis.presets.analysis_options("c180"): the clutch
during the held part B of the pedal release, the car rolling) gives mu'_crit of the first
oscillating driveline mode (~10.8 Hz). Independently, the full launch (engine on constant
torque, pedal release, parking brake, road load) is simulated over gradients around it
and the growth of the disc-damper torque's oscillation measured over whole periods of
0.5-1.3 s, while every member still slips. The zero crossing of the measured growth must
lie within the issue's 10 % of mu'_crit; observed within about 2 %.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("judderlab.vehicle.preset")

from judderlab.analysis import critical_slope
from judderlab.vehicle.stability import analysis_options, preset_network
from judderlab.analysis.timedomain import simulate_growth


def test_c180_linear_critical_gradient_matches_time_domain_onset():
    net = preset_network("c180")
    res = critical_slope(net, **analysis_options("c180"))
    crit = res.critical_slope
    assert crit < 0 and 8.0 < res.critical_mode.frequency_hz < 12.0  # Albers & Herbst's band
    factors = np.array([0.0, 0.5, 0.8, 0.9, 1.1, 1.2, 1.5, 2.0])
    s = crit * factors
    est = simulate_growth(net, {"clutch.friction.gradient": s}, column="disc_damper.tau",
                          period=1.0 / res.critical_mode.frequency_hz, window=(0.5, 1.3), t_end=1.35,
                          clutch="clutch")
    assert est.status == ["ok"] * s.size, est.status  # still slipping: no stick-slip in the window
    g = est.growth
    assert np.all(g[factors < 1] < 0) and np.all(g[factors > 1] > 0), g
    k = int(np.flatnonzero(np.diff(np.sign(g)) != 0)[0])
    onset = s[k] - g[k] * (s[k + 1] - s[k]) / (g[k + 1] - g[k])
    assert onset == pytest.approx(crit, rel=0.10)


def test_c180_map_verdicts_agree_with_the_linear_analysis():
    from judderlab.analysis.maps import parameter_map, parse_axis
    from judderlab.vehicle.stability import map_preset

    p = map_preset("c180")
    # slopes 2.5x and more away from mu'_crit ~ -0.00023 s/m on either side: the
    # verdicts of the launch simulation and the linear analysis must agree everywhere
    res = parameter_map(p, parse_axis("damper_stiffness=200:1400:3", p.axes),
                        parse_axis("slope=-0.0015:0.0015:4", p.axes, "--y"))
    assert (res.status == "ok").all()
    np.testing.assert_array_equal(np.sign(res.growth_sim), np.sign(res.growth_linear))
