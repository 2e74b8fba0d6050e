"""The one return shape of every reader: a :class:`Record` plus a metadata dict.

Metadata keys (all readers):

``file`` (str), ``format`` (``"csv"``, ``"tdms"``, ``"mdf4"``),
``channels`` (``{canonical: native name}``), ``units`` (``{canonical: native unit or
None}``), ``units_assumed_si`` (canonical names that had no unit), ``sample_rate``
(median 1/Δt [Hz], None below two samples), ``n_samples``, ``first_sample`` (index of
the record's first sample in the file: 0, or the offset of a chunk),
``nonfinite`` (``{canonical: [(start, stop), ...]}``, half-open sample ranges, indices
counted from the start of the file, of runs of NaN/inf values; channels without any are
left out).  Format modules add their own (``group`` for TDMS, ``header`` for CSV ...).

NaN/inf in a data channel is not an error: the run is reported so the segmenter can
skip the engagements it touches.  In ``time`` it is an error, as is time that does not
strictly increase.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from os import fspath
from pathlib import Path

import numpy as np

from judderlab.errors import InputFileError, RecordDataError
from judderlab.io.channels import (ALL_CHANNELS, CHANNELS, NUMERIC, REQUIRED, apply_conversion,
                                   unit_conversion)

__all__ = ["Record", "nonfinite_runs"]


@dataclass(frozen=True, eq=False)
class Record:
    """Canonical channels of a measurement, float64 arrays in SI, read-only.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Sample time, strictly increasing. [s]
    motor_speed : ndarray or None
        Motor (driving) side speed. [rad/s]
    disc_speed : ndarray or None
        Disc / inertia side speed. [rad/s]
    torque : ndarray or None
        Shaft (clutch) torque. [N*m]
    normal_force : ndarray or None
        Clutch normal force, if recorded. [N]
    temperature : ndarray or None
        Pressure-plate temperature, if recorded. [degC]
    condition : ndarray of str or None
        Condition label, one per sample, if recorded; a missing label (None, NaN of any
        float type, pandas' NA or NaT) is stored as ``""``, no label, as an empty CSV cell
        is (the text ``"None"`` is a label of that name); bytes are decoded as UTF-8.
    engine_speed, gearbox_speed : ndarray or None
        Vehicle launches: engine and gearbox input speed. [rad/s]
    longitudinal_acceleration : ndarray or None
        Vehicle launches: raw longitudinal accelerometer signal. [m/s^2]
    housing_temperature : ndarray or None
        Vehicle launches: clutch-housing temperature. [degC]
    pedal : ndarray or None
        Vehicle launches: accelerator pedal / throttle position, fraction 0-1. [-]

    The readers always fill ``motor_speed``, ``disc_speed`` and ``torque`` unless a
    ``columns=`` selection leaves them out.

    Raises
    ------
    judderlab.errors.RecordDataError
        (an InputFileError and a ValueError) no ``time``, a channel that is not 1-D, has not
        one value per time sample or does not hold numbers (labels); ``channel`` names it.
    """

    time: np.ndarray
    motor_speed: np.ndarray | None = None
    disc_speed: np.ndarray | None = None
    torque: np.ndarray | None = None
    normal_force: np.ndarray | None = None
    temperature: np.ndarray | None = None
    condition: np.ndarray | None = None
    engine_speed: np.ndarray | None = None
    gearbox_speed: np.ndarray | None = None
    longitudinal_acceleration: np.ndarray | None = None
    housing_temperature: np.ndarray | None = None
    pedal: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = None
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if value is None:
                if field.name == "time":
                    raise RecordDataError("a Record needs a time channel", channel="time")
                continue
            try:
                array = _labels(value) if field.name == "condition" else np.array(value, dtype=np.float64)
            except RecordDataError:
                raise
            except (TypeError, ValueError) as exc:  # ragged nesting, text, objects
                what = "text labels" if field.name == "condition" else "numbers"
                raise RecordDataError(f"expected a 1-D array of {what}; the {type(value).__name__} given: {exc}",
                                      channel=field.name) from None
            if array.ndim != 1:
                raise RecordDataError(f"expected a 1-D array (one value per sample), got shape {array.shape}",
                                      channel=field.name)
            if n is None:
                n = array.shape[0]
            elif array.shape[0] != n:
                raise RecordDataError(f"has {array.shape[0]} samples, time has {n}; expected one value "
                                      "per time sample", channel=field.name)
            array.flags.writeable = False
            object.__setattr__(self, field.name, array)

    def __len__(self) -> int:
        return int(self.time.shape[0])

    @property
    def channels(self) -> tuple[str, ...]:
        """Canonical names of the channels present, in canonical order."""
        return tuple(n for n in ALL_CHANNELS if getattr(self, n) is not None)

    def slice(self, start: int, stop: int) -> Record:
        """Samples ``start:stop`` as a new record."""
        return Record(**{n: getattr(self, n)[start:stop] for n in self.channels})


# What str() makes of a missing label: None, a float NaN (of any float type), pandas' NA, NaT.
_MISSING_TEXT = ("None", "nan", "<NA>", "NaT")


def _labels(values) -> np.ndarray:
    """The condition channel as an array of str: a missing label (None, NaN, pandas' NA or
    NaT) is ``""`` (no label, as an empty CSV cell and a DataFrame's missing cell are),
    not a condition named ``"None"`` or ``"nan"``; bytes are decoded (UTF-8).

    Whether a label is missing is a property of the value given, not of its text: the
    string ``"None"`` (or ``"nan"``) is a label of that name, kept; so is every label read
    from a file, which the readers give as text (a CSV cell reading ``None`` is the label
    ``"None"``, an empty cell is ``""`` already).  Vectorised: the values are converted to
    text at once and only the entries reading like a missing value are looked at again.
    """
    try:  # a list as objects: np.asarray would make [nan, "60C"] strings ("nan") first
        array = values if isinstance(values, np.ndarray) else np.asarray(values, dtype=object)
    except ValueError:
        array = None
    if array is None or array.ndim != 1:
        return np.array(values, dtype=str)  # not 1-D: refused by the caller (or raises here)
    kind = array.dtype.kind
    if kind == "S":
        return _utf8(np.char.decode, array, "utf-8")
    if kind in "fc":
        text = array.astype(str)
        text[np.isnan(array)] = ""
        return text
    if kind != "O":
        return np.array(array, dtype=str)  # text already, integers, booleans
    try:
        text = array.astype(str)  # bytes decoded as ASCII
    except UnicodeDecodeError:
        text = _utf8(_decode_bytes, array).astype(str)
    if text.dtype.itemsize:  # an element that is a sequence: refused as np.array(dtype=str) would
        first = text.view(np.uint32)[::text.dtype.itemsize // 4]  # each entry's first character
        maybe = np.flatnonzero((first == ord("[")) | (first == ord("(")))
        if maybe.size and any(isinstance(v, (list, tuple, np.ndarray)) for v in array[maybe].tolist()):
            return np.array(values, dtype=str)
    maybe = np.flatnonzero(np.isin(text, _MISSING_TEXT))
    if maybe.size:
        text[maybe[_missing_labels(array[maybe])]] = ""
    return text


def _missing_labels(values: np.ndarray) -> np.ndarray:
    """Which of an object array's values are missing (None, any float NaN, pandas' NA/NaT)."""
    pandas = sys.modules.get("pandas")  # its NA and NaT come only from pandas objects
    if pandas is not None:
        return np.asarray(pandas.isna(values), dtype=bool)
    return np.asarray((values == None) | (values != values), dtype=bool)  # noqa: E711 (elementwise)


def _utf8(decode, *args):
    try:
        return decode(*args)
    except UnicodeDecodeError as exc:
        raise RecordDataError(f"a label is not UTF-8 text: {exc.object[:40]!r}", channel="condition") from None


def _decode_bytes(array: np.ndarray) -> np.ndarray:
    """An object array with its bytes values decoded as UTF-8 (each distinct value once)."""
    array = array.copy()
    is_bytes = np.fromiter(map(type, array), dtype=object, count=array.shape[0]) == bytes
    unique, inverse = np.unique(array[is_bytes], return_inverse=True)
    array[is_bytes] = np.array([v.decode("utf-8") for v in unique.tolist()], dtype=object)[inverse]
    return array


def nonfinite_runs(values: np.ndarray, offset: int = 0) -> list[tuple[int, int]]:
    """Half-open ``(start, stop)`` index ranges of consecutive NaN/inf samples.

    ``offset`` is added to every index (the position of ``values`` in the file).
    """
    bad = ~np.isfinite(np.asarray(values, dtype=np.float64))
    if not bad.any():
        return []
    starts, stops = true_runs(bad)
    return [(int(a) + offset, int(b) + offset) for a, b in zip(starts, stops)]


def true_runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(starts, stops)`` index arrays of the runs of True in a boolean array, half-open."""
    edges = np.diff(np.concatenate(([0], mask.view(np.int8), [0])))
    return np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)


def check_time(time: np.ndarray, *, file, native: str, offset: int = 0,
               previous: float | None = None) -> None:
    """Raise InputFileError unless ``time`` is finite and strictly increasing.

    ``previous`` is the last time of the preceding chunk, ``offset`` the index of
    ``time[0]`` in the file; messages give the file-wide sample index and the time.
    """
    bad = np.flatnonzero(~np.isfinite(time))
    if bad.size:
        i = int(bad[0])
        raise InputFileError(f"time is not finite at sample {i + offset} ({float(time[i])!r})",
                             file=file, channel=native)
    series = time if previous is None else np.concatenate(([previous], time))
    shift = 0 if previous is None else 1
    steps = np.diff(series)
    wrong = np.flatnonzero(steps <= 0)
    if wrong.size:
        j = int(wrong[0]) + 1  # index in `series` of the offending sample
        index = j - shift + offset
        here, before = float(series[j]), float(series[j - 1])
        if steps[j - 1] == 0:
            raise InputFileError(f"duplicate time at sample {index} (t = {here!r} s, "
                                 "same as the sample before)", file=file, channel=native)
        raise InputFileError(f"time goes backwards at sample {index} (t = {here!r} s "
                             f"after {before!r} s)", file=file, channel=native)


def sample_rate(time: np.ndarray) -> float | None:
    """Median sample rate [Hz]; None for fewer than two samples."""
    if time.shape[0] < 2:
        return None
    return float(1.0 / np.median(np.diff(time)))


def build(columns: Mapping[str, np.ndarray], *, file, fmt: str, channels: Mapping[str, str],
          units: Mapping[str, str | None], offset: int = 0,
          extra: Mapping | None = None) -> tuple[Record, dict]:
    """Make the ``(Record, metadata)`` pair from converted canonical columns.

    The caller has already checked time (with :func:`check_time`). A RecordDataError from
    :class:`Record` is raised again naming ``file`` and the native channel.
    """
    try:
        record = Record(**columns)
    except RecordDataError as exc:
        native = channels.get(exc.channel) or exc.channel
        also = f" (read as {exc.channel})" if native != exc.channel else ""
        raise RecordDataError(f"{exc.message}{also}", file=file, channel=native) from None
    nonfinite = {}
    for name in NUMERIC:
        values = getattr(record, name)
        if values is not None and name != "time":
            runs = nonfinite_runs(values, offset)
            if runs:
                nonfinite[name] = runs
    metadata = {
        "file": fspath(file),
        "format": fmt,
        "channels": dict(channels),
        "units": {c: units.get(c) for c in channels},
        "units_assumed_si": [c for c in channels
                             if ALL_CHANNELS[c].dimension is not None and not (units.get(c) or "").strip()],
        "sample_rate": sample_rate(record.time),
        "n_samples": len(record),
        "first_sample": offset,
        "nonfinite": nonfinite,
    }
    metadata.update(extra or {})
    return record, metadata


def windows(blocks: Iterable[tuple[Record, dict]], chunk_seconds: float
            ) -> Iterator[tuple[Record, dict]]:
    """Regroup consecutive record blocks into chunks of ``chunk_seconds`` each.

    Chunk ``k`` holds the samples with ``t0 + k*chunk_seconds <= t < t0 + (k+1)*chunk_seconds``
    (``t0`` the first time in the file); empty chunks (gaps in the record) are skipped.
    Metadata of each chunk is that of the file with ``first_sample``, ``n_samples``,
    ``sample_rate`` and ``nonfinite`` for the chunk.
    """
    if not chunk_seconds > 0:
        raise ValueError(f"chunk_seconds must be positive, got {chunk_seconds!r}")
    pending: list[Record] = []
    pending_start = 0
    t0 = None
    boundary = None
    template: dict | None = None

    def emit(parts: list[Record], start: int) -> tuple[Record, dict]:
        columns = {n: np.concatenate([getattr(p, n) for p in parts]) for n in parts[0].channels}
        record, meta = build(columns, file=template["file"], fmt=template["format"],
                             channels=template["channels"], units=template["units"],
                             offset=start)
        full = dict(template)
        full.update({k: meta[k] for k in ("sample_rate", "n_samples", "first_sample",
                                           "nonfinite", "units_assumed_si")})
        return record, full

    for block, meta in blocks:
        template = meta
        if len(block) == 0:
            continue
        if t0 is None:
            t0 = float(block.time[0])
            boundary = t0 + chunk_seconds
            pending_start = meta["first_sample"]
        start_in_block = 0
        while True:
            cut = int(np.searchsorted(block.time, boundary, side="left"))
            if cut >= len(block):
                break
            if cut > start_in_block:
                pending.append(block.slice(start_in_block, cut))
            if pending:
                yield emit(pending, pending_start)
                pending = []
            start_in_block = cut
            pending_start = meta["first_sample"] + cut
            # next boundary above the next sample (skips empty windows)
            k = np.floor((block.time[cut] - t0) / chunk_seconds) + 1
            boundary = t0 + k * chunk_seconds
            while boundary <= block.time[cut]:  # guard against rounding in floor()
                k += 1
                boundary = t0 + k * chunk_seconds
        if start_in_block < len(block):
            pending.append(block.slice(start_in_block, len(block)))
    if pending:
        yield emit(pending, pending_start)


class Source:
    """A file opened for reading: resolved channels, units, and a block generator.

    Format modules subclass it, set the attributes in ``__init__`` and implement
    :meth:`raw_blocks`; :meth:`blocks` converts units and checks time across blocks.
    """

    file: str
    fmt: str
    channels: dict[str, str]          # canonical -> native
    units: dict[str, str | None]      # canonical -> native unit
    extra: dict

    def raw_blocks(self, block_rows: int) -> Iterator[dict[str, np.ndarray]]:
        raise NotImplementedError

    def blocks(self, block_rows: int = 200_000) -> Iterator[tuple[dict[str, np.ndarray], int]]:
        """``(columns in SI, index of the first sample)`` for consecutive blocks."""
        from judderlab.io.channels import unit_from_name

        for c, native in self.channels.items():  # no unit given: the one the name states, else SI (warned)
            if ALL_CHANNELS[c].dimension is None or (self.units.get(c) or "").strip():
                continue
            stated = unit_from_name(native, c, file=self.file)
            if stated is not None:
                self.units[c] = stated
            elif c != "time":
                import warnings

                from judderlab.errors import JudderlabWarning

                warnings.warn(JudderlabWarning(
                    f"{fspath(self.file)}: {native}: no unit given; read as SI ({ALL_CHANNELS[c].si_unit}) for {c}"),
                    stacklevel=2)
        conversions = {c: unit_conversion(self.units.get(c), c, file=self.file,
                                          native=self.channels[c])
                       for c in self.channels}
        offset = 0
        previous = None
        for raw in self.raw_blocks(block_rows):
            columns = {}
            for canonical, values in raw.items():
                if ALL_CHANNELS[canonical].dimension is None:
                    columns[canonical] = np.asarray(values, dtype=str)
                else:
                    columns[canonical] = apply_conversion(values, *conversions[canonical])
            n = columns["time"].shape[0]
            if n == 0:
                continue
            check_time(columns["time"], file=self.file, native=self.channels["time"],
                       offset=offset, previous=previous)
            previous = float(columns["time"][-1])
            yield columns, offset
            offset += n
        if offset == 0:
            raise InputFileError("empty file: no data samples", file=self.file,
                                 channel=self.channels.get("time"))

    def read(self) -> tuple[Record, dict]:
        parts = list(self.blocks())
        columns = {n: np.concatenate([p[n] for p, _ in parts]) for n in parts[0][0]}
        return build(columns, file=self.file, fmt=self.fmt, channels=self.channels,
                     units=self.units, extra=self.extra)

    def chunks(self, chunk_seconds: float) -> Iterator[tuple[Record, dict]]:
        if not chunk_seconds > 0:  # here as well, so the error comes at the call
            raise ValueError(f"chunk_seconds must be positive, got {chunk_seconds!r}")
        blocks = (build(p, file=self.file, fmt=self.fmt, channels=self.channels,
                        units=self.units, offset=o, extra=self.extra)
                  for p, o in self.blocks())
        return windows(blocks, chunk_seconds)


def wanted_channels(columns: Iterable[str] | None) -> tuple[list[str], list[str]]:
    """``(wanted, required)`` canonical names for a ``columns=`` selection.

    ``None`` selects the dynamometer channels (:data:`CHANNELS`); a selection may name
    any canonical channel, the vehicle ones included, and requires all it names.
    """
    if columns is None:
        return list(CHANNELS), list(REQUIRED)
    if isinstance(columns, str):
        columns = [columns]
    unknown = [c for c in columns if c not in ALL_CHANNELS]
    if unknown:
        raise ValueError(f"unknown canonical channel(s) {unknown!r} in columns=; "
                         f"known: {list(ALL_CHANNELS)}")
    chosen = ["time"] + [c for c in ALL_CHANNELS if c in columns and c != "time"]
    return chosen, list(chosen)


def refuse_existing(path, overwrite: bool) -> Path:
    """``path`` as a Path; :class:`~judderlab.errors.OutputExistsError` (an OutputError and a
    FileExistsError) if it exists and ``overwrite`` is false (writers)."""
    path = Path(path)
    if path.exists() and not overwrite:
        from judderlab.errors import OutputExistsError

        raise OutputExistsError("exists; not overwriting (pass overwrite=True)", file=path)
    return path
