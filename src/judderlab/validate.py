"""One check for a number a caller passes in: :func:`check_number`.

Every public function and dataclass that takes a number (a speed, a damping, a duration,
a count) checks it here, so that all of them accept the same things and refuse the same
things with the same kind of message:

- accepted: any real number type - ``int``, ``float``, numpy scalars such as
  ``np.int64(50)`` or ``np.float32(0.5)``, ``fractions.Fraction``: every
  :class:`numbers.Real`; the value comes back as a plain ``float`` (or ``int``
  with ``integer=True``), so numpy scalar types do not leak into results;
- refused: ``bool`` (``True`` is an int to Python, never a speed), strings, ``None``,
  arrays, NaN, +-inf, an integer too large for a float, and values outside the requested
  range.

The message names the parameter and the value, e.g. ``motor_speed: expected a motor
speed > 0 rad/s, got -5.0``; by default the error is a :class:`~judderlab.errors.ModelError`
whose ``field`` is the parameter name, so the command line reports it like any other bad
input (exit status 2).  Unit strings such as ``"500 rpm"`` are not numbers here: they are
converted at the edges by :func:`judderlab.units.to_si`.
"""

from __future__ import annotations

import math
import numbers

from judderlab.errors import ModelError

__all__ = ["check_number"]


def _fmt(x) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def check_number(value, name: str, *, positive: bool = False, nonnegative: bool = False,
                 minimum: float | None = None, maximum: float | None = None,
                 integer: bool = False, what: str | None = None, unit: str = "",
                 error: type[Exception] = ModelError, field: str | None = None):
    """Return ``value`` as a float (an int with ``integer=True``) after checking it.

    Parameters
    ----------
    value : object
        What the caller passed.
    name : str
        The Python parameter (or attribute) name, used in the message.
    positive, nonnegative : bool
        Require ``value > 0`` or ``value >= 0``.
    minimum, maximum : float, optional
        Inclusive bounds.
    integer : bool
        Require an integral type (``int``, ``np.int64``, ...; not a float such as 2.0) and
        return an ``int``.
    what : str, optional
        What the number is, for the message (``"a motor speed"``); default ``"a number"``
        (``"an integer"`` with ``integer=True``).
    unit : str
        Unit for the message (``"rad/s"``); the value itself is not converted.
    error : exception class
        Raised on a bad value; default :class:`~judderlab.errors.ModelError`.  Classes with
        a ``field`` keyword (ModelError, InputFileError, ...) get ``field``; others get the
        name as a ``"name: "`` prefix.
    field : str, optional
        Where to say the value came from, when that is not ``name`` (e.g. a case label).

    Raises
    ------
    error
        For a bool, a non-number, NaN, inf, a non-integer with ``integer=True``, or a value
        out of range.
    """
    what = what or ("an integer" if integer else "a number")
    bounds = []
    if positive:
        bounds.append("> 0")
    if nonnegative:
        bounds.append(">= 0")
    if minimum is not None:
        bounds.append(f">= {_fmt(minimum)}")
    if maximum is not None:
        bounds.append(f"<= {_fmt(maximum)}")
    expected = " ".join(part for part in ("expected", what, " and ".join(bounds), unit) if part)

    def fail(got: str):
        message = f"{expected}, got {got}"
        where = name if field is None else field
        try:
            return error(message, field=where)
        except TypeError:
            return error(f"{where}: {message}")

    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise fail(repr(value))
    if integer:
        if not isinstance(value, numbers.Integral):
            raise fail(repr(value))
        number = int(value)
        compare = number
    else:
        try:
            number = float(value)
        except OverflowError:  # an integer beyond the float range
            raise fail(f"an integer of {len(str(abs(int(value))))} digits") from None
        if not math.isfinite(number):
            raise fail(repr(value))
        compare = number
    if ((positive and not compare > 0) or (nonnegative and not compare >= 0)
            or (minimum is not None and compare < minimum) or (maximum is not None and compare > maximum)):
        raise fail(repr(value))
    return number
