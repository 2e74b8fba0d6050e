"""The units read without pint (judderlab.units._PLAIN_UNITS) give pint's own floats."""

import numpy as np
import pytest

from judderlab import units
from judderlab.units import DIMENSIONS, to_si

_ENTRIES = [(dim, unit, factor) for dim, table in units._PLAIN_UNITS.items() for unit, factor in table.items()]
# numbers as files write them (integers, decimals) and random ones over 24 decades
_RNG = np.random.default_rng(17)
_NUMBERS = [0.0, 1.0, 10.0, 60.0, 150.0, 200.0, 0.363, 0.003, -0.0015, 1800.0] + [
    float(x) for x in _RNG.uniform(-1, 1, 200) * 10.0 ** _RNG.uniform(-12, 12, 200)]


@pytest.mark.parametrize("dim,unit,factor", _ENTRIES)
def test_plain_unit_is_pints_conversion_to_the_bit(dim, unit, factor):
    # exact equality (tolerance 0): the fast path must not change a single result
    registry = units._registry()
    target = DIMENSIONS[dim].unit
    for x in _NUMBERS:
        expected = float(registry.Quantity(x, unit).to(target).magnitude)
        assert x * factor == expected, (dim, unit, x)
        if dim != "temperature" or x >= -273.15:  # below absolute zero is refused (next test)
            assert to_si(f"{x!r} {unit}", dim) == expected


def test_plain_path_does_not_build_the_registry(monkeypatch):
    def refuse():
        raise AssertionError("pint registry built")

    monkeypatch.setattr(units, "_registry", refuse)
    assert to_si("60 degC", "temperature") == 60.0
    assert to_si("10 ms", "time") == 0.01
    assert to_si("200 rpm", "angular_velocity") == 200 * 0.10471975511965977
    with pytest.raises(AssertionError, match="pint registry built"):  # any other spelling: pint
        to_si("10 millisecond", "time")


def test_plain_path_keeps_the_checks():
    from judderlab.errors import UnitError

    with pytest.raises(UnitError, match="absolute zero"):
        to_si("-300 degC", "temperature")
    with pytest.raises(UnitError):  # a unit of another dimension still goes to pint and is refused
        to_si("5 rpm", "time")
