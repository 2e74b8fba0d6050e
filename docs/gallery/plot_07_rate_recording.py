"""
Rate a recording
================

The thesis's vehicle tests (ch. 8) log a C180 with a seat accelerometer, speed pick-ups
and a clutch-housing thermocouple during successive hill starts, heating the clutch, and
judge each launch's judder by eye against Table 2. :func:`judderlab.launches.rate_recording`
does that judgement on the recording: it finds the launches, measures the peak-to-peak
longitudinal acceleration in the judder band and its frequency, rates it by Table 2 and
notes the temperatures and whether it follows a cooling pause (:doc:`/launches`).

A recording with known truth comes from the vehicle model: 12 launches of the C180 with
the thesis's F6, heating from 60 to 140 °C housing temperature, the last one after
cooling, with sensor noise, written as NI TDMS (what ``judderlab vehicle-synth`` does).
"""

import tempfile
from pathlib import Path

from judderlab.io import write
from judderlab.launches import rate_recording, vehicle_campaign

record, truth = vehicle_campaign(n_launches=12, after_cooling=1, seed=1)
path = Path(tempfile.mkdtemp()) / "c180_campaign.tdms"
write(path, record)
print(f"{path.name}: {record.time[-1] / 60:.1f} min at {1 / (record.time[1] - record.time[0]):.0f} Hz")

# %%
# Rate it: one row per launch. The heated launches are smooth; the launch after cooling,
# when F6's friction gradient has turned negative (§6.5-§6.6), judders.
rated = rate_recording(path)
df = rated.to_frame()
print(df[["number", "housing_temp_c", "after_cooling", "accel_p2p_ms2", "frequency_hz", "verdict"]]
      .to_string(index=False, float_format="{:.3g}".format))

# %%
# The rated amplitude against the housing temperature, the after-cooling launch marked
# (thesis Figs. 82-85).
rated.plot_amplitude_temperature()

# %%
# The worst launch's trace: the acceleration, its judder band and the rating window.
rated.plot_launch()
