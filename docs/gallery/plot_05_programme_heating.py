"""
The bench programme with heating
================================

The real judder bench runs a programme of 60,000 engagements at 200, 500 and 800 rpm and
about 60, 150 and 250 °C (thesis §5.1), more than 30 days of machine time.
:func:`judderlab.programme.run_programme` simulates it: the pressure plate heats with
each engagement's friction work and cools between engagements, the friction law follows
the facing temperature (the material's conditions as a map μ(v, T)) and its history
(after cooling), each engagement's law scatters, and every engagement runs on the
virtual bench. Each stage then gives a distribution of R and a probability of judder
(:doc:`/programme`).

The default programme has 60,000 engagements (a few minutes on two cores); this example
shares 600 out over the same stages (``engagements=600``) so that it runs in seconds.
"""

import warnings

from judderlab.friction import load_material
from judderlab.programme import default_programme, run_programme

programme = default_programme()
print(f"default programme: {sum(s.engagements for s in programme.stages):,} engagements "
      f"in {len(programme.stages)} stages")
with warnings.catch_warnings(record=True) as caught:   # shown below, without the traceback's path
    warnings.simplefilter("always")
    result = run_programme(load_material("F6"), programme, engagements=600, seed=3)
for w in caught:
    print(f"{w.category.__name__}: {w.message}")

# %%
# Per stage: the median R, the share of judder-prone engagements with its 95 % interval,
# and the plate temperature. F6 has no numbers at 250 °C (the thesis omits them, §6.1), so
# the 250 °C stages use its 150 °C law, as the run warned above; the after-cooling
# stages are where F6 judders.
stages = result.stages_frame()
cols = ["stage", "engagements", "R_median_Nms", "share_judder_prone", "share_judder_prone_low95",
        "share_judder_prone_high95", "plate_median_degC"]
print(stages[cols].to_string(index=False, float_format="{:.3g}".format))

# %%
# R per stage (median, quartiles, 5-95 %) and the probability of judder.
result.plot()

# %%
# The plate and flywheel temperatures and R of every engagement, in programme order:
# the heating during the hot stages and the cooling pauses between them.
result.plot_history()
