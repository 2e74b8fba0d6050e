"""Canonical channel names, their dimensions, default aliases, and unit conversion.

Every reader maps the channels of a file onto these canonical names and converts them
to SI (temperature in °C, as everywhere in judderlab) here, at the edge:

===============  =======================  ========  ========  ===========================
canonical name   dimension                unit      required  meaning
===============  =======================  ========  ========  ===========================
``time``         time                     s         yes       sample time
``motor_speed``  angular_velocity         rad/s     yes       motor (driving) side speed
``disc_speed``   angular_velocity         rad/s     yes       disc / inertia side speed
``torque``       torque                   N*m       yes       shaft (clutch) torque
``normal_force`` force                    N         no        clutch normal (clamp) force
``temperature``  temperature              degC      no        pressure-plate temperature
``condition``    (text label)             --        no        test condition, per sample
===============  =======================  ========  ========  ===========================

Vehicle launch recordings (:data:`VEHICLE_CHANNELS`, none required by the readers; a
reader loads them only when ``columns=`` names them, so the default selection of a
dynamometer record is unchanged; :mod:`judderlab.launches` asks for them):

=============================  ================  =======  ==============================
canonical name                 dimension         unit     meaning
=============================  ================  =======  ==============================
``engine_speed``               angular_velocity  rad/s    engine (flywheel ring gear)
``gearbox_speed``              angular_velocity  rad/s    gearbox input (clutch disc)
``longitudinal_acceleration``  acceleration      m/s^2    raw seat accelerometer
``housing_temperature``        temperature       degC     clutch-housing thermocouple
``pedal``                      dimensionless     (0-1)    accelerator pedal / throttle
=============================  ================  =======  ==============================

Channel maps
------------
A channel map is a ``{native name: canonical name}`` mapping.  Names given in the map
are taken first; the remaining canonical channels are then looked up in
:data:`DEFAULT_ALIASES`, comparing names case-insensitively with spaces, hyphens and
underscores treated alike (``"Motor Speed"`` matches ``motor_speed``).  An alias
followed by a unit of its channel's dimension (:data:`NAME_UNITS`: ``disc_speed_rpm``,
``disc_speed_rad_s``, ``torque_Nm``, ``torque_N_m``, ``n_motor_1_min``, ``temperature_degC``;
or any unit in brackets or parentheses at the end: ``disc speed (rad/s)``) matches too,
when no channel has the alias itself; the values are then read in that unit.  A channel
named by an alias followed by something that is not a unit of its dimension
(``disc_speed_m_s``, ``temperature (oil)``) is not read: the error for a missing
required channel names it, and for an optional one a warning does.  Two native channels
matching the same canonical name is an error, never a silent choice.

Units
-----
A unit string is converted with :func:`judderlab.units.to_si`, after the spellings in
:data:`UNIT_ALIASES` are rewritten (``"Nm"`` would otherwise be read by pint as a
nanometre, and ``"U/min"``, ``"1/min"`` mean revolutions per minute on German test rigs).
A channel without any unit information is read in the unit its name states
(:data:`NAME_UNITS`: ``engine_rpm`` in rpm), else taken as already SI, listed under
``metadata["units_assumed_si"]`` and warned about (:class:`judderlab.errors.JudderlabWarning`).
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Iterable, Mapping
from os import PathLike, fspath
from typing import NamedTuple

import numpy as np

from judderlab.errors import InputFileError, JudderlabWarning, UnitError
from judderlab.units import DIMENSIONS, to_si

__all__ = [
    "Channel",
    "CHANNELS",
    "VEHICLE_CHANNELS",
    "ALL_CHANNELS",
    "REQUIRED",
    "NUMERIC",
    "DEFAULT_ALIASES",
    "UNIT_ALIASES",
    "resolve_channels",
    "unit_conversion",
    "apply_conversion",
]


class Channel(NamedTuple):
    name: str
    dimension: str | None  # None: a text label, not converted
    si_unit: str
    required: bool
    description: str


CHANNELS: dict[str, Channel] = {
    c.name: c
    for c in (
        Channel("time", "time", "s", True, "sample time"),
        Channel("motor_speed", "angular_velocity", "rad/s", True, "motor (driving) side speed"),
        Channel("disc_speed", "angular_velocity", "rad/s", True, "disc / inertia side speed"),
        Channel("torque", "torque", "N*m", True, "shaft (clutch) torque"),
        Channel("normal_force", "force", "N", False, "clutch normal (clamp) force"),
        Channel("temperature", "temperature", "degC", False, "pressure-plate temperature"),
        Channel("condition", None, "", False, "test condition label, one per sample"),
    )
}
"""The canonical channels, in the order records and writers use."""

VEHICLE_CHANNELS: dict[str, Channel] = {
    c.name: c
    for c in (
        Channel("engine_speed", "angular_velocity", "rad/s", False,
                "engine (flywheel) speed, vehicle launches"),
        Channel("gearbox_speed", "angular_velocity", "rad/s", False,
                "gearbox input (clutch disc) speed, vehicle launches"),
        Channel("longitudinal_acceleration", "acceleration", "m/s^2", False,
                "vehicle longitudinal acceleration (raw accelerometer), vehicle launches"),
        Channel("housing_temperature", "temperature", "degC", False,
                "clutch-housing temperature, vehicle launches"),
        Channel("pedal", "dimensionless", "", False,
                "accelerator pedal / throttle position as a fraction 0-1, vehicle launches"),
    )
}
"""Canonical channels of vehicle launch recordings; loaded only when asked for by
``columns=`` (a reader's default selection stays :data:`CHANNELS`)."""

ALL_CHANNELS: dict[str, Channel] = {**CHANNELS, **VEHICLE_CHANNELS}
"""Every canonical channel: the dynamometer ones, then the vehicle ones."""

REQUIRED: tuple[str, ...] = tuple(n for n, c in CHANNELS.items() if c.required)
NUMERIC: tuple[str, ...] = tuple(n for n, c in ALL_CHANNELS.items() if c.dimension is not None)

DEFAULT_ALIASES: dict[str, tuple[str, ...]] = {
    "time": ("time", "t", "timestamp", "zeit", "time_s"),
    "motor_speed": ("motor_speed", "motor_speed_rpm", "n_motor", "drive_speed",
                    "input_speed", "engine_speed", "drehzahl_motor", "motordrehzahl"),
    "disc_speed": ("disc_speed", "disk_speed", "inertia_speed", "flywheel_speed",
                   "output_speed", "n_disc", "n_inertia", "drehzahl_schwungmasse"),
    "torque": ("torque", "shaft_torque", "clutch_torque", "friction_torque", "drehmoment"),
    "normal_force": ("normal_force", "clamp_force", "clamp_load", "spring_force",
                     "anpresskraft", "normalkraft"),
    "temperature": ("temperature", "pressure_plate_temperature", "plate_temperature",
                    "temperatur"),
    "condition": ("condition", "label", "condition_label"),
    "engine_speed": ("engine_speed", "engine_rpm", "n_engine", "n_eng", "n_mot", "rpm_engine",
                     "flywheel_ring_gear_speed"),
    "gearbox_speed": ("gearbox_speed", "transmission_speed", "gearbox_input_speed",
                      "input_shaft_speed", "n_gearbox", "n_gear", "getriebedrehzahl"),
    "longitudinal_acceleration": ("longitudinal_acceleration", "longitudinal_accel", "accel",
                                  "acceleration", "accel_x", "acc_x", "a_x", "ax", "a_long",
                                  "beschleunigung"),
    "housing_temperature": ("housing_temperature", "clutch_housing_temperature",
                            "housing_temp", "t_housing", "bell_housing_temperature"),
    "pedal": ("pedal", "accelerator_pedal", "pedal_position", "throttle",
              "throttle_position"),
}
"""Native spellings recognised without a channel map (compared after normalising); each
also followed by a unit of its channel's dimension (``disc_speed_rpm``; see
:func:`resolve_channels`)."""

UNIT_ALIASES: dict[str, str] = {
    "nm": "N*m", "n.m": "N*m", "n m": "N*m", "knm": "kN*m",
    "u/min": "rpm", "1/min": "rpm", "min-1": "rpm", "min^-1": "rpm", "rev/min": "rpm",
    "°c": "degC", "deg c": "degC", "c": "degC", "°f": "degF", "k": "K",
    "g": "g_0",  # an accelerometer's g is standard gravity; only a unit of acceleration
                 # is accepted for the channels that carry units, so grams cannot be meant
}
"""Unit spellings rewritten before pint sees them (keys compared lower-case)."""


def _normalise(name: str) -> str:
    return re.sub(r"[\s_\-]+", "_", name.strip().lower())


def _a_list(names: Iterable[str]) -> str:
    names = list(names)
    return ", ".join(repr(n) for n in names) if names else "(none)"


def resolve_channels(native_names: Iterable[str], channel_map: Mapping[str, str] | None,
                     wanted: Iterable[str], required: Iterable[str], *,
                     file: str | PathLike[str]) -> dict[str, str]:
    """Find the native channel for each wanted canonical channel.

    Parameters
    ----------
    native_names : iterable of str
        The channel names present in the file.
    channel_map : mapping of str to str, optional
        ``{native name: canonical name}``, taken before the default aliases.
    wanted : iterable of str
        Canonical channels to look for.
    required : iterable of str
        Canonical channels that must be found.
    file : str or path
        For error messages.

    Returns
    -------
    dict
        ``{canonical name: native name}`` for the wanted channels found.

    Raises
    ------
    InputFileError
        A map entry naming an unknown canonical channel or a channel not in the file,
        two native channels for one canonical name, or a missing required channel
        (the message lists the channels found, and names a channel that is an alias
        followed by a unit judderlab cannot read: ``disc_speed_m_s``).

    Warns
    -----
    JudderlabWarning
        A wanted optional channel not found while a channel is named by one of its
        aliases followed by something that is not a unit of its dimension
        (``clamp_force_N_m``): that channel is not read, and the warning says so.
    """
    native = list(native_names)
    wanted = [w for w in wanted]
    found: dict[str, str] = {}
    for native_name, canonical in (channel_map or {}).items():
        if canonical not in ALL_CHANNELS:
            raise InputFileError(f"channel map names unknown canonical channel {canonical!r}; "
                                 f"known: {_a_list(ALL_CHANNELS)}", file=file, channel=native_name)
        if native_name not in native:
            raise InputFileError(f"channel in the channel map (for {canonical!r}) not found; "
                                 f"channels found: {_a_list(native)}",
                                 file=file, channel=native_name)
        if canonical in found:
            raise InputFileError(f"channel map gives two channels for {canonical!r}: "
                                 f"{found[canonical]!r} and {native_name!r}",
                                 file=file, channel=canonical)
        if canonical in wanted:
            found[canonical] = native_name
    by_norm: dict[str, list[str]] = {}
    by_base: dict[str, list[tuple[str, _Reading]]] = {}  # alias -> ('<alias>_<unit>', its reading)
    words: dict[str, list[str]] = {}  # name -> its lower-case words
    for name in native:
        by_norm.setdefault(_normalise(name), []).append(name)
        spelt = _words(name, lower=False)
        words[name] = [w.lower() for w in spelt]
        for reading in _readings(name, spelt):
            by_base.setdefault(reading.base, []).append((name, reading))
    taken = set(found.values()) | set((channel_map or {}).keys())
    exact = {n for c in wanted for alias in DEFAULT_ALIASES[c] for n in by_norm.get(alias, [])}  # never by unit
    for canonical in wanted:
        if canonical in found:
            continue
        matches = [n for alias in DEFAULT_ALIASES[canonical]
                   for n in by_norm.get(alias, []) if n not in taken]
        if not matches:  # an alias followed by a unit of the channel's dimension: disc_speed_rpm, torque_N_m
            dimension = ALL_CHANNELS[canonical].dimension
            matches = [n for alias in DEFAULT_ALIASES[canonical]
                       for n, reading in by_base.get(alias, [])
                       if n not in taken and n not in exact and _fits(reading, dimension)]
            matches = list(dict.fromkeys(matches))  # one name read two ways (n_m, m) counts once
        if len(matches) > 1:
            raise InputFileError(f"several channels match {canonical!r}: {_a_list(matches)}; "
                                 "choose one with a channel map", file=file, channel=canonical)
        if matches:
            found[canonical] = matches[0]
            taken.add(matches[0])
    missing = [c for c in required if c not in found]
    if missing:
        dimension = ALL_CHANNELS[missing[0]].dimension
        unit = next((w for w, (_, d) in NAME_UNITS.items() if d == dimension), None)
        also = f", each also followed by its unit, e.g. '{missing[0]}_{unit}'" if unit else ""
        hints = "".join(f"; {name!r} {hint}" for name, hint in _unit_hints(missing[0], words, by_norm, taken))
        raise InputFileError(
            f"required channel not found (known aliases: {_a_list(DEFAULT_ALIASES[missing[0]])}{also}); "
            f"channels found: {_a_list(native)}{hints}; map one with channel_map={{native: "
            f"{missing[0]!r}}}", file=file, channel=missing[0])
    for canonical in wanted:
        if canonical not in found:
            hints = list(_unit_hints(canonical, words, by_norm, taken))
            if len(hints) > _MAX_HINT_WARNINGS:  # a bank of channels (temperature_1 .. temperature_8): one warning
                name, hint = hints[0]
                warnings.warn(JudderlabWarning(
                    f"{fspath(file)}: {len(hints)} channels not read as {canonical} ({_a_list(n for n, _ in hints[:4])}"
                    f", ...): each starts with one of its aliases but is not followed by a unit of it, e.g. "
                    f"{name!r} {hint}; if one is the {canonical}, map it with channel_map={{{name!r}: "
                    f"{canonical!r}}} and give its unit"), stacklevel=3)
                continue
            for name, hint in hints:
                warnings.warn(JudderlabWarning(
                    f"{fspath(file)}: {name}: not read as {canonical}: it {hint}; if it is the {canonical}, "
                    f"map it with channel_map={{{name!r}: {canonical!r}}} and give its unit"),
                    stacklevel=3)
    return {c: found[c] for c in ALL_CHANNELS if c in found}


#: Channels of one optional canonical channel not read (an alias followed by no unit of it)
#: warned about one by one; more are one warning naming the first few.
_MAX_HINT_WARNINGS = 3


#: Units a channel name may end with (``engine_rpm``, ``torque_Nm``, ``disc_speed_rad_s``,
#: ``torque_N_m``, ``temp_degC``), as its lower-case words (:func:`_words`: ``rad/s``,
#: ``rad_s`` and ``rad s`` are all ``"rad s"``), with the unit they are read in and its
#: dimension. A unit-less channel whose name states one is read in it (not as SI); a
#: name stating a unit of another dimension (``torque_rpm``) is refused. The longest
#: spelling is taken first, so ``rad_s`` is radians per second, never a time in
#: seconds; a unit in brackets or parentheses at the end of the name (``disc speed
#: (rad/s)``) is read as any unit string is (:func:`unit_conversion`). The
#: linear-velocity spellings belong to no channel: they are here so that a speed in
#: ``m/s`` is refused as one, not read as a time in ``s``.
NAME_UNITS: dict[str, tuple[str, str]] = {  # the first of each dimension: the example in messages
    "rpm": ("rpm", "angular_velocity"), "rad s": ("rad/s", "angular_velocity"),
    "1 min": ("rpm", "angular_velocity"), "u min": ("rpm", "angular_velocity"),
    "upm": ("rpm", "angular_velocity"), "min 1": ("rpm", "angular_velocity"),
    "rev min": ("rpm", "angular_velocity"), "rads": ("rad/s", "angular_velocity"),
    "radps": ("rad/s", "angular_velocity"), "rad sec": ("rad/s", "angular_velocity"),
    "deg s": ("deg/s", "angular_velocity"),
    "ms": ("ms", "time"), "s": ("s", "time"), "msec": ("ms", "time"), "sec": ("s", "time"),
    "min": ("min", "time"),
    "nm": ("N*m", "torque"), "n m": ("N*m", "torque"), "n*m": ("N*m", "torque"), "n·m": ("N*m", "torque"),
    "knm": ("kN*m", "torque"), "kn m": ("kN*m", "torque"),
    "n": ("N", "force"), "kn": ("kN", "force"), "newton": ("N", "force"), "dan": ("daN", "force"),
    "degc": ("degC", "temperature"), "deg c": ("degC", "temperature"), "°c": ("degC", "temperature"),
    "c": ("degC", "temperature"), "degf": ("degF", "temperature"), "°f": ("degF", "temperature"),
    "kelvin": ("K", "temperature"), "k": ("K", "temperature"),
    "m s2": ("m/s^2", "acceleration"), "m s^2": ("m/s^2", "acceleration"), "m s²": ("m/s^2", "acceleration"),
    "mps2": ("m/s^2", "acceleration"), "g": ("g_0", "acceleration"),
    "%": ("percent", "dimensionless"), "pct": ("percent", "dimensionless"),
    "percent": ("percent", "dimensionless"),
    "m s": ("m/s", "linear_velocity"), "km h": ("km/h", "linear_velocity"), "mps": ("m/s", "linear_velocity"),
}
_MAX_UNIT_WORDS = max(len(k.split()) for k in NAME_UNITS)
#: One-word units that name other things too (``s``, ``n``, ``k``, ``c``, ``g``, ``min``,
#: ``ms``...) are "weak": a name ending in one is not refused for a channel of another
#: dimension, only not read in it. The others, and every unit of several words, are strong.
_STRONG = {"rpm", "upm", "rads", "radps", "nm", "n*m", "n·m", "knm", "kn", "newton", "dan", "degc", "°c",
           "degf", "°f", "kelvin", "mps2", "%", "pct", "percent", "mps"}

# a unit in brackets or parentheses at the end of a name: "disc speed (rad/s)", "torque [N m]"
_TAIL = re.compile(r"^(?P<name>.*?\S)\s*(?:\[(?P<bracket>[^\[\]]*)\]|\((?P<paren>[^()]*)\))$")


_SEPARATORS = re.compile(r"[\s_\-.\[\]()/]+")


def _words(native: str, *, lower: bool = True) -> list[str]:
    """The lower-case words of a channel name, as :func:`unit_from_name` reads them."""
    text = native.strip()
    return [w for w in _SEPARATORS.split(text.lower() if lower else text) if w]


class _Reading(NamedTuple):
    """One way to read a channel name as a channel name followed by a unit."""

    base: str              # the name before the unit, as aliases are written ("disc_speed")
    text: str              # the unit as the name spells it ("rad s"; in brackets: as written)
    unit: str | None       # the unit to read the values in; None for empty brackets
    dimension: str | None  # the unit's dimension; None for a unit in brackets (known when converted)
    strong: bool           # cannot mean anything but a unit (refused for another dimension)


def _readings(native: str, spelt: list[str] | None = None) -> list[_Reading]:
    """The ways to read ``native`` (its words as written: ``spelt``) as a name followed by a
    unit, the longest unit first."""
    match = _TAIL.match(native.strip()) if native.rstrip().endswith((")", "]")) else None
    if match:
        text = (match["bracket"] if match["bracket"] is not None else match["paren"]).strip()
        base = "_".join(_words(match["name"]))
        return [_Reading(base, text, text or None, None, True)] if base else []
    spelt = _words(native, lower=False) if spelt is None else spelt
    words = [w.lower() for w in spelt]
    out = []
    for k in range(min(_MAX_UNIT_WORDS, len(words) - 1), 0, -1):
        key = " ".join(words[-k:])
        if key in NAME_UNITS:
            unit, dimension = NAME_UNITS[key]
            out.append(_Reading("_".join(words[:-k]), " ".join(spelt[-k:]), unit, dimension,
                                k > 1 or key in _STRONG))
    return out


def _fits(reading: _Reading, dimension: str | None) -> bool:
    """Whether the unit of ``reading`` is one of ``dimension`` (a unit in brackets: read by pint)."""
    if reading.dimension is not None:
        return reading.dimension == dimension
    if reading.unit is None or dimension is None:
        return reading.unit is None  # empty brackets: no unit (SI, warned); a label takes no unit
    try:
        to_si(f"1 {UNIT_ALIASES.get(reading.unit.lower(), reading.unit)}", dimension)
    except UnitError:
        return False
    return True


def _unit_hints(canonical: str, words_of: dict[str, list[str]], by_norm: dict[str, list[str]],
                taken: set[str]) -> list[tuple[str, str]]:
    """``(name, why)`` (``"starts with the alias ..., but ..."``) for the channels not taken
    whose name is an alias of ``canonical`` followed by something that is not a unit of its
    dimension: ``disc_speed_1_s_x``, ``torque_rpm``, ``disc speed (rad)``. Channels named by
    an alias of any channel, or by one followed by a unit of that channel's dimension, are
    left out (they are other channels). ``words_of``: the channels' words (:func:`_words`),
    ``by_norm``: the channels by normalised name."""
    spec = ALL_CHANNELS[canonical]
    if spec.dimension is None:
        return []
    label = DIMENSIONS[spec.dimension].label
    heads = [(alias, alias.split("_")) for alias in DEFAULT_ALIASES[canonical]]
    firsts = {head[0] for _, head in heads}
    others = {n for norm, names in by_norm.items() if norm in _ANY_ALIAS for n in names}
    out = []
    for name, words in words_of.items():
        if len(words) < 2 or words[0] not in firsts or name in taken or name in others:
            continue
        if not any(len(words) > len(head) and words[:len(head)] == head for _, head in heads):
            continue
        readings = _readings(name)
        if any(c != canonical and _fits(r, ALL_CHANNELS[c].dimension)
               for r in readings for c in _ANY_ALIAS.get(r.base, ())):
            continue  # another channel's, in a unit of its own
        for alias, head in heads:
            if len(words) <= len(head) or words[:len(head)] != head:
                continue
            reading = next((r for r in readings if r.base == alias), None)
            if reading is not None and reading.dimension is not None:
                what = (f"its unit {reading.text!r} is {_an(DIMENSIONS[reading.dimension].label)}, "
                        f"not {_an(label)}")
            elif reading is not None:
                what = f"{reading.text!r} is not a unit of {label}"
            else:
                rest = " ".join(_words(name, lower=False)[len(head):])
                what = (f"{rest!r} after it is not a unit of {label} judderlab reads from a name "
                        f"(e.g. {', '.join(_examples(spec.dimension))})")
            out.append((name, f"starts with the alias {alias!r}, but {what}"))
            break
    return out


def _an(label: str) -> str:
    return f"an {label}" if label[:1] in "aeiou" else f"a {label}"


def _examples(dimension: str) -> list[str]:
    return [repr(k.replace(" ", "_")) for k, (_, d) in NAME_UNITS.items() if d == dimension][:4]


_ANY_ALIAS: dict[str, dict[str, None]] = {}
for _c, _aliases in DEFAULT_ALIASES.items():
    for _alias in _aliases:
        _ANY_ALIAS.setdefault(_alias, {})[_c] = None
del _c, _aliases, _alias


def unit_from_name(native: str | None, canonical: str, *, file=None) -> str | None:
    """The unit a channel's name states (:data:`NAME_UNITS`, or in brackets at its end), or None.

    A unit in brackets or parentheses is returned as written (``unit_conversion`` reads and
    checks it); a spelling of :data:`NAME_UNITS` as the unit it stands for.

    Raises
    ------
    InputFileError
        The name states a unit of another dimension than the channel's (``torque_rpm``).
    """
    spec = ALL_CHANNELS[canonical]
    if not native or spec.dimension is None:
        return None
    readings = _readings(native)
    if not readings:
        return None
    aliases = DEFAULT_ALIASES[canonical]
    reading = next((r for r in readings if r.base in aliases and r.dimension in (None, spec.dimension)),
                   readings[0])
    if reading.dimension is not None and reading.dimension != spec.dimension:
        if reading.strong:
            raise InputFileError(f"the channel name states the unit {reading.text!r}, which is not "
                                 f"{spec.dimension} ({canonical}); give the unit explicitly (units row, "
                                 "[unit] in the header or the channel map)", file=file, channel=native)
        return None
    return reading.unit


def unit_conversion(unit: str | None, canonical: str, *, file: str | PathLike[str],
                    native: str | None = None) -> tuple[float, float]:
    """``(scale, offset)`` such that ``si = scale * value + offset`` for a channel.

    ``unit`` None or blank means the values are already SI (``(1.0, 0.0)``).  The offset
    is non-zero only for temperatures in K or °F.

    Raises
    ------
    InputFileError
        For an unknown unit or one of the wrong dimension; ``channel`` is the native name.
    """
    spec = ALL_CHANNELS[canonical]
    if spec.dimension is None or unit is None or not unit.strip():
        return 1.0, 0.0
    text = UNIT_ALIASES.get(unit.strip().lower(), unit.strip())
    try:
        zero = to_si(f"0 {text}", spec.dimension)
        one = to_si(f"1 {text}", spec.dimension)
    except UnitError as exc:
        label = native or canonical
        also = f" ({canonical})" if native and native != canonical else ""
        detail = exc.message.replace(repr(f"0 {text}"), repr(unit))
        raise InputFileError(f"unit {unit!r}{also} not usable: {detail}",
                             file=file, channel=label) from None
    return one - zero, zero


def apply_conversion(values: np.ndarray, scale: float, offset: float) -> np.ndarray:
    """``scale * values + offset`` as a new float64 array (exact copy when (1, 0))."""
    values = np.asarray(values, dtype=np.float64)
    if scale == 1.0 and offset == 0.0:
        return values.copy()
    out = values * scale
    if offset != 0.0:
        out += offset
    return out
