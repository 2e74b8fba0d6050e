"""The vehicle driveline: launch simulation, judder metrics and the Table 2 rating.

Thesis §5.5, ch. 7-8 (digest §8-§10).
"""

from judderlab.vehicle.rating import JudderRating, judder_index, judder_note, judder_rating  # noqa: F401
