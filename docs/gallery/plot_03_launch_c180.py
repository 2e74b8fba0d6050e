"""
Launch the C180 and rate it
===========================

The vehicle part of the thesis (§5.5, ch. 7-8): a Mercedes-Benz C180 (W202) with 1/3
payload starts in first gear on a 16 % grade, and the clutch's friction law shows as
longitudinal acceleration of the car, rated like the vehicle test by the thesis's
Table 2 (:doc:`/vehicle`). The ``c180`` preset is calibrated on the thesis's measured
launches; here it launches with two laws: a rising one (F8 at 250 °C, dμ/dv = +0.013 s/m)
and a slightly falling one (dμ/dv = -0.0015 s/m).
"""

from judderlab.friction import LinearFriction, load_material
from judderlab.vehicle import load_vehicle, simulate_launches

car = load_vehicle("c180")
laws = [load_material("F8").condition("250C").law, LinearFriction(0.43, -0.0015)]
launches = simulate_launches(car, laws)          # one batch on the numba kernel
for r in launches:
    print(f"{r.law:40s} lock-up {r.lockup_time_s:.2f} s, {r.accel_p2p_ms2:.2f} m/s^2 p-p at "
          f"{r.judder.frequency_hz:.1f} Hz: Table 2 note {r.rating.note:g}, {r.rating.verdict}")

# %%
# The rising law: the clutch damps the driveline, the car pulls away smoothly. Engine,
# disc and wheel speeds (top) and the car's acceleration with its judder band (bottom),
# as in the thesis's Figs. 74-76.
launches[0].plot()

# %%
# The falling law: the slipping clutch feeds the first driveline mode (its frequency is
# ``mode_hz``), and the acceleration oscillates until lock-up.
print(f"first slipping mode {launches[1].mode_hz:.1f} Hz")
launches[1].plot()
