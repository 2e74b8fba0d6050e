"""Results as tables: pandas DataFrames with the units of their columns.

A result's ``to_frame()`` has its records' keys as columns, whose names carry their unit (``R_Nms``, ``speed_rpm``, ``f_coupled_Hz``),
and ``df.attrs["units"]`` maps each column to its unit (``""`` for a dimensionless or
text column), read from the name by :func:`units_of`. The Excel writer
(:mod:`judderlab.xlsx`) puts these units in its header row.
"""

from __future__ import annotations

from typing import Iterable, Sequence

__all__ = ["UNIT_SUFFIXES", "records_frame", "unit_of", "units_of"]

# column-name suffix -> unit (ASCII, for tables and files), compound ones first (a name
# "R_Nms" is R in N*m*s/rad, "growth_rate_per_s" a rate in 1/s); judderlab.numfmt's
# UNIT_SUFFIXES is the same vocabulary as shown to people (Unicode, with decimals)
UNIT_SUFFIXES = (
    ("_Nms_per_s_per_m", "N*m*s/rad per s/m"), ("_per_s_per_m", "1/(s/m)"), ("_s_per_m", "s/m"),
    ("_m_per_s", "m/s"), ("_per_s", "1/s"), ("_J_mm2", "J/mm^2"), ("_W_cm2", "W/cm^2"), ("_temp_c", "degC"), ("_drop_k", "K"), ("_hz", "Hz"),
    ("_Nms", "N*m*s/rad"), ("_Nm_rad", "N*m/rad"), ("_kgm2", "kg*m^2"), ("_m_s2", "m/s^2"), ("_ms2", "m/s^2"),
    ("_rad_s", "rad/s"), ("_m_s", "m/s"), ("_s_m", "s/m"), ("_rpm", "rpm"), ("_Hz", "Hz"), ("_Nm", "N*m"),
    ("_kN", "kN"), ("_N", "N"), ("_kJ", "kJ"), ("_J", "J"), ("_kW", "kW"), ("_W", "W"), ("_degC", "degC"),
    ("_K", "K"), ("_mm", "mm"), ("_m", "m"), ("_ms", "ms"), ("_s", "s"), ("_h", "h"),
    ("_pct", "%"), ("_percent", "%"), ("_bar", "bar"), ("_kg", "kg"), ("_rad", "rad"), ("_deg", "deg"),
)


def unit_of(name: str) -> str:
    """The unit a column name carries in its suffix (``"R_Nms"`` -> ``"N*m*s/rad"``), else ``""``."""
    for suffix, unit in UNIT_SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            return unit
    return ""


def units_of(columns: Iterable[str]) -> dict:
    """``{column: unit}`` of :func:`unit_of` for each column."""
    return {c: unit_of(str(c)) for c in columns}


def records_frame(records: Sequence[dict], columns: Sequence[str] | None = None, *, units: dict | None = None):
    """A DataFrame of ``records`` (one row each) in ``columns`` order (default: the first
    record's keys), ``attrs["units"]`` from the names, updated by ``units``."""
    import pandas as pd

    records = list(records)
    if columns is None:
        columns = list(records[0]) if records else []
    frame = pd.DataFrame.from_records(records, columns=list(columns)) if records else pd.DataFrame(
        columns=list(columns))
    frame.attrs["units"] = {**units_of(frame.columns), **(units or {})}
    return frame


def column(records: Sequence[dict], name: str, known: Sequence[str] = ()):
    """Field ``name`` of ``records`` as a numpy array: float (None as NaN) when every value
    is a number or None, bool when every value is a bool, else object."""
    import numpy as np

    if known and name not in known:
        raise AttributeError(f"no column {name!r}; known: {', '.join(known)}")
    values = [rec.get(name) for rec in records]
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in values):
        return np.array(values, dtype=bool)
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present) and present:
        return np.array([np.nan if v is None else v for v in values], dtype=float)
    return np.array(values, dtype=object)


def launches_frame(results):
    """The summary of simulated launches (:class:`~judderlab.vehicle.launch.LaunchResult`):
    one row per launch, the keys of ``judderlab launch --json`` without events and
    metadata (:meth:`~judderlab.vehicle.launch.LaunchResult.to_record`)."""
    return records_frame([r.to_record() for r in results])
