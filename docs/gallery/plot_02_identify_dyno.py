"""
Identify μ(v) from a dyno record
================================

The bench needs a friction law μ(v) per condition; the thesis measures it on the KDK24
wear dynamometer (§5.3): the motor drags a flywheel from rest to lock-up through the
clutch, and μ = T / (F_n r_m) over the slipping samples gives μ against the sliding
speed. Here a record with known truth is synthesised from the shipped F8 (a few
engagements per condition, written as NI TDMS as a real dynamometer would), and
:func:`judderlab.identify.identify_records` identifies it again: one law per condition
with its 95 % bootstrap interval (:doc:`/identify`).
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from judderlab.friction import load_material
from judderlab.identify import condition_curves, identify_records, plot_condition, synthesize_material_record
from judderlab.io import write

f8 = load_material("F8")
record, truth = synthesize_material_record(f8, n_engagements=6, seed=1)   # what dyno-synth writes
folder = Path(tempfile.mkdtemp())
write(folder / "F8_dyno.tdms", record)
print(f"{len(record)} samples over {record.time[-1]:.0f} s, conditions {sorted(truth)}")

# %%
# Identify: segment the engagements, group them by the recorded condition label, fit a
# linear law unless the F-test finds curvature, bootstrap the intervals over engagements.
result = identify_records([folder / "F8_dyno.tdms"])
df = result.to_frame()
df["gradient (F8 file) [s/m]"] = [f8.condition(name).law.gradient for name in df["condition"]]
print(df[["condition", "model", "mu0", "slope", "slope_ci95", "gradient (F8 file) [s/m]"]].to_string(index=False))

# %%
# μ against v per condition with the pooled law (thesis Figs. 54-62). The identified
# gradients (identify's ``slope``) are those of the material the record came from,
# inside their intervals.
curves = condition_curves(result)
fig, axes = plt.subplots(1, len(curves), figsize=(4.2 * len(curves), 3.8), sharey=True, layout="constrained")
for ax, c in zip(axes, curves):
    plot_condition(c.points, c.params, condition=c.condition, mu0_ci=c.mu0_ci, slope_ci=c.slope_ci, r2=c.r2, ax=ax)

# %%
# The identified material is a :class:`~judderlab.friction.materials.Material` like the
# shipped ones, ready for :func:`judderlab.bench.run_bench`.
identified = result.material("F8 identified")
print(identified.name, [c.name for c in identified.conditions])
