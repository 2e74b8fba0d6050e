"""Unit strings to SI numbers, used only at the edges (model files, readers, CLI).

Everything inside judderlab is SI.  A value read from a file is either a plain number,
taken as already SI, or a string with a unit such as ``"500 rpm"`` or ``"0.035 kg*m^2"``,
converted here with pint.  pint is imported only when such a string is parsed.

Dimensions and the unit each is returned in:

=======================  =============  ===================
dimension                SI unit        example input
=======================  =============  ===================
dimensionless            1              ``"0.35"``, ``"35 %"``
length                   m              ``"200 mm"``
time                     s              ``"2 s"``
mass                     kg             ``"1.5 kg"``
angle                    rad            ``"90 deg"``
angular_velocity         rad/s          ``"500 rpm"``
angular_acceleration     rad/s^2        ``"100 rpm/s"``
frequency                Hz (1/s)       ``"9 Hz"``
force                    N              ``"1800 N"``
torque                   N*m            ``"150 N*m"``
inertia                  kg*m^2         ``"0.035 kg*m^2"``
rotational_stiffness     N*m/rad        ``"100 N*m/rad"``
rotational_damping       N*m*s/rad      ``"0.033 N*m*s/rad"``
linear_velocity          m/s            ``"0.5 m/s"``
friction_gradient        s/m            ``"0.02 s/m"``
energy                   J              ``"5 kJ"``
power                    W              ``"10 kW"``
temperature              degC (!)       ``"60 degC"``, ``"333.15 K"``, ``"140 degF"``
acceleration             m/s^2          ``"9.81 m/s^2"``
pressure                 Pa             ``"2 bar"``
=======================  =============  ===================

Conventions:

- Radians are dimensionless: ``"500 rpm"`` is 500·2π/60 rad/s and ``"1 rev/s"`` is
  2π rad/s.  Angles in stiffness and damping units (``/rad``, ``/deg``) convert likewise.
- Temperature is the exception to SI: it is returned in degrees Celsius, the unit of the
  thesis data, and a plain number is taken as °C.
- Because pint also treats radians as dimensionless, it would silently read ``"9 Hz"`` as
  9 rad/s and ``"1 rev/s"`` as 6.28 Hz.  Both are 2π traps, so Hz is refused for angular
  velocity/acceleration and angle units (rad, rev, rpm, deg) are refused for frequency.
  For the same reason an angular velocity or acceleration needs an angle in its unit:
  ``"1500 1/min"`` (revolutions per minute on a test rig, 1500 rad/min to pint) and
  ``"50 1/s"`` are refused as ambiguous; ``rpm``, ``rev/s``, ``rad/s``, ``deg/s`` are read.
"""

from __future__ import annotations

import functools
import math
import numbers
import re
from os import PathLike
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any, Literal, NamedTuple

from judderlab.errors import UnitError

if TYPE_CHECKING:
    import numpy as np
    import pint

__all__ = ["Dimension", "DIMENSIONS", "GRAVITY", "RPM", "RAD_S_TO_RPM", "to_si", "to_si_array"]

RPM = 2.0 * math.pi / 60.0  # [rad/s] per rpm: 500 * RPM is 500 rpm in rad/s
RAD_S_TO_RPM = 60.0 / (2.0 * math.pi)  # [rpm] per rad/s: omega * RAD_S_TO_RPM is omega in rpm
GRAVITY = 9.80665  # [m/s^2] standard gravity (CGPM 1901)

Dimension = Literal[
    "dimensionless", "length", "time", "mass", "angle", "angular_velocity",
    "angular_acceleration", "frequency", "force", "torque", "inertia",
    "rotational_stiffness", "rotational_damping", "linear_velocity", "friction_gradient",
    "energy", "power", "temperature", "acceleration", "pressure",
]


class _Dimension(NamedTuple):
    unit: str     # the unit values are returned in (pint spelling)
    label: str    # for messages: "expected a <label>"
    example: str  # for messages: "e.g. '<example>'"


DIMENSIONS: dict[str, _Dimension] = {
    "dimensionless": _Dimension("dimensionless", "dimensionless number", "0.35"),
    "length": _Dimension("m", "length", "0.0845 m"),
    "time": _Dimension("s", "time", "2 s"),
    "mass": _Dimension("kg", "mass", "1.5 kg"),
    "angle": _Dimension("rad", "angle", "90 deg"),
    "angular_velocity": _Dimension("rad/s", "angular velocity", "500 rpm"),
    "angular_acceleration": _Dimension("rad/s^2", "angular acceleration", "100 rad/s^2"),
    "frequency": _Dimension("Hz", "frequency", "9 Hz"),
    "force": _Dimension("N", "force", "1800 N"),
    "torque": _Dimension("N*m", "torque", "150 N*m"),
    "inertia": _Dimension("kg*m^2", "moment of inertia", "0.035 kg*m^2"),
    "rotational_stiffness": _Dimension("N*m/rad", "rotational stiffness", "100 N*m/rad"),
    "rotational_damping": _Dimension("N*m*s/rad", "rotational damping", "0.033 N*m*s/rad"),
    "linear_velocity": _Dimension("m/s", "velocity", "0.5 m/s"),
    "friction_gradient": _Dimension("s/m", "friction gradient", "0.02 s/m"),
    "energy": _Dimension("J", "energy", "5 kJ"),
    "power": _Dimension("W", "power", "10 kW"),
    "temperature": _Dimension("degC", "temperature", "60 degC"),
    "acceleration": _Dimension("m/s^2", "acceleration", "9.81 m/s^2"),
    "pressure": _Dimension("Pa", "pressure", "2 bar"),
}

_ANGULAR = ("angular_velocity", "angular_acceleration")

# A leading number (int, decimal or exponent form), then the unit expression.
_NUMBER_THEN_UNIT = re.compile(
    r"\s*(?P<number>[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(?P<unit>.*?)\s*"
)


# Units read without pint (building its registry takes about 0.5 s): per dimension, the
# unit spellings the shipped files use and the factor to the dimension's SI unit. pint
# converts a multiplicative unit as number * factor, these factors are pint's own (the
# unit tests compare every entry with pint), so the result is the same float; any other
# spelling goes through pint.
_PLAIN_UNITS: dict[str, dict[str, float]] = {
    **{dim: {spec.unit: 1.0} for dim, spec in DIMENSIONS.items() if dim != "dimensionless"},
    "time": {"s": 1.0, "ms": 0.001, "min": 60.0, "h": 3600.0},
    "angular_velocity": {"rad/s": 1.0, "rpm": 0.10471975511965977},
    "force": {"N": 1.0, "kN": 1000.0},
    "length": {"m": 1.0, "mm": 0.001},
    "pressure": {"Pa": 1.0, "GPa": 1e9},
    "rotational_stiffness": {"N*m/rad": 1.0, "kN*m/rad": 1000.0},
    "dimensionless": {"%": 0.01},
}


@functools.lru_cache(maxsize=1)
def _registry() -> pint.UnitRegistry:
    """The one unit registry, created on first use (pint is slow to import)."""
    import pint

    registry = pint.UnitRegistry()
    registry.define("@alias turn = rev")  # pint knows "revolution" and "rpm", not "rev"
    return registry


def to_si(value: Any, dimension: Dimension, *, field: str | None = None,
          file: str | PathLike[str] | None = None) -> float:
    """Convert a number or a ``"<number> <unit>"`` string to SI.

    Parameters
    ----------
    value : float, int or str
        A plain number (already SI; °C for temperature) or a string such as
        ``"500 rpm"``, ``"1800 N"``, ``"1.2"``.
    dimension : str
        One of the names in the module table, e.g. ``"angular_velocity"``.
    field, file : str, optional
        Where the value came from; only used in error messages.

    Returns
    -------
    float
        The value in the SI unit of ``dimension`` (degrees Celsius for temperature).

    Raises
    ------
    UnitError
        For a wrong dimension, an unknown unit, an unparsable string, or NaN/inf.
    """
    spec = _spec(dimension)
    where = {"field": field, "file": file}

    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        try:
            number = float(value)
        except OverflowError:  # an integer beyond the float range
            raise UnitError(f"expected a finite {spec.label}, got an integer of {len(str(abs(int(value))))} digits",
                            **where) from None
    elif isinstance(value, str):
        text = value.strip()
        try:
            number = float(text)  # "1.2", "1e3": a plain number, already SI
        except ValueError:
            number = _parse_with_unit(text, value, dimension, spec, where)
    else:
        raise UnitError(f"expected {_a(spec.label)} as a number or a string like "
                        f"{spec.example!r}, got {value!r}", **where)

    if not math.isfinite(number):
        raise UnitError(f"expected a finite {spec.label}, got {value!r}", **where)
    if dimension == "temperature" and number < -273.15:
        raise UnitError(f"expected a temperature above absolute zero (-273.15 degC), got {value!r}", **where)
    return number


def to_si_array(values: Iterable[Any], dimension: Dimension, *, field: str | None = None,
                file: str | PathLike[str] | None = None) -> np.ndarray:
    """Convert a sequence of numbers or unit strings to a 1-D float array in SI.

    Each element is converted with :func:`to_si`; an error names the element as
    ``field[i]``.  Returns a ``float64`` array of shape ``(len(values),)``.
    """
    import numpy as np

    spec = _spec(dimension)
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise UnitError(f"expected a list of {spec.label} values, got {values!r}",
                        field=field, file=file)
    converted = [
        to_si(item, dimension, field=f"{field or ''}[{index}]", file=file)
        for index, item in enumerate(values)
    ]
    return np.asarray(converted, dtype=np.float64)


def _spec(dimension: str) -> _Dimension:
    try:
        return DIMENSIONS[dimension]
    except KeyError:
        known = ", ".join(DIMENSIONS)
        raise ValueError(f"unknown dimension {dimension!r}; known: {known}") from None


def _a(label: str) -> str:
    return ("an " if label[0] in "aeiou" else "a ") + label


def _parse_with_unit(text: str, original: str, dimension: str, spec: _Dimension,
                     where: dict) -> float:
    expected = f"{_a(spec.label)} [{spec.unit}], e.g. {spec.example!r}"
    match = _NUMBER_THEN_UNIT.fullmatch(text)
    if match is None or not match["unit"]:
        raise UnitError(f"cannot read {original!r}: expected {expected}", **where)

    factor = _PLAIN_UNITS.get(dimension, {}).get(match["unit"])
    if factor is not None:
        return float(match["number"]) * factor
    registry = _registry()
    try:
        quantity = registry.Quantity(float(match["number"]), match["unit"])
    except Exception as exc:  # pint raises many kinds on malformed unit expressions
        unknown = getattr(exc, "unit_names", None)  # set by pint.UndefinedUnitError
        unknown = (unknown,) if isinstance(unknown, str) else unknown
        detail = f" (unknown unit {', '.join(map(repr, unknown))})" if unknown else ""
        raise UnitError(f"cannot read the unit in {original!r}{detail}; expected {expected}",
                        **where) from exc

    _refuse_cycle_radian_mixups(quantity, original, dimension, spec, where)
    if (dimension in _ANGULAR and quantity.dimensionality == registry.Quantity(1.0, spec.unit).dimensionality
            and "radian" not in dict(quantity.to_root_units().unit_items())):
        # pint reads radians as dimensionless: "1500 1/min" would pass as 1500 rad/min, where a
        # test rig's 1/min counts revolutions (the record readers take it as rpm, by name)
        raise UnitError(f"{original!r} has no angle in its unit, so it may count revolutions or radians; "
                        f"write {_a(spec.label)} with its angle (rpm, rev, rad, deg), e.g. {spec.example!r}",
                        **where)
    if dimension in _PER_ANGLE and not any(
            name in ("radian", "degree", "revolution", "turn", "arcminute", "arcsecond", "gradian")
            for name, _ in quantity.unit_items()):
        # pint reads radians as dimensionless: "600 N*m" would pass as 600 N*m/rad
        raise UnitError(f"{original!r} has no angle in its unit; {_a(spec.label)} is per angle, e.g. "
                        f"{spec.example!r}", **where)
    try:
        return float(quantity.to(spec.unit).magnitude)
    except Exception as exc:  # DimensionalityError, OffsetUnitCalculusError
        raise UnitError(f"expected {expected}, got {original!r}", **where) from exc


_PER_ANGLE = ("rotational_stiffness", "rotational_damping")


def _refuse_cycle_radian_mixups(quantity: pint.Quantity, original: str, dimension: str,
                                spec: _Dimension, where: dict) -> None:
    """Refuse Hz for angular speeds and angle units for frequencies (2π errors in pint)."""
    if dimension in _ANGULAR and any(name.endswith("hertz") for name, _ in quantity.unit_items()):
        raise UnitError(f"{original!r} is ambiguous for {_a(spec.label)}: Hz counts cycles, "
                        f"not radians; write it as rev/s, rpm or rad/s, e.g. {spec.example!r}",
                        **where)
    if dimension == "frequency" and any(
        name == "radian" for name, _ in quantity.to_root_units().unit_items()
    ):
        raise UnitError(f"{original!r} is an angular speed, expected a frequency in Hz, "
                        f"e.g. {spec.example!r} (f = omega / 2 pi)", **where)
