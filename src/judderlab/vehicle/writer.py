"""Vehicle files written back: a :class:`~judderlab.vehicle.preset.VehicleParameters` as
TOML that :func:`~judderlab.vehicle.preset.load_vehicle` reads again, with notes and
extra tables (``[launch]`` kept from the input, ``[calibration]`` with the provenance of
a fit).

Quantities are written as unit strings in the unit the reader returns them in
(``"157.0 N*m*s/rad"``), with ``repr`` precision so that a round trip is exact.
"""

from __future__ import annotations

import json
import math
from dataclasses import fields

__all__ = ["toml_value", "vehicle_toml"]


def toml_value(value) -> str:
    """A TOML literal of a plain value (str, bool, int, float, list, dict as inline table)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # a TOML basic string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {toml_value(v)}" for k, v in value.items() if v is not None) + " }"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def _key(name: str) -> str:
    return name if name.replace("_", "").replace("-", "").isalnum() and name.isascii() else json.dumps(name)


def vehicle_toml(vehicle, *, notes: dict | None = None, tables: dict | None = None, header: str = "") -> str:
    """The vehicle file text of ``vehicle``.

    Parameters
    ----------
    vehicle : VehicleParameters
    notes : dict, optional
        field -> text, the ``[notes]`` table.
    tables : dict, optional
        table name -> dict of plain values (``launch``, ``calibration``); nested dicts
        become sub-tables, lists of dicts arrays of tables.
    header : str
        comment lines at the top (without ``#``).
    """
    from judderlab.units import DIMENSIONS
    from judderlab.vehicle.preset import _DIMENSIONS

    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    lines += ["", "[vehicle]"]
    for f in fields(vehicle):
        value = getattr(vehicle, f.name)
        if value is None:
            continue
        dim = _DIMENSIONS.get(f.name)
        if dim is None or dim == "dimensionless" or isinstance(value, bool):
            lines.append(f"{f.name} = {toml_value(value)}")
        else:
            lines.append(f'{f.name} = "{float(value)!r} {DIMENSIONS[dim].unit}"')
    if notes:
        lines += ["", "[notes]"] + [f"{_key(k)} = {toml_value(v)}" for k, v in notes.items()]
    for name, table in (tables or {}).items():
        lines += _table(name, table)
    return "\n".join(lines) + "\n"


def _table(name: str, table: dict) -> list:
    plain = {k: v for k, v in table.items() if not isinstance(v, dict) and not _table_list(v) and v is not None}
    lines = ["", f"[{name}]"] + [f"{_key(k)} = {toml_value(v)}" for k, v in plain.items()]
    for k, v in table.items():
        if isinstance(v, dict):
            lines += _table(f"{name}.{_key(k)}", v)
        elif _table_list(v):
            for item in v:
                lines += ["", f"[[{name}.{_key(k)}]]"]
                lines += [f"{_key(a)} = {toml_value(b)}" for a, b in item.items() if b is not None]
    return lines


def _table_list(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)
