"""Measured vehicle launches: recordings in; per-launch judder amplitude, frequency,
temperature and Table 2 rating out (thesis ch. 8).

=========================================  =========================================================
module                                     holds
=========================================  =========================================================
:mod:`~judderlab.launches.channels`        canonical launch channels, channel-map files, reading
:mod:`~judderlab.launches.detect`          launches in a long recording: start, lock-up, problems
:mod:`~judderlab.launches.analysis`        per launch: p2p, frequency, rating, temperatures, cooling
:mod:`~judderlab.launches.campaign`        rated recording, rows, summary, ``rate --out`` files
:mod:`~judderlab.launches.plots`           amplitude vs temperature, one launch's trace
:mod:`~judderlab.launches.summary`         campaign-summary files; the thesis's vehicle tests
:mod:`~judderlab.launches.synth`           synthetic recordings with known truth (signal model)
:mod:`~judderlab.launches.vehicle_synth`   ``vehicle-synth``: campaigns from the vehicle model
=========================================  =========================================================

Quick use::

    from judderlab.launches import rate_recording
    rated = rate_recording("c180_hill_starts.tdms")
    for row in rated.to_records():
        print(row["t_start_s"], row["accel_p2p_ms2"], row["verdict"])

The package exports the everyday names of these modules (``__all__``), among them
:func:`thesis_vehicle_tests` (the thesis's vehicle tests as a campaign summary) and
:func:`vehicle_campaign` (a synthetic campaign of the vehicle model). Names are imported
lazily (numpy and scipy load on first use).
"""

from __future__ import annotations

from judderlab._lazy import lazy_names

__all__ = [
    "AnalysisSettings",
    "LaunchResult",
    "RatedRecording",
    "analyse_launches",
    "detect_launches",
    "load_channel_map",
    "rate_record",
    "rate_recording",
    "read_launch_record",
    "thesis_vehicle_tests",
    "vehicle_campaign",
    "write_outputs",
]

_WHERE = {
    "rate_recording": "campaign", "rate_record": "campaign", "RatedRecording": "campaign",
    "write_outputs": "campaign", "detect_launches": "detect", "analyse_launches": "analysis",
    "AnalysisSettings": "analysis", "LaunchResult": "analysis", "read_launch_record": "channels",
    "load_channel_map": "channels", "thesis_vehicle_tests": "summary", "vehicle_campaign": "vehicle_synth",
}


__getattr__, __dir__ = lazy_names(__name__, _WHERE, __all__)
