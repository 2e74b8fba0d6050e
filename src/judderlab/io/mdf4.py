"""ASAM MDF4 records (asammdf, optional): ``read_mdf4``, ``iter_chunks``, ``write_mdf4``.

Install the optional dependency with ``pip install 'judderlab[mdf]'``.

Time is the master (time) channel of the signals, in seconds as MDF4 time masters are,
unless a channel is mapped to ``time``.  All selected channels must share one time base
(judderlab does not resample).  The unit of a channel is its MDF unit.  Only the selected
channels are loaded, each whole: :func:`iter_chunks` bounds the memory by ``columns=``,
not by time.  String channels (the condition label) are decoded as UTF-8.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Mapping
from os import PathLike, fspath
from pathlib import Path

import numpy as np

from judderlab.atomic import write_atomic
from judderlab.errors import InputFileError
from judderlab.io.channels import ALL_CHANNELS, resolve_channels
from judderlab.io.record import Record, Source, refuse_existing, wanted_channels

__all__ = ["read_mdf4", "iter_chunks", "write_mdf4"]

_MASTER = "(master time)"


def _asammdf():
    try:
        import asammdf
    except ImportError:
        raise ImportError("reading or writing MDF4 needs asammdf: "
                          "pip install 'judderlab[mdf]' (or pip install asammdf)") from None
    return asammdf


def _open(file: str):
    asammdf = _asammdf()
    if not os.path.lexists(file):
        raise InputFileError("cannot open: no such file", file=file)
    from judderlab.inputfile import check_input_file

    check_input_file(file, "record", kind="record")  # regular files only (a FIFO would block)
    if os.path.getsize(file) == 0:
        raise InputFileError("empty file: no data", file=file)
    try:
        return asammdf.MDF(file)
    except Exception as exc:  # asammdf raises MdfException and others on corrupt files
        message = f"not a readable MDF file ({exc})"
    # raised outside the handler so the half-built MDF object is not kept alive; its
    # __del__ fails on the missing attributes ("Exception ignored in MDF4.__del__" and a
    # traceback on stderr after the right message): collected here, that report is dropped
    _collect_quietly()
    raise InputFileError(message, file=file)


def _collect_quietly() -> None:
    """gc.collect() with the unraisable exceptions of asammdf's destructors silenced."""
    import gc
    import sys

    previous = sys.unraisablehook

    def hook(unraisable):
        owner = getattr(unraisable.object, "__qualname__", "") or type(unraisable.object).__qualname__
        if "MDF" in owner or "asammdf" in (getattr(unraisable.object, "__module__", "") or ""):
            return
        previous(unraisable)

    sys.unraisablehook = hook
    try:
        gc.collect()
    finally:
        sys.unraisablehook = previous


def _masters(mdf) -> set[str]:
    names = set()
    for index in range(len(mdf.groups)):
        try:
            names.add(mdf.groups[index].channels[mdf.masters_db[index]].name)
        except (KeyError, IndexError, AttributeError):
            pass
    return names


def _parse_mdf(file, channel_map, columns):
    """(channels, units, data) of an MDF4 file: the work of asammdf, isolated by :func:`_isolated`."""
    wanted, required = wanted_channels(columns)
    with _open(file) as mdf:
        masters = _masters(mdf)
        explicit_time = "time" in (channel_map or {}).values()
        native = [n for n in mdf.channels_db if explicit_time or n not in masters]
        if not native:
            raise InputFileError("empty file: no channels", file=file)
        channels = resolve_channels(native, channel_map, wanted,
                                    [r for r in required if r != "time"], file=file)
        if "time" not in channels:
            channels = {"time": _MASTER, **channels}
        units = {}
        data = {}
        timestamps = None
        reference = None
        for canonical, name in channels.items():
            if name == _MASTER:
                continue
            try:
                signal = mdf.get(name)
            except Exception as exc:
                raise InputFileError(f"cannot read channel ({exc})", file=file,
                                     channel=name) from None
            if timestamps is None:
                timestamps, reference = np.asarray(signal.timestamps, np.float64), name
            elif (signal.timestamps.shape != timestamps.shape
                  or not np.array_equal(signal.timestamps, timestamps)):
                raise InputFileError(f"channel is on a different time base from "
                                     f"{reference!r} ({len(signal.timestamps)} vs "
                                     f"{len(timestamps)} samples); resampling is not "
                                     "supported", file=file, channel=name)
            samples = signal.samples
            if ALL_CHANNELS[canonical].dimension is None:
                samples = np.array([s.decode("utf-8", "replace") if isinstance(s, bytes)
                                    else str(s) for s in samples.tolist()], dtype=str)
            data[canonical] = samples
            units[canonical] = signal.unit or None
        if channels["time"] == _MASTER:
            data["time"] = timestamps if timestamps is not None else np.empty(0)
            units["time"] = "s"
    return channels, units, data


MDF_READ_SECONDS = 60.0
"""Time bound of reading one MDF4 file [s], plus :data:`MDF_READ_SECONDS_PER_MB` per MB."""
MDF_READ_SECONDS_PER_MB = 10.0


def _isolated(function, file, *args):
    """``function(file, *args)`` in a child process (:func:`judderlab.io._isolated.run_isolated`):
    asammdf's compiled parts can crash the interpreter on a damaged file (a fuzzed MDF4
    gave a segmentation fault in ``_get_scalar``) or run without end; the child dies or is
    stopped after :data:`MDF_READ_SECONDS` (+ :data:`MDF_READ_SECONDS_PER_MB` per MB)
    instead, and either becomes an :class:`InputFileError` naming the file."""
    from judderlab.io._isolated import run_isolated

    return run_isolated(function, file, *args, what="MDF", preload=["judderlab.io.mdf4", "asammdf"],
                        seconds=MDF_READ_SECONDS, seconds_per_mb=MDF_READ_SECONDS_PER_MB)


class _MdfSource(Source):
    def __init__(self, path, channel_map, columns):
        self.file = fspath(path)
        self.fmt = "mdf4"
        _asammdf()  # the install hint, raised here (the child's import is its own)
        self.channels, self.units, self.data = _isolated(_parse_mdf, self.file, channel_map, columns)
        self.extra = {}

    def raw_blocks(self, block_rows):
        yield {c: self.data[c] for c in self.channels}


def read_mdf4(path: str | PathLike[str], channel_map: Mapping[str, str] | None = None, *,
              columns: Iterable[str] | None = None) -> tuple[Record, dict]:
    """Read an MDF4 record into canonical SI channels.

    Parameters
    ----------
    path : str or path
        The ``.mf4`` file.
    channel_map : mapping, optional
        ``{native channel name: canonical name}``, before the default aliases.
    columns : iterable of str, optional
        Canonical channels to load (``time`` always); see :func:`judderlab.io.read_csv`.

    Returns
    -------
    (Record, dict)
        Channels in SI and metadata (:mod:`judderlab.io.record`).

    Raises
    ------
    ImportError
        asammdf is not installed (the message says how to install it).
    InputFileError
        As :func:`judderlab.io.read_csv`; also channels on different time bases.
    """
    return _MdfSource(path, channel_map, columns).read()


def iter_chunks(path: str | PathLike[str], channel_map: Mapping[str, str] | None = None, *,
                chunk_seconds: float, columns: Iterable[str] | None = None
                ) -> Iterator[tuple[Record, dict]]:
    """Read an MDF4 record as ``(Record, metadata)`` chunks of ``chunk_seconds``.

    The selected channels are loaded whole first (see the module notes).
    """
    return _MdfSource(path, channel_map, columns).chunks(chunk_seconds)


def write_mdf4(path: str | PathLike[str], record: Record, *, overwrite: bool = False) -> Path:
    """Write ``record`` as MDF 4.10, float64 signals on the record's time master.

    The units are the SI units of :mod:`judderlab.io.channels`; :func:`read_mdf4` gives
    back the same values exactly.  Written atomically; refuses an existing ``path``
    unless ``overwrite``.

    Raises
    ------
    judderlab.errors.OutputExistsError
        ``path`` exists and ``overwrite`` is false (an OutputError and a
        FileExistsError).
    ImportError
        asammdf is not installed.
    """
    asammdf = _asammdf()
    path = refuse_existing(path, overwrite)

    def write(tmp: str) -> None:
        signals = []
        for name in record.channels:
            if name == "time":
                continue
            values = getattr(record, name)
            if name == "condition":
                signals.append(asammdf.Signal(np.array([s.encode("utf-8") for s in values]),
                                              record.time, name=name, encoding="utf-8"))
            else:
                signals.append(asammdf.Signal(np.asarray(values), record.time, name=name,
                                              unit=ALL_CHANNELS[name].si_unit))
        mdf = asammdf.MDF(version="4.10")
        try:
            mdf.append(signals, comment="written by judderlab")
            # asammdf replaces a suffix other than .mf4/.mdf; save beside, then move.
            staged = Path(tmp).with_suffix(".mf4")
            mdf.save(staged, overwrite=True)
        finally:
            mdf.close()
        os.replace(staged, tmp)

    return write_atomic(path, write)
