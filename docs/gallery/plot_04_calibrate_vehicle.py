"""
Calibrate a vehicle from measured launches
==========================================

The thesis's vehicle tests (ch. 8, §8.1-§8.5) report judder amplitudes of a C180 launched
with the facings F6, F8 and F9: about 2.5 m/s² peak-to-peak for F6 after cooling, no
judder with F8 at 100 °C housing temperature, and so on. The driveline's damping is not
given; :func:`judderlab.vehicle.calibrate.calibrate_vehicle` fits it so that the model's
launches reproduce those amplitudes (bounded least squares, one batch of launches per
evaluation, a 95 % interval from the Jacobian; :doc:`/vehicle`). The shipped ``c180`` is
this fit; here it is redone from a tyre damping far from it.
"""

import matplotlib.pyplot as plt
import numpy as np

from judderlab.launches import thesis_vehicle_tests
from judderlab.vehicle import load_vehicle
from judderlab.vehicle.calibrate import calibrate_vehicle, parse_parameter
from judderlab.vehicle.predict import materials_by_name

tests = thesis_vehicle_tests()                   # the ch. 8 launches as a campaign summary
start = load_vehicle("c180").replace(tyre_damping=60.0)
result = calibrate_vehicle(start, tests.launches, materials_by_name(), [parse_parameter("tyre_damping=20:2000")])
p = result.parameters["tyre_damping"]
print(f"tyre damping {p.value:.0f} N*m*s/rad (95 % interval {p.low95:.0f}..{p.high95:.0f}), "
      f"started at {p.initial:.0f}; shipped c180: {load_vehicle('c180').tyre_damping:.0f}; "
      f"{result.evaluations} batches of launches")

# %%
# Only the launches whose facing temperature lies inside the materials' conditions can be
# predicted (no extrapolation); the others are listed with the reason and left out.
for row in result.launches:
    print(f"{row['label']:22s}", "predicted" if row["predictable"] else f"left out: {row['reason'][:60]}...")

# %%
# Measured against predicted peak-to-peak acceleration of the predictable launches, with
# the calibrated vehicle. "No judder felt" is a bound, not a number (below 1 m/s², where
# Table 2 says judder starts to be noticed): drawn hatched, the prediction has to stay
# under it.
rows = [r for r in result.launches if r["predictable"]]
x = np.arange(len(rows))
fig, ax = plt.subplots(figsize=(6.5, 3.8), layout="constrained")
for k, r in enumerate(rows):
    number = r["measured_p2p_ms2"]
    ax.bar(k - 0.2, number if number is not None else r["measured_below_ms2"], 0.4, color="tab:blue",
           fill=number is not None, hatch=None if number is not None else "//", edgecolor="tab:blue",
           label="measured (thesis ch. 8)" if k == 0 else None)
ax.bar(x + 0.2, [r["predicted_p2p_ms2"] for r in rows], 0.4, color="tab:orange", label="predicted, calibrated c180")
ax.set_xticks(x, [r["label"] for r in rows])
ax.set_ylabel("peak-to-peak acceleration [m/s²]")
ax.legend(fontsize="small")
