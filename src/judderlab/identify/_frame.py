"""A pandas DataFrame read as a dynamometer record, like a CSV file's columns.

:class:`FrameSource` resolves the column names as a CSV header is resolved (canonical
names, their aliases, ``options.channel_map``: :func:`judderlab.io.channels.resolve_channels`)
and takes each column's unit from its name in brackets (``torque [N*m]``),
``df.attrs["units"]`` or the units given, else from the unit the name states
(``speed_rpm``), else SI with a warning (:meth:`judderlab.io.record.Source.blocks`), which
also converts to SI and checks the time channel. A timedelta or datetime time column is
read in seconds (a datetime's from its first sample), whatever unit is given; such a
column or a bool one for another channel is refused (numpy would read nanoseconds, 0/1). Used by
:func:`judderlab.identify.pipeline.identify_records` for a DataFrame item.
"""

from __future__ import annotations

import re
from collections import Counter

import numpy as np

from judderlab.errors import InputFileError
from judderlab.io.channels import resolve_channels
from judderlab.io.record import Source, wanted_channels

__all__ = ["FrameSource"]

_BRACKET = re.compile(r"^(?P<name>.*?)\s*\[(?P<unit>[^\]]*)\]\s*$")  # as judderlab.io.csv reads a header


class FrameSource(Source):
    """``FrameSource(frame, name, channel_map, units).read()`` -> ``(Record, metadata)``.

    ``name`` stands for the file in messages (``records[0]: torque: ...``); ``units``
    maps a column (native name) or a canonical name to its unit, before ``frame.attrs["units"]``.
    """

    def __init__(self, frame, name: str, channel_map=None, units=None):
        # a named index (time) is a column; one that is a column already (set_index(..., drop=False))
        # is that column (reset_index would refuse to insert it twice)
        levels = [n for n in frame.index.names if n is not None and n not in frame.columns]
        if levels:
            frame = frame.reset_index(level=levels)
        self.file, self.fmt, self.frame = name, "DataFrame", frame
        names, bracket = [], {}
        for column in frame.columns:
            text = str(column).strip()
            match = _BRACKET.match(text)
            if match:
                text = match["name"].strip()
                bracket[text] = match["unit"].strip()
            names.append(text)
        twice = sorted(n for n, k in Counter(names).items() if k > 1)
        if twice:
            raise InputFileError("column name appears twice", file=name, channel=twice[0])
        wanted, required = wanted_channels(None)
        self.channels = resolve_channels(names, channel_map, wanted, required, file=name)
        given = {**{str(k): v for k, v in (frame.attrs.get("units") or {}).items()}, **dict(units or {})}
        self.units = {}
        for canonical, native in self.channels.items():
            found = [u for u in (given.get(native), given.get(canonical), bracket.get(native))
                     if isinstance(u, str) and u.strip()]
            self.units[canonical] = found[0].strip() if found else None
        self.position = {c: names.index(n) for c, n in self.channels.items()}
        for canonical, k in self.position.items():
            dtype = frame.dtypes.iloc[k]
            kind = getattr(dtype, "kind", "O")
            if kind in "mM" and canonical == "time":
                self.units[canonical] = "s"  # a timedelta or datetime column: its seconds (raw_blocks)
            elif kind in "mMb" and canonical != "condition":
                # numpy would read a timestamp as nanoseconds and a bool as 0 or 1, silently
                raise InputFileError(f"expected numbers, got a column of {dtype}", file=name,
                                     channel=self.channels[canonical])
        self.extra = {"columns": names}

    def raw_blocks(self, block_rows):
        out = {}
        for canonical, k in self.position.items():
            column = self.frame.iloc[:, k]
            if column.dtype.kind in "mM":  # the time channel (__init__): seconds, a datetime's from its first
                if column.dtype.kind == "M" and len(column):
                    column = column - column.iloc[0]
                out[canonical] = column.dt.total_seconds().to_numpy(dtype=np.float64, na_value=np.nan)
                continue
            values = column.to_numpy()
            if canonical == "condition":
                # a missing label (None, NaN, pd.NA: how pandas holds an empty cell) is no label,
                # as an empty CSV cell is - not a condition named "nan"
                out[canonical] = np.asarray(["" if _missing(v) else str(v) for v in values], dtype=str)
                continue
            try:
                out[canonical] = np.asarray(values, dtype=np.float64)
            except (TypeError, ValueError):
                bad = next(v for v in values if not _is_number(v))
                raise InputFileError(f"expected numbers, got {bad!r}", file=self.file,
                                     channel=self.channels[canonical]) from None
        yield out


def _missing(value) -> bool:
    import pandas

    try:
        return value is None or bool(pandas.isna(value))
    except (TypeError, ValueError):  # a list or array in a cell: not a missing scalar
        return False


def _is_number(value) -> bool:
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return True
