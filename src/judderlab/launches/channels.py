"""Reading a launch recording: the vehicle channels, channel-map files, units.

Canonical channels of a launch recording (:data:`judderlab.io.channels.VEHICLE_CHANNELS`):
``time`` [s], ``engine_speed`` [rad/s], ``gearbox_speed`` [rad/s],
``longitudinal_acceleration`` [m/s^2], ``housing_temperature`` [degC] - all required -
and ``pedal`` [0-1], optional. Native names are matched through the default aliases
(``n_engine``, ``accel``, ``t_housing``, ...) or a channel map.

Channel-map file (TOML)::

    # MAP.toml: native name = canonical name
    [channels]
    "n_Mot" = "engine_speed"
    "n_Getr" = "gearbox_speed"
    "ax_Sitz" = "longitudinal_acceleration"
    "T_Glocke" = "housing_temperature"

    [units]            # CSV only: native or canonical name = unit (override the file)
    "ax_Sitz" = "g"

    [launch]           # optional analysis settings
    gear_ratio = 1.0   # engine speed / gearbox channel when locked
    calibration = 2.25 # face / housing temperature
    mode_hz = 11.0     # driveline first mode, centres the judder band

A file holding only ``native = canonical`` pairs (no tables) is read as ``[channels]``.
"""

from __future__ import annotations

import tomllib
from os import PathLike, fspath
from pathlib import Path

from judderlab.errors import InputFileError

__all__ = ["OPTIONAL_CHANNELS", "REQUIRED_CHANNELS", "load_channel_map", "read_launch_record"]

REQUIRED_CHANNELS = ("engine_speed", "gearbox_speed", "longitudinal_acceleration", "housing_temperature")
OPTIONAL_CHANNELS = ("pedal",)
_LAUNCH_KEYS = {"gear_ratio", "calibration", "mode_hz", "cooling_pause_s", "cooling_drop_k"}


def load_channel_map(path: str | PathLike[str]) -> tuple[dict[str, str], dict[str, str], dict]:
    """``(channels, units, launch settings)`` from a channel-map TOML file.

    Raises
    ------
    InputFileError
        unreadable TOML, a value that is not a string, an unknown table or setting.
    """
    file = fspath(path)
    try:
        from judderlab.inputfile import read_input_bytes

        data = tomllib.loads(read_input_bytes(file, "channel map", kind="toml").decode("utf-8-sig"))
    except OSError as exc:
        raise InputFileError(f"cannot open: {exc.strerror or exc}", file=file) from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputFileError(f"not a valid TOML file ({exc})", file=file) from None
    tables = {k for k, v in data.items() if isinstance(v, dict)}
    if not tables:
        data = {"channels": data}
    unknown = set(data) - {"channels", "units", "launch"}
    if unknown:
        raise InputFileError(f"unknown table(s) {sorted(unknown)}; expected [channels], [units], [launch]",
                             file=file)
    out = []
    for table in ("channels", "units"):
        entries = data.get(table, {})
        for key, value in entries.items():
            if not isinstance(value, str):
                raise InputFileError(f"[{table}] {key!r}: expected a string, got {value!r}", file=file)
        out.append(dict(entries))
    launch = dict(data.get("launch", {}))
    bad = set(launch) - _LAUNCH_KEYS
    if bad:
        raise InputFileError(f"[launch]: unknown setting(s) {sorted(bad)}; known: {sorted(_LAUNCH_KEYS)}",
                             file=file)
    for key, value in launch.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputFileError(f"[launch] {key}: expected a number, got {value!r}", file=file)
    return out[0], out[1], launch


def read_launch_record(path: str | PathLike[str], channel_map: dict[str, str] | None = None,
                       units: dict[str, str] | None = None):
    """Read the launch channels of a CSV, TDMS, MDF4 or MAT recording: ``(Record, metadata)``.

    The optional ``pedal`` is loaded when present. ``units`` applies to CSV and MAT only.

    Raises
    ------
    InputFileError
        a required channel missing (the message lists the channels found), bad units, ...
    """
    from judderlab.io import format_of, read

    try:
        fmt = format_of(path)
    except ValueError as exc:
        raise InputFileError(str(exc).split(": ", 1)[-1], file=fspath(path)) from None
    options = {"units": units} if (units and fmt in ("csv", "mat")) else {}
    wanted = list(REQUIRED_CHANNELS) + list(OPTIONAL_CHANNELS)
    try:
        return read(path, channel_map, columns=wanted, **options)
    except InputFileError as exc:
        if exc.channel not in OPTIONAL_CHANNELS or "required channel not found" not in exc.message:
            raise
    return read(path, channel_map, columns=list(REQUIRED_CHANNELS), **options)
