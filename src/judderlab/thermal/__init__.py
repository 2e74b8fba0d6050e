"""Clutch heating: a lumped thermal model of pressure plate and flywheel.

See :mod:`judderlab.thermal.lumped` (equations, parameters) and ``docs/programme.md``.
"""

from judderlab.thermal.lumped import (
    ClutchThermal,
    ThermalState,
    cooling_time,
    heat_capacity,
    load_thermal,
    newton_cooling,
    shipped_thermal,
    steady_cycle_temperature,
    temperature_rise,
    thermal_from_mapping,
)

__all__ = [
    "ClutchThermal",
    "ThermalState",
    "cooling_time",
    "heat_capacity",
    "load_thermal",
    "newton_cooling",
    "shipped_thermal",
    "steady_cycle_temperature",
    "temperature_rise",
    "thermal_from_mapping",
]
