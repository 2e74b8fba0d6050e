"""
Bench a new material
====================

The virtual judder bench (thesis §5.1-§5.2) rates a facing by its R factor: the damping
the slipping clutch removes from the bench's torsion bar, R = -(C_coupled - C_free)
(Eq. 5.8). R >= 0.10 N·m·s/rad is judder-prone. Here the bench runs the thesis's
material F8 (ch. 6, §6.2), shipped with judderlab, at 500 rpm on each of its conditions.
A material of your own is a TOML file: ``load_material("my_facing.toml")``
(:doc:`/bench`).
"""


from judderlab.bench import cases_from_materials, run_bench
from judderlab.friction import load_material

f8 = load_material("F8")
print(f8.name, "conditions:", ", ".join(f8.condition_names))

# %%
# One case per condition at 500 rpm; a plain number would be rad/s, so say the unit.
result = run_bench(cases_from_materials([f8], speeds=["500 rpm"]))
df = result.to_frame()
print(df[["material", "condition", "R_Nms", "verdict"]].to_string(index=False))

# %%
# R per condition with the 0.10 N·m·s/rad line (thesis Figs. 63/71): F8 at 60 °C,
# the falling friction law (dμ/dv = -0.013 s/m), is the judder-prone one.
result.plot_r_factor()

# %%
# The bench engagement of that case (thesis Fig. 51): the bar angle while the clutch
# slips (the coupled window, oscillation growing or decaying) and the free ring-down
# after it opens.
worst = int(result.R.argmax())
result.plot_engagement(worst)
