"""
A stability map
===============

Whether a slipping clutch excites judder depends on the friction gradient dμ/dv and on
the damping of what it drives (thesis §4.4, Fig. 38): a falling friction law is a
negative damping, and judder grows where it outweighs the driveline's own.
:func:`judderlab.analysis.parameter_map` simulates every point of a grid as one
member of one batch and also linearises it, so the simulated growth rate and the
eigenvalues are shown side by side (:doc:`/stability`). Here: the virtual bench over its
machine damping and the friction gradient, on a small 12 × 12 grid (what
``judderlab map --preset bench --x damping=0.01:0.4:12 --y gradient=-0.02:0.02:12`` runs).
"""

import numpy as np

from judderlab.analysis import parameter_map, parse_axis
from judderlab.vehicle.stability import map_preset

bench = map_preset("bench")                  # the bench network with a linear law mu0 + gradient v
x = parse_axis("damping=0.01:0.4:12", bench.axes)
y = parse_axis("gradient=-0.02:0.02:12", bench.axes)
result = parameter_map(bench, x, y)
unstable_sim = int(np.sum(result.growth_sim > 0))
unstable_lin = int(np.sum(result.growth_linear > 0))
print(f"{result.growth_sim.size} points: {unstable_sim} grow in the simulation, "
      f"{unstable_lin} have an eigenvalue with Re > 0")

# %%
# The growth rate of the bar oscillation (red grows, blue decays) with the stability
# boundaries of the simulation (σ = 0, solid) and of the linear analysis (Re λ = 0,
# dashed): the boundary is the line where the friction's negative damping equals the
# machine damping.
result.plot()
