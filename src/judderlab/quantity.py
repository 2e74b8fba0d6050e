"""Quantity arguments of the Python API: a plain SI number, a unit string or a pint quantity.

Every quantity argument of the public API (``run_bench(cases, speeds=["500 rpm"])``,
``BenchCase(..., motor_speed="500 rpm")``) goes through :func:`as_si`, which converts it
exactly as a model file's value is converted (:func:`judderlab.units.to_si`):

* a plain number (``int``, ``float``, numpy scalar) is already SI - a speed in rad/s, a
  damping in N*m*s/rad, a force in N - and is returned as a float;
* a string with a unit (``"500 rpm"``, ``"1.8 kN"``, ``"0.033 N*m*s/rad"``) is converted
  by the same parser as the files (common spellings without building pint's registry);
* a pint quantity (``500 * ureg.rpm``, from any registry) is converted through its
  magnitude and unit name, with the same checks (Hz refused for an angular speed, ...).

A wrong dimension, an unknown unit or a non-finite value raises
:class:`~judderlab.errors.UnitError` naming the parameter (``field``). pint is imported
only when a string needs it; this module imports neither pint nor numpy.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable
from typing import Any

from judderlab.errors import UnitError
from judderlab.units import Dimension, to_si

__all__ = ["as_si", "as_si_list", "coerce_fields", "is_quantity"]


def is_quantity(value: Any) -> bool:
    """True for a pint quantity (duck-typed: ``magnitude``, ``units`` and ``to``)."""
    return hasattr(value, "magnitude") and hasattr(value, "units") and hasattr(value, "to")


def as_si(value: Any, dimension: Dimension, name: str) -> float:
    """``value`` (a number in SI, a unit string or a pint quantity) in the SI unit of ``dimension``.

    ``name`` is the parameter, named in the error (:class:`~judderlab.errors.UnitError`).
    """
    if is_quantity(value):
        magnitude = value.magnitude
        if not isinstance(magnitude, numbers.Real) or isinstance(magnitude, bool):
            try:  # a 0-d numpy magnitude
                magnitude = float(magnitude)
            except (TypeError, ValueError):
                raise UnitError(f"expected one value, got the quantity {value!r}", field=name) from None
        unit = str(value.units)
        if unit in ("", "dimensionless"):
            return to_si(float(magnitude), dimension, field=name)
        return to_si(f"{float(magnitude)!r} {unit}", dimension, field=name)
    if hasattr(value, "item") and getattr(value, "ndim", None) == 0:  # a numpy scalar or 0-d array
        value = value.item()
    return to_si(value, dimension, field=name)


def as_si_list(values: Any, dimension: Dimension, name: str) -> list[float]:
    """One value or a sequence of values (numbers, unit strings, pint quantities, an array or
    an array-valued pint quantity) as a list of SI floats; elements are named ``name[i]``."""
    if is_quantity(values) and getattr(values.magnitude, "ndim", 0) > 0:
        unit = values.units
        values = [float(m) * unit for m in values.magnitude.ravel().tolist()]
    if isinstance(values, (str, bytes)) or is_quantity(values) or not isinstance(values, Iterable):
        return [as_si(values, dimension, name)]
    items = list(values.ravel().tolist() if hasattr(values, "ravel") else values)
    if not items:
        raise UnitError("expected at least one value, got an empty sequence", field=name)
    return [as_si(item, dimension, f"{name}[{k}]") for k, item in enumerate(items)]


def coerce_fields(obj: Any, dimensions: dict, *, prefix: str = "") -> None:
    """Convert the quantity fields of a (frozen) dataclass instance to SI floats, in place.

    For a ``__post_init__``: each field named in ``dimensions`` (field -> dimension) that
    holds a unit string or a pint quantity is replaced by its SI value (:func:`as_si`,
    the error naming ``prefix + field``); plain numbers are left as they are (SI already),
    so the checks that follow see the caller's own value.
    """
    for name, dimension in dimensions.items():
        value = getattr(obj, name)
        if isinstance(value, str) or is_quantity(value):
            object.__setattr__(obj, name, as_si(value, dimension, prefix + name))
