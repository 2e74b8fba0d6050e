"""The vehicle driveline: launch simulation, judder metrics and the Table 2 rating.

Thesis §5.5, ch. 7-8 and Table 2.

* :mod:`judderlab.vehicle.preset` - :class:`VehicleParameters`, the ``c180`` preset,
  vehicle files and :func:`vehicle_network`;
* :mod:`judderlab.vehicle.scenario` - the launch scenario as typed steps;
* :mod:`judderlab.vehicle.launch` - :func:`simulate_launch`, :func:`simulate_launches`;
* :mod:`judderlab.vehicle.modes` - driveline modes, slipping and locked;
* :mod:`judderlab.vehicle.grid` - the judder-onset grid over mu' and driveline damping;
* :mod:`judderlab.vehicle.thesis_model` - the thesis's Eqs. (5.9-5.15) on the engine;
* :mod:`judderlab.vehicle.judder_metrics`, :mod:`judderlab.vehicle.rating` - the
  metrics of an acceleration trace and the Table 2 rating.

Names are imported lazily (``judderlab.vehicle.commands`` is imported by ``judderlab
--help``, which must not pull in numpy).
"""

from __future__ import annotations

import importlib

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
    "load_vehicle",
    "simulate_launch",
    "simulate_launches",
    "vehicle_network",
    "vehicle_preset",
]

_WHERE = {
    "JudderRating": "rating", "judder_index": "rating", "judder_note": "rating", "judder_rating": "rating",
    "VehicleParameters": "preset", "c180": "preset", "c180_thesis_sim": "preset",
    "vehicle_preset": "preset", "load_vehicle": "preset", "vehicle_network": "preset",
    "simulate_launch": "launch", "simulate_launches": "launch", "LaunchScenario": "launch",
    "LaunchResult": "launch",
}


def __getattr__(name):
    if name in _WHERE:
        return getattr(importlib.import_module(f"judderlab.vehicle.{_WHERE[name]}"), name)
    raise AttributeError(f"module 'judderlab.vehicle' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
