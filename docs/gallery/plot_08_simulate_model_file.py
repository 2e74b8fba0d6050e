"""
Simulate your own model file
============================

Every rig of judderlab is a network of inertias, spring-dampers, gears and dry friction
clutches driven by torque or speed sources (:doc:`/engine`), and a model file describes
one in TOML with its inputs and how long to run it (:doc:`/model-format`). Here: the
virtual judder bench of the thesis (§5.1, Fig. 49), shipped in the repository as
``examples/judder_bench.toml``: a motor at 500 rpm drives the clutch disc on a torsion
bar; the clamp load is held for 2 s and released, and the bar rings down freely. With
μ = 0.50 - 0.003 v the falling friction law removes more damping than the machine damper
gives, so the bar's oscillation grows while the clutch slips. A file of your own works
the same way: ``load_model("my_rig.toml")``.
"""

from pathlib import Path

import matplotlib.pyplot as plt

from judderlab.drivetrain import simulate, simulate_batch
from judderlab.drivetrain.modelfile import load_model

# the gallery runs in docs/gallery of the repository; examples/ is two folders up
model = load_model(Path("../../examples/judder_bench.toml"))
print(f"{model.name}: {model.description}")
print("components:", ", ".join(c.name for c in model.network.components))

result = simulate(model.network, t_end=model.t_end, output_interval=model.output_interval)
print(result.status, [(round(e.time, 3), e.component, e.kind) for e in result.events],
      f"clutch work {result.dissipated['clutch'] / 1e3:.1f} kJ")

# %%
# The bar angle and the disc speed (the columns are named ``<component>.<quantity>``, SI
# units in ``result.units``): the oscillation grows while the clutch slips (to 2.1 s),
# then decays in the free ring-down.
fig, (ax_phi, ax_w) = plt.subplots(2, 1, sharex=True, figsize=(7, 5), layout="constrained")
result.plot(["disc.phi"], ax=ax_phi)
result.plot(["disc.w"], ax=ax_w)

# %%
# The same file as a batch on the fixed-step kernel: one member per friction gradient,
# any dotted parameter path of the network (``clutch.friction.gradient``).
gradients = [-0.003, 0.0, 0.003]
batch = simulate_batch(model.network, {"clutch.friction.gradient": gradients}, t_end=model.t_end,
                       output_interval=model.output_interval)
phi = batch.column("disc.phi")                  # (members, samples)
fig, ax = plt.subplots(figsize=(7, 3.2), layout="constrained")
for g, row in zip(gradients, phi):
    ax.plot(batch.t, row, lw=0.8, label=f"dμ/dv = {g:+.3f} s/m")
ax.set_xlabel("t [s]")
ax.set_ylabel("disc.phi [rad]")
ax.legend(fontsize="small")
