"""Numbers formatted for people: significant digits by quantity, units always, no ``-0``.

Everything a person reads — the HTML report, the command-line tables, plot titles —
goes through these functions; the raw values stay in the JSON and CSV files.

Rules
-----
* at most :data:`MAX_SIGNIFICANT` (4) significant digits, however many decimals a
  column asks for (``fixed(12.697334, 4)`` is ``"12.70"``, ``fixed(7743.2, 1)`` is
  ``"7743"``);
* a value that rounds to zero is ``"0"``-like without a sign (never ``"-0.0000"``);
* a quantity is printed with its unit (:func:`quantity`), the unit inferred from a
  record key's suffix where there is one (:func:`by_key`: ``_Nms`` N·m·s/rad, ``_rad_s``
  rad/s, ``_ms2`` m/s², ...);
* counts take the right plural (:func:`plural`: "1 launch", "2 launches");
* None, NaN and infinities are ``"n/m"`` (not measurable).

Examples
--------
>>> fixed(12.697334128448375, 2)
'12.70'
>>> fixed(-0.0000004, 4, signed=True)
'0.0000'
>>> sig(52.35987755982988)
'52.36'
>>> quantity(12.697334128448375, "m/s²", decimals=2)
'12.70 m/s²'
>>> plural(1, "launch")
'1 launch'
>>> by_key("speeds_rad_s", [52.35987755982988])
'52.36 rad/s (500 rpm)'
"""

from __future__ import annotations

import math
import numbers
import re

__all__ = [
    "MAX_SIGNIFICANT",
    "UNIT_SUFFIXES",
    "by_key",
    "count_significant",
    "fixed",
    "numbers_in_text",
    "plural",
    "quantity",
    "scalar",
    "short",
    "sig",
    "value_text",
]

MAX_SIGNIFICANT = 4  # significant digits a person is shown in a report or summary

NOT_MEASURABLE = "n/m"

# record-key suffix -> (unit shown, decimals or None for significant digits); longest first
UNIT_SUFFIXES = (
    ("_Nms_per_s_per_m", "N·m·s/rad per s/m", None),
    ("_per_s_per_m", "per s/m", None),
    ("_s_per_m", "s/m", None),
    ("_m_per_s", "m/s", None),
    ("_W_cm2", "W/cm²", 1),
    ("_rad_s", "rad/s", None),
    ("_per_s", "1/s", None),
    ("_degC", "°C", 0),
    ("_Nms", "N·m·s/rad", 3),
    ("_ms2", "m/s²", 2),
    ("_rpm", "rpm", 0),
    ("_hz", "Hz", 1),
    ("_Hz", "Hz", 1),
    ("_Nm", "N·m", None),
    ("_rad", "rad", None),
    ("_kg", "kg", None),
    ("_J", "J", 0),
    ("_W", "W", 0),
    ("_N", "N", 0),
    ("_k", "K", 1),
    ("_K", "K", 1),
    ("_c", "°C", 0),
    ("_m", "m", None),
    ("_s", "s", None),
)


def _finite(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def _unsigned_zero(text: str) -> str:
    """``"-0.000"`` -> ``"0.000"``; any other text unchanged."""
    if text.startswith(("-", "+")) and re.fullmatch(r"[-+]0(\.0*)?", text):
        return text[1:]
    return text


def count_significant(text: str) -> int:
    """Significant digits of a number written as text (``"0.002666"`` -> 4, ``"100.0"`` -> 4).

    Leading zeros do not count; trailing zeros after a decimal point do; an exponent is
    ignored.
    """
    mantissa = re.split(r"[eE]", text.strip().lstrip("+-"))[0]
    digits = mantissa.replace(".", "").lstrip("0")
    if "." not in mantissa:
        digits = digits.rstrip("0") or digits
    return len(digits)


def sig(value, digits: int = MAX_SIGNIFICANT, *, signed: bool = False) -> str:
    """``value`` with ``digits`` significant digits in fixed notation (scientific below 1e-4
    or from 1e6 on), trailing zeros kept, never ``-0``.

    Parameters
    ----------
    value : float or int or None
    digits : int  significant digits (1 .. 4 for people).
    signed : bool  a ``+`` before positive values (gradients, margins).
    """
    if value is None or isinstance(value, bool) or not _finite(value):
        return NOT_MEASURABLE if not isinstance(value, bool) else ("yes" if value else "no")
    digits = max(1, min(int(digits), MAX_SIGNIFICANT))
    if isinstance(value, int) and abs(value) < 10 ** MAX_SIGNIFICANT:
        text = str(value)
    elif value == 0:
        text = "0"
    else:
        exponent = math.floor(math.log10(abs(value)))
        if exponent < -4 or exponent >= 6:
            text = f"{value:.{digits - 1}e}"
        else:
            decimals = max(0, digits - 1 - exponent)
            text = f"{value:.{decimals}f}"
            # rounding may add a digit (9.9996 -> 10.000): one decimal fewer
            if count_significant(text) > digits and decimals > 0:
                text = f"{value:.{decimals - 1}f}"
            if float(text) == 0:
                text = "0"
    text = _unsigned_zero(text)
    if signed and not text.startswith("-") and text != "0":
        text = "+" + text
    return text


def short(value, digits: int = MAX_SIGNIFICANT, *, signed: bool = False) -> str:
    """:func:`sig` without trailing zeros: ``short(2.25)`` -> ``"2.25"``, ``short(600.0)`` -> ``"600"``."""
    text = sig(value, digits, signed=signed)
    if "." in text and "e" not in text:
        text = text.rstrip("0").rstrip(".")
    elif "e" in text:
        mantissa, exponent = text.split("e")
        if "." in mantissa:
            mantissa = mantissa.rstrip("0").rstrip(".")
        text = f"{mantissa}e{exponent}"
    return text


def fixed(value, decimals: int = 4, *, signed: bool = False, max_significant: int = MAX_SIGNIFICANT) -> str:
    """``value`` with ``decimals`` decimals, but never more than ``max_significant``
    significant digits (large values lose decimals), never ``-0.000``.

    A column of a table keeps one number of decimals (``fixed(0.0206, 4)`` is
    ``"0.0206"``); a value too large for that (``fixed(172.876, 2)``) is cut to
    ``"172.9"``. None and non-finite values are ``"n/m"``; booleans ``"yes"``/``"no"``;
    other objects their ``str``.
    """
    if value is None:
        return NOT_MEASURABLE
    if isinstance(value, bool):
        return "yes" if value else "no"
    if not isinstance(value, numbers.Real):
        return str(value)
    if not math.isfinite(value):
        return NOT_MEASURABLE
    decimals = max(0, int(decimals))
    if value != 0:
        exponent = math.floor(math.log10(abs(value)))
        decimals = min(decimals, max(0, max_significant - 1 - exponent))
    text = f"{value:+.{decimals}f}" if signed else f"{value:.{decimals}f}"
    if count_significant(text) > max_significant and decimals > 0:  # 9.9996 -> 10.000
        text = f"{value:+.{decimals - 1}f}" if signed else f"{value:.{decimals - 1}f}"
    return _unsigned_zero(text)


def quantity(value, unit: str, *, decimals: int | None = None, digits: int = MAX_SIGNIFICANT,
             signed: bool = False) -> str:
    """A number and its unit: ``quantity(4.8, "m/s²", decimals=2)`` -> ``"4.80 m/s²"``.

    ``decimals`` None: ``digits`` significant digits. A value that is not measurable is
    ``"n/m"`` without the unit.
    """
    text = sig(value, digits, signed=signed) if decimals is None else fixed(value, decimals, signed=signed)
    if text == NOT_MEASURABLE or not unit:
        return text
    return f"{text} {unit}"


def plural(count: int, singular: str, plural_form: str | None = None) -> str:
    """``"1 launch"``, ``"2 launches"``, ``"0 cases"`` (``plural_form`` for irregular words)."""
    if plural_form is None:
        if singular.endswith(("s", "x", "ch", "sh")):
            plural_form = singular + "es"
        elif singular.endswith("y") and singular[-2:-1] not in "aeiou":
            plural_form = singular[:-1] + "ies"
        else:
            plural_form = singular + "s"
    return f"{count} {singular if count == 1 else plural_form}"


def scalar(value) -> str:
    """One value of a summary table: floats with 4 significant digits, the rest as text."""
    if isinstance(value, float):
        return short(value)
    if value is None:
        return "—"
    return str(value)


def _unit_of(key: str):
    for suffix, unit, decimals in UNIT_SUFFIXES:
        if key.endswith(suffix):
            return unit, decimals
    return None, None


def by_key(key: str, value) -> str:
    """A record value as text with the unit its key's suffix names.

    ``by_key("R_Nms", 0.33419)`` -> ``"0.334 N·m·s/rad"``; a speed in rad/s is followed
    by its rpm (``"52.36 rad/s (500 rpm)"``); lists are joined with commas; a key
    without a known suffix gets the number alone (4 significant digits).
    """
    if isinstance(value, (list, tuple)):
        return ", ".join(by_key(key, v) for v in value) if value else "—"
    if isinstance(value, dict):
        return value_text(value)
    if not _finite(value):
        return scalar(value)
    unit, decimals = _unit_of(key)
    if unit is None:
        return short(value) if isinstance(value, float) else str(value)
    text = f"{short(value)} {unit}" if decimals is None else quantity(value, unit, decimals=decimals)
    if unit == "rad/s":
        text += f" ({short(value * 60.0 / (2.0 * math.pi))} rpm)"
    return text


def _label(key: str) -> str:
    """A record key as words: its unit suffix dropped, underscores as spaces."""
    for suffix, _, _ in UNIT_SUFFIXES:
        if key.endswith(suffix) and len(key) > len(suffix):
            key = key[: -len(suffix)]
            break
    return key.replace("_", " ")


def value_text(value, key: str = "") -> str:
    """Any settings value as one line for people: ``{"calibration": 2.25, "search_hz": [5, 20]}``
    -> ``"calibration 2.25; search 5.0 Hz, 20.0 Hz"`` — no braces, quotes or JSON.

    Nested tables are written ``name (key value; ...)``; None is a dash.
    """
    if value is None:
        return "—"
    if isinstance(value, dict):
        if not value:
            return "—"
        parts = []
        for k, v in value.items():
            k = str(k)
            if isinstance(v, dict):
                parts.append(f"{_label(k)} ({value_text(v)})")
            else:
                parts.append(f"{_label(k)} {value_text(v, k)}")
        return "; ".join(parts)
    if isinstance(value, (list, tuple)):
        if not value:
            return "—"
        if all(isinstance(v, dict) for v in value):
            return " | ".join(value_text(v) for v in value)
        return ", ".join(value_text(v, key) for v in value)
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, numbers.Real):
        return by_key(key, value)
    return str(value)


_LONG_FLOAT = re.compile(r"(?<![\w.])([-+]?\d+\.\d+(?:[eE][-+]?\d+)?)(?![\w]|\.\d)")


def numbers_in_text(text: str, digits: int = MAX_SIGNIFICANT) -> str:
    """``text`` with every decimal number cut to ``digits`` significant digits.

    For texts that embed numbers, e.g. a friction law's text:
    ``numbers_in_text("linear(mu0=0.430904, gradient=-0.0131196)")`` ->
    ``"linear(mu0=0.4309, gradient=-0.01312)"``. Numbers already short enough are kept
    as written.
    """
    def cut(m):
        raw = m.group(1)
        if count_significant(raw) <= digits:
            return raw
        return short(float(raw), digits)

    return _LONG_FLOAT.sub(cut, str(text))
