"""The vehicle driveline: launch simulation, judder metrics and the Table 2 rating.

Thesis §5.5, ch. 7-8 (digest §8-§10).

* :mod:`judderlab.vehicle.preset` - :class:`VehicleParameters`, the ``c180`` preset,
  vehicle files and :func:`vehicle_network`;
* :mod:`judderlab.vehicle.scenario` - the launch scenario as typed steps;
* :mod:`judderlab.vehicle.launch` - :func:`simulate_launch`, :func:`simulate_launches`;
* :mod:`judderlab.vehicle.rating` - the Table 2 rating.
"""

from judderlab.vehicle.rating import JudderRating, judder_index, judder_note, judder_rating  # noqa: F401
from judderlab.vehicle.preset import VehicleParameters, c180, load_vehicle, vehicle_network  # noqa: F401
