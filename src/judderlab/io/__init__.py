"""Measurement records in and out: CSV, NI TDMS, ASAM MDF4 and MATLAB MAT-files.

One module per format, one return shape::

    record, metadata = read_csv(path, channel_map=None, units=None)
    record, metadata = read_tdms(path, channel_map=None, group=None)
    record, metadata = read_mdf4(path, channel_map=None)      # needs judderlab[mdf]
    record, metadata = read_mat(path, channel_map=None, units=None)  # v7.3 needs judderlab[mat]

``record`` is a frozen :class:`Record` of canonical channels in SI
(:mod:`judderlab.io.channels`), ``metadata`` a dict described in
:mod:`judderlab.io.record` (file, format, native names and units, sample rate, NaN/inf
runs per channel).  :func:`read` and :func:`iter_chunks` pick the format from the
suffix (``.csv``/``.txt``, ``.tdms``, ``.mf4``/``.mdf``, ``.mat``); ``iter_chunks`` reads a long
record piecewise in chunks of ``chunk_seconds``.  Every reader takes ``columns=`` to
load only some canonical channels.  Writers (``write_csv``, ``write_tdms``,
``write_mdf4``, ``write_mat``) are atomic and refuse to overwrite unless told.
"""

from __future__ import annotations

from collections.abc import Iterator
from os import PathLike
from pathlib import Path

from judderlab.io.channels import ALL_CHANNELS, CHANNELS, DEFAULT_ALIASES, REQUIRED, VEHICLE_CHANNELS
from judderlab.io.csv import read_csv, write_csv
from judderlab.io.mat import read_mat, write_mat
from judderlab.io.mdf4 import read_mdf4, write_mdf4
from judderlab.io.record import Record, nonfinite_runs
from judderlab.io.tdms import read_tdms, write_tdms

__all__ = [
    "CHANNELS", "VEHICLE_CHANNELS", "ALL_CHANNELS", "DEFAULT_ALIASES", "REQUIRED", "Record",
    "nonfinite_runs",
    "read", "iter_chunks", "write",
    "read_csv", "write_csv", "read_tdms", "write_tdms", "read_mdf4", "write_mdf4",
    "read_mat", "write_mat",
    "format_of",
]

_SUFFIXES = {".csv": "csv", ".txt": "csv", ".tdms": "tdms", ".mf4": "mdf4", ".mdf": "mdf4", ".mat": "mat"}


def format_of(path: str | PathLike[str]) -> str:
    """``"csv"``, ``"tdms"``, ``"mdf4"`` or ``"mat"`` from the file suffix; ValueError otherwise."""
    suffix = Path(path).suffix.lower()
    try:
        return _SUFFIXES[suffix]
    except KeyError:
        raise ValueError(f"{path}: unknown record format {suffix!r}; expected one of "
                         f"{', '.join(sorted(_SUFFIXES))}") from None


def read(path: str | PathLike[str], channel_map=None, **options) -> tuple[Record, dict]:
    """Read a record with the reader its suffix names; ``options`` go to that reader."""
    reader = {"csv": read_csv, "tdms": read_tdms, "mdf4": read_mdf4, "mat": read_mat}[format_of(path)]
    return reader(path, channel_map, **options)


def iter_chunks(path: str | PathLike[str], channel_map=None, *, chunk_seconds: float,
                **options) -> Iterator[tuple[Record, dict]]:
    """``(Record, metadata)`` chunks of ``chunk_seconds`` from a record of any format.

    ``options`` (``units=``, ``group=``, ``columns=``, ``delimiter=``) go to the format's
    ``iter_chunks``.  CSV and TDMS hold one block of rows at a time; MDF4 loads the
    selected channels whole, MAT the whole file.
    """
    from judderlab.io import csv, mat, mdf4, tdms

    module = {"csv": csv, "tdms": tdms, "mdf4": mdf4, "mat": mat}[format_of(path)]
    return module.iter_chunks(path, channel_map, chunk_seconds=chunk_seconds, **options)


def write(path: str | PathLike[str], record: Record, *, overwrite: bool = False) -> Path:
    """Write ``record`` in the format its suffix names (atomic, no overwrite by default)."""
    writer = {"csv": write_csv, "tdms": write_tdms, "mdf4": write_mdf4, "mat": write_mat}[format_of(path)]
    return writer(path, record, overwrite=overwrite)
