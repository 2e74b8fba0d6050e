"""The vehicle driveline: launch simulation, judder metrics and the Table 2 rating.

Thesis §5.5, ch. 7-8 and Table 2.

* :mod:`judderlab.vehicle.preset` - :class:`VehicleParameters`, vehicle files and the
  one registry of shipped presets: :func:`load_vehicle` takes a name (``"c180"``,
  ``"c180-thesis-sim"``; :func:`shipped_vehicles` scans ``vehicle/data/*.toml``) or a
  path; :func:`vehicle_network`;
* :mod:`judderlab.vehicle.scenario` - the launch scenario as typed steps;
* :mod:`judderlab.vehicle.launch` - :func:`simulate_launch`, :func:`simulate_launches`;
* :mod:`judderlab.vehicle.modes` - driveline modes, slipping and locked;
* :mod:`judderlab.vehicle.stability` - the vehicles as presets of the stability
  analysis and the maps (beside :mod:`judderlab.analysis.presets`' bench and maucher);
* :mod:`judderlab.vehicle.grid` - the judder-onset grid over mu' and driveline damping;
* :mod:`judderlab.vehicle.thesis_model` - the thesis's Eqs. (5.9-5.15) on the engine;
* :mod:`judderlab.vehicle.judder_metrics`, :mod:`judderlab.vehicle.rating` - the
  metrics of an acceleration trace and the Table 2 rating.

Names are imported lazily, so that importing the package does not pull in numpy.
"""

from __future__ import annotations

from judderlab._lazy import lazy_names

__all__ = [
    "JudderRating",
    "LaunchResult",
    "LaunchScenario",
    "VehicleParameters",
    "c180",
    "c180_thesis_sim",
    "judder_index",
    "judder_note",
    "judder_rating",
    "load_launch",
    "load_vehicle",
    "simulate_launch",
    "shipped_vehicles",
    "simulate_launches",
    "vehicle_network",
    "vehicle_preset",
]

_WHERE = {
    "JudderRating": "rating", "judder_index": "rating", "judder_note": "rating", "judder_rating": "rating",
    "VehicleParameters": "preset", "c180": "preset", "c180_thesis_sim": "preset",
    "vehicle_preset": "preset", "load_vehicle": "preset", "load_launch": "preset", "shipped_vehicles": "preset",
    "vehicle_network": "preset",
    "simulate_launch": "launch", "simulate_launches": "launch", "LaunchScenario": "launch",
    "LaunchResult": "launch",
}


__getattr__, __dir__ = lazy_names(__name__, _WHERE, __all__)
