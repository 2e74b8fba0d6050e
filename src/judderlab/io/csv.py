"""CSV records: ``read_csv``, ``iter_chunks``, ``write_csv``.

Layout read (UTF-8, optional BOM; ``#`` lines before the header are comments)::

    # judderlab record
    # units: time=s, motor_speed=rpm, disc_speed=rpm, torque=N*m
    time,motor_speed,disc_speed,torque,temperature,condition
    s,rpm,rpm,N*m,degC,
    0.00,1500,0,0.0,150.2,150C
    ...

Units of a column are taken from, in this order:

1. the ``units=`` argument, ``{native or canonical name: unit}``;
2. a ``# units: name=unit, name=unit`` comment line before the header;
3. a second header row, recognised when none of its numeric-channel fields is a number;
4. a bracketed unit in the header name, ``"torque [N*m]"`` (the name is then ``torque``).

A column with none of these is taken as SI.  Empty numeric fields read as NaN and are
reported with the other non-finite runs.  Only the selected canonical columns are
converted; the file is read in blocks of rows, so :func:`iter_chunks` holds one block
(and one chunk) in memory at a time.
"""

from __future__ import annotations

import csv as _csv
import io
import os
import re
from collections.abc import Iterable, Iterator, Mapping
from os import PathLike, fspath
from pathlib import Path

import numpy as np

from judderlab.atomic import write_atomic
from judderlab.inputfile import MAX_LINE_CHARS
from judderlab.errors import InputFileError
from judderlab.io.channels import ALL_CHANNELS, resolve_channels
from judderlab.io.record import Record, Source, refuse_existing, wanted_channels

__all__ = ["read_csv", "iter_chunks", "write_csv"]

_BRACKET = re.compile(r"^(?P<name>.*?)\s*\[(?P<unit>[^\]]*)\]\s*$")


def _bounded_lines(fh, file):
    """The lines of ``fh``, each read with a bound of :data:`MAX_LINE_CHARS` characters."""
    while True:
        line = fh.readline(MAX_LINE_CHARS + 1)
        if not line:
            return
        if len(line) > MAX_LINE_CHARS and not line.endswith("\n"):
            raise InputFileError(f"a line longer than {MAX_LINE_CHARS:,} characters; not a record", file=file)
        yield line


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


class _CsvSource(Source):
    def __init__(self, path, channel_map, units, columns, delimiter):
        self.file = fspath(path)
        self.fmt = "csv"
        self.delimiter = delimiter
        from judderlab.inputfile import check_input_file

        if os.path.lexists(self.file):  # regular files only (a FIFO would block); a missing one: "cannot open"
            check_input_file(self.file, "record", kind="record")
        try:
            fh = open(self.file, encoding="utf-8-sig", newline="")
        except OSError as exc:
            raise InputFileError(f"cannot open: {exc.strerror or exc}", file=self.file) from None
        with fh:
            try:
                comment_units, header, header_line, data_start, units_row = self._header(fh)
            except UnicodeDecodeError as exc:
                raise InputFileError(f"not a UTF-8 text file ({exc.reason} at byte "
                                     f"{exc.start})", file=self.file) from None
        names, bracket_units = [], {}
        for field in header:
            match = _BRACKET.match(field)
            name = match["name"].strip() if match else field.strip()
            if match:
                bracket_units[name] = match["unit"].strip()
            names.append(name)
        from collections import Counter

        duplicates = sorted(n for n, k in Counter(names).items() if k > 1)  # O(n), not names.count per name
        if duplicates:
            raise InputFileError(f"column name appears twice in the header (line "
                                 f"{header_line})", file=self.file, channel=duplicates[0])
        self.names = names
        wanted, required = wanted_channels(columns)
        self.channels = resolve_channels(names, channel_map, wanted, required, file=self.file)
        row_units = dict(zip(names, units_row)) if units_row is not None else {}
        given = dict(units or {})
        self.units = {}
        for canonical, native in self.channels.items():
            for source in (given.get(native), given.get(canonical), comment_units.get(native),
                           comment_units.get(canonical), row_units.get(native),
                           bracket_units.get(native)):
                if source is not None and source.strip():
                    self.units[canonical] = source.strip()
                    break
            else:
                self.units[canonical] = None
        self.index = {c: names.index(n) for c, n in self.channels.items()}
        self.data_start = data_start  # 0-based line number of the first data line
        self.extra = {"header_line": header_line, "columns": names,
                      "units_source": "units row" if units_row is not None else
                      ("comment" if comment_units else
                       ("brackets" if bracket_units else "none"))}
        if units:
            self.extra["units_source"] = "argument"

    def _header(self, fh):
        comment_units: dict[str, str] = {}
        line_no = 0
        header = None
        lines = _bounded_lines(fh, self.file)
        for line in lines:
            line_no += 1
            stripped = line.strip()
            if not stripped:
                continue
            if stripped.startswith("#"):
                body = stripped.lstrip("#").strip()
                if body.lower().startswith("units:"):
                    for item in body[6:].split(","):
                        if "=" in item:
                            key, value = item.split("=", 1)
                            comment_units[key.strip()] = value.strip()
                continue
            if line.endswith("\r"):  # readline splits at a lone CR too; the data reader needs LF
                raise InputFileError(f"line {line_no} ends with a lone carriage return (CR-only line endings, "
                                     "classic Mac OS); convert the file to LF or CRLF line endings", file=self.file)
            header = next(_csv.reader([line], delimiter=self.delimiter))
            break
        if header is None:
            raise InputFileError("empty file: no header line", file=self.file)
        header_line = line_no
        units_row = None
        data_start = line_no
        for line in lines:
            line_no += 1
            if not line.strip():
                continue
            fields = next(_csv.reader([line], delimiter=self.delimiter))
            if not any(_is_number(f) for f in fields):
                units_row = [f.strip() for f in fields] + [""] * (len(header) - len(fields))
                data_start = line_no
            break
        return comment_units, header, header_line, data_start, units_row

    def raw_blocks(self, block_rows):
        numeric = [c for c in self.channels if ALL_CHANNELS[c].dimension is not None]
        text = [c for c in self.channels if ALL_CHANNELS[c].dimension is None]
        separators = len(self.names) - 1
        chunk_chars = max(1 << 16, 48 * block_rows)  # about block_rows rows of numbers
        with open(self.file, encoding="utf-8-sig", newline="") as fh:
            for _ in range(self.data_start):
                fh.readline()
            line_no = self.data_start
            carry = ""
            while True:
                try:
                    data = fh.read(chunk_chars)
                except UnicodeDecodeError as exc:
                    raise InputFileError(f"not a UTF-8 text file ({exc.reason} after line {line_no})",
                                         file=self.file) from None
                if data:
                    data = carry + data
                    cut = data.rfind("\n")
                    if cut < 0:
                        if len(data) > MAX_LINE_CHARS:
                            raise InputFileError(f"line {line_no + 1} is longer than {MAX_LINE_CHARS:,} characters; "
                                                 "not a record", file=self.file)
                        carry = data
                        continue
                    joined, carry = data[:cut + 1], data[cut + 1:]
                elif carry:
                    joined, carry = carry, ""  # a last line without its newline
                else:
                    return
                rows = joined.count("\n") + (not joined.endswith("\n"))
                numbers = range(line_no + 1, line_no + 1 + rows)
                line_no += rows
                # Fast path: a block of plain rows (no comment, no quote, as many delimiters
                # as rows times the header's; blank rows are caught by the row count) parses
                # in one call on the text; anything else, or a value loadtxt refuses, goes
                # through the line-aware path below.
                if ("#" not in joined and '"' not in joined
                        and joined.count(self.delimiter) == separators * rows):
                    try:
                        yield self._parse_text(joined, numeric, text, rows)
                        continue
                    except ValueError:
                        pass
                block = joined.splitlines(keepends=True)
                kept = [(k, ln) for k, ln in zip(numbers, block)
                        if ln.strip() and not ln.lstrip().startswith("#")]
                if not kept:
                    continue
                numbers, block = [k for k, _ in kept], [ln for _, ln in kept]
                yield self._parse(block, numbers, numeric, text)

    def _parse_text(self, joined, numeric, text, rows):
        """One loadtxt call over a block of plain rows (raises ValueError on any doubt).

        Every column is parsed (loadtxt then insists that all rows have the same number of
        fields) and the block must hold ``rows`` rows of the header's width; blocks with a
        text channel, or any non-numeric column, take the line-aware path.
        """
        if text:
            raise ValueError("text channel")
        values = np.loadtxt(io.StringIO(joined), delimiter=self.delimiter, dtype=np.float64, ndmin=2)
        if values.shape != (rows, len(self.names)):
            raise ValueError("blank lines or a row of another width in the block")
        return {c: values[:, self.index[c]] for c in numeric}

    def _parse(self, lines, numbers, numeric, text):
        separators = len(self.names) - 1
        if any(line.count(self.delimiter) != separators for line in lines):
            # a short or long row, or a quoted delimiter: let the careful path decide
            return self._parse_slowly(lines, numbers, numeric, text)
        try:
            values = np.loadtxt(lines, delimiter=self.delimiter, dtype=np.float64, ndmin=2,
                                usecols=[self.index[c] for c in numeric], quotechar='"')
            out = {c: values[:, k] for k, c in enumerate(numeric)}
            for c in text:
                out[c] = np.loadtxt(lines, delimiter=self.delimiter, dtype=str, ndmin=1,
                                    usecols=[self.index[c]], quotechar='"')
            return out
        except ValueError:
            return self._parse_slowly(lines, numbers, numeric, text)

    def _parse_slowly(self, lines, numbers, numeric, text):
        """Row by row, to read empty fields as NaN and to say where a bad value is."""
        out = {c: [] for c in self.channels}
        width = len(self.names)
        for line, fields in zip(numbers, _csv.reader(lines, delimiter=self.delimiter)):
            if len(fields) != width:
                raise InputFileError(f"line {line} has {len(fields)} fields, the "
                                     f"header has {width}", file=self.file)
            for c in numeric:
                field = fields[self.index[c]].strip()
                if not field:
                    out[c].append(np.nan)
                    continue
                try:
                    out[c].append(float(field))
                except ValueError:
                    raise InputFileError(f"cannot read {field!r} on line {line} as a "
                                         "number", file=self.file,
                                         channel=self.channels[c]) from None
            for c in text:
                out[c].append(fields[self.index[c]])
        return {c: np.asarray(v, dtype=np.float64 if c in numeric else str)
                for c, v in out.items()}


def read_csv(path: str | PathLike[str], channel_map: Mapping[str, str] | None = None,
             units: Mapping[str, str] | None = None, *, columns: Iterable[str] | None = None,
             delimiter: str = ",") -> tuple[Record, dict]:
    """Read a CSV record into canonical SI channels.

    Parameters
    ----------
    path : str or path
        The CSV file.
    channel_map : mapping, optional
        ``{native column name: canonical name}``, before the default aliases
        (:mod:`judderlab.io.channels`).
    units : mapping, optional
        ``{native or canonical name: unit string}``, overriding units in the file.
    columns : iterable of str, optional
        Canonical channels to load (``time`` always); default all that are present, with
        ``time``, ``motor_speed``, ``disc_speed`` and ``torque`` required.
    delimiter : str
        Field separator (``","``; ``";"`` for many German exports).

    Returns
    -------
    (Record, dict)
        The channels in SI and the metadata described in :mod:`judderlab.io.record`.

    Raises
    ------
    InputFileError
        Unreadable or empty file, missing channel, unknown or wrong unit, bad number,
        non-finite or non-increasing time.  NaN/inf in other channels is reported in
        ``metadata["nonfinite"]`` instead.
    """
    return _CsvSource(path, channel_map, units, columns, delimiter).read()


def iter_chunks(path: str | PathLike[str], channel_map: Mapping[str, str] | None = None,
                units: Mapping[str, str] | None = None, *, chunk_seconds: float,
                columns: Iterable[str] | None = None, delimiter: str = ","
                ) -> Iterator[tuple[Record, dict]]:
    """Read a CSV record as consecutive ``(Record, metadata)`` chunks of ``chunk_seconds``.

    Same arguments and errors as :func:`read_csv`; ``metadata["first_sample"]`` gives
    each chunk's place in the file and ``nonfinite`` ranges count from the file start.
    The header is checked when this is called, the data as the chunks are taken.
    """
    return _CsvSource(path, channel_map, units, columns, delimiter).chunks(chunk_seconds)


def write_csv(path: str | PathLike[str], record: Record, *, overwrite: bool = False) -> Path:
    """Write ``record`` as CSV with canonical names and an SI units row, atomically.

    Floats are written with ``repr`` (the shortest exact decimal form), so :func:`read_csv` gives back the
    same float64 values exactly.  Refuses an existing ``path`` unless ``overwrite``.

    Raises
    ------
    judderlab.errors.OutputExistsError
        ``path`` exists and ``overwrite`` is false (an OutputError and a
        FileExistsError).
    """
    path = refuse_existing(path, overwrite)
    names = record.channels
    numeric = [n for n in names if ALL_CHANNELS[n].dimension is not None]

    def write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            writer = _csv.writer(fh, lineterminator="\n")
            writer.writerow(names)
            writer.writerow([ALL_CHANNELS[n].si_unit for n in names])
            # repr() is the shortest string that reads back as the same float64
            formatted = {n: list(map(float.__repr__, getattr(record, n).tolist()))
                         for n in numeric}
            if record.condition is not None:
                labels, inverse = np.unique(record.condition, return_inverse=True)
                quoted = [_quote(str(label)) for label in labels]
                formatted["condition"] = [quoted[i] for i in inverse.tolist()]
            fh.writelines(",".join(row) + "\n" for row in zip(*(formatted[n] for n in names)))

    return write_atomic(path, write)


def _quote(label: str) -> str:
    """A CSV field for a text label, quoted as the csv module would (QUOTE_MINIMAL)."""
    if any(ch in label for ch in ',"\r\n') or label != label.strip():
        return '"' + label.replace('"', '""') + '"'
    return label
