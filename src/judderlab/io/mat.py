"""MATLAB MAT-file records: ``read_mat``, ``iter_chunks``, ``write_mat``.

Layout read: one variable per channel, each a numeric vector (``1×n`` or ``n×1``; the
condition label a cell array of strings), either at the top level of the file or as the
fields of a single top-level struct (``rec.time``, ``rec.torque``, ...).  Variables that
no channel selection asks for are ignored, whatever they are.  Units are taken from, in
this order:

1. the ``units=`` argument, ``{native or canonical name: unit}`` (the units of a channel
   map file);
2. a ``units`` struct in the file, ``units.motor_speed = 'rpm'`` (top level, or a field
   of the struct holding the channels), looked up by the variable's name, then by its
   canonical name;
3. the unit a variable's name states (``engine_rpm``), as for every format.

A channel with none of these is read as SI and warned about (never guessed).

MATLAB v5 (and v4/v6/v7) files are read with :func:`scipy.io.loadmat`; v7.3 files are
HDF5 and need h5py (``pip install 'judderlab[mat]'``): MATLAB stores its arrays there
column-major (transposed) with a ``MATLAB_class`` attribute, strings as UTF-16 ``char``
arrays and cell arrays as object references.  The whole file is loaded at once:
:func:`iter_chunks` bounds the memory of the chunks it hands out, not of the read.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Mapping
from os import PathLike, fspath
from pathlib import Path

import numpy as np

from judderlab.atomic import write_atomic
from judderlab.errors import InputFileError, JudderlabError
from judderlab.io.channels import ALL_CHANNELS, resolve_channels
from judderlab.io.record import Record, Source, refuse_existing, wanted_channels

__all__ = ["read_mat", "iter_chunks", "write_mat"]

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
_VERSIONS = ("5", "7.3")


def _h5py():
    try:
        import h5py
    except ImportError:
        raise ImportError("reading or writing MATLAB v7.3 files needs h5py: "
                          "pip install 'judderlab[mat]' (or pip install h5py)") from None
    return h5py


class _Variable:
    """A MAT variable reduced to what a channel needs: kind, MATLAB shape, values."""

    __slots__ = ("kind", "shape", "values")

    def __init__(self, kind: str, shape: tuple, values=None):
        self.kind = kind      # "numeric", "char", "cell", "struct", "other"
        self.shape = shape    # MATLAB's dimensions (rows, columns, ...)
        self.values = values  # ndarray; str for char; list for cell; dict for struct


def _describe(var: _Variable) -> str:
    dims = "×".join(str(d) for d in var.shape) or "scalar"
    if var.kind == "char" and isinstance(var.values, str):
        text = var.values if len(var.values) <= 40 else var.values[:37] + "..."
        return f"the string {text!r}"
    return {"numeric": f"a {dims} numeric array", "char": f"a {dims} string",
            "cell": f"a {dims} cell array", "struct": "a struct"}.get(var.kind, f"a {var.kind} value")


# --- v5 (scipy) ----------------------------------------------------------------------------

def _from_scipy(value) -> _Variable:
    from scipy.io.matlab import mat_struct

    if isinstance(value, mat_struct):
        return _Variable("struct", (1, 1), {k: _from_scipy(getattr(value, k)) for k in value._fieldnames})
    if isinstance(value, str):
        return _Variable("char", (1, len(value)), value)
    value = np.asarray(value)
    shape = tuple(int(d) for d in value.shape)
    if value.dtype.kind in "US":
        if value.size == 0:
            return _Variable("char", shape, "")
        if value.size == 1:
            return _Variable("char", shape, str(value.reshape(-1)[0]))
        return _Variable("char", shape, None)  # a char matrix: not one string
    if value.dtype.kind == "O":
        if value.dtype.names is None:
            if value.size == 1 and _is_struct_object(value.reshape(-1)[0]):
                return _from_scipy(value.reshape(-1)[0])
            return _Variable("cell", shape, [_from_scipy(v) for v in value.reshape(-1, order="F")])
    if value.dtype.names is not None:
        return _Variable("struct" if value.size == 1 else "struct array", shape, None)
    if value.dtype.kind in "biuf":
        return _Variable("numeric", shape, value)
    return _Variable("complex" if value.dtype.kind == "c" else "other", shape, None)


def _is_struct_object(value) -> bool:
    from scipy.io.matlab import mat_struct

    return isinstance(value, mat_struct)


def _load_v5(file: str) -> dict[str, _Variable]:
    import warnings

    from scipy.io import loadmat

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # scipy warns on duplicate names and odd headers
            raw = loadmat(file, struct_as_record=False, squeeze_me=False, chars_as_strings=True,
                          mat_dtype=False, verify_compressed_data_integrity=True)
    except MemoryError:
        raise InputFileError("not a readable MAT file (a variable declares more data than fits "
                             "in memory)", file=file) from None
    except Exception as exc:  # noqa: BLE001 - scipy raises ValueError, TypeError, zlib and others
        raise InputFileError(f"not a readable MAT file ({type(exc).__name__}: {exc})", file=file) from None
    return {k: _from_scipy(v) for k, v in raw.items() if not k.startswith("__")}


# --- v7.3 (HDF5) ---------------------------------------------------------------------------

def _from_h5(h5py, file, node, depth=0) -> _Variable:
    if depth > 8:
        raise InputFileError("not a readable MAT file (references nested too deeply)", file=file)
    cls = node.attrs.get("MATLAB_class", b"")
    cls = cls.decode("ascii", "replace") if isinstance(cls, bytes) else str(cls)
    if isinstance(node, h5py.Group):
        if cls not in ("struct", ""):
            return _Variable(cls or "other", (), None)
        return _Variable("struct", (1, 1), {k: _from_h5(h5py, file, node[k], depth + 1)
                                            for k in node if not k.startswith("#")})
    if not isinstance(node, h5py.Dataset):
        return _Variable("other", (), None)
    if node.attrs.get("MATLAB_empty", 0):
        shape = tuple(int(d) for d in np.asarray(node[()]).reshape(-1)) or (0, 0)
        kind = "char" if cls == "char" else ("cell" if cls == "cell" else "numeric")
        return _Variable(kind, shape, "" if kind == "char" else ([] if kind == "cell" else np.empty(0)))
    shape = tuple(int(d) for d in reversed(node.shape))  # HDF5 holds MATLAB arrays transposed
    if cls == "char":
        codes = np.asarray(node[()]).T
        if codes.ndim == 2 and codes.shape[0] > 1:
            return _Variable("char", shape, None)  # a char matrix: not one string
        return _Variable("char", shape, "".join(map(chr, codes.reshape(-1).tolist())))
    if cls == "cell":
        refs = np.asarray(node[()]).T.reshape(-1, order="F")
        return _Variable("cell", shape, [_from_h5(h5py, file, node.file[r], depth + 1) for r in refs.tolist()])
    if node.dtype.kind in "biuf":
        values = np.asarray(node[()]).T
        if cls == "logical":
            values = values.astype(bool)
        return _Variable("numeric", shape, values)
    return _Variable("complex" if node.dtype.kind in "cV" else "other", shape, None)


def _load_v73(file: str) -> dict[str, _Variable]:
    h5py = _h5py()
    try:
        with h5py.File(file, "r") as h5:
            return {k: _from_h5(h5py, file, h5[k]) for k in h5 if not k.startswith("#")}
    except JudderlabError:
        raise
    except Exception as exc:  # noqa: BLE001 - h5py raises OSError, KeyError, ValueError on damage
        raise InputFileError(f"not a readable MAT v7.3 (HDF5) file ({type(exc).__name__}: {exc})",
                             file=file) from None


MAT_READ_SECONDS = 60.0
"""Time bound of reading one MAT file [s], plus :data:`MAT_READ_SECONDS_PER_MB` per MB."""
MAT_READ_SECONDS_PER_MB = 10.0


def _isolated(file: str, version: str) -> dict[str, _Variable]:
    """The variables of ``file``, loaded in a child process
    (:func:`judderlab.io._isolated.run_isolated`): scipy's compiled MAT v5 reader crashes
    the interpreter on some damaged files (a fuzzed v5 file gave a segmentation fault),
    and HDF5 is compiled code as well; the child dies, or is stopped after
    :data:`MAT_READ_SECONDS` (+ :data:`MAT_READ_SECONDS_PER_MB` per MB), instead, and either
    becomes an :class:`InputFileError` naming the file."""
    from judderlab.io._isolated import run_isolated

    load = _load_v73 if version == "7.3" else _load_v5
    return run_isolated(load, file, what="MAT", preload=["judderlab.io.mat", "scipy.io"],
                        seconds=MAT_READ_SECONDS, seconds_per_mb=MAT_READ_SECONDS_PER_MB)


def _load(file: str) -> tuple[dict[str, _Variable], str]:
    """``(variables, version)`` of a MAT file; an input error for anything else."""
    if not os.path.lexists(file):
        raise InputFileError("cannot open: no such file", file=file)
    from judderlab.inputfile import check_input_file

    check_input_file(file, "record", kind="record")  # regular files only (a FIFO would block)
    try:
        with open(file, "rb") as fh:
            head = fh.read(520)
    except OSError as exc:
        raise InputFileError(f"cannot open: {exc.strerror or exc}", file=file) from None
    if not head:
        raise InputFileError("empty file: no data", file=file)
    if head[512:520] == _HDF5_SIGNATURE or head[:8] == _HDF5_SIGNATURE:
        try:  # the install hint, raised here (the child's import is its own)
            _h5py()
        except ImportError as exc:  # the environment, not a bug: exit status 2 naming the file
            raise InputFileError(f"a MATLAB v7.3 (HDF5) file: {exc}", file=file) from None
        return _isolated(file, "7.3"), "7.3"
    return _isolated(file, "5"), "5"  # v4 to v7 (scipy tells them apart)


# --- channels --------------------------------------------------------------------------------

def _unit_text(var: _Variable | None, file: str, where: str) -> str | None:
    if var is None:
        return None
    if var.kind == "char" and isinstance(var.values, str):
        return var.values.strip() or None
    if var.kind == "cell" and len(var.values) == 1:
        return _unit_text(var.values[0], file, where)
    raise InputFileError(f"expected a unit string, found {_describe(var)}", file=file, channel=where)


def _vector(var: _Variable, file: str, name: str, canonical: str) -> np.ndarray:
    """The samples of one channel variable (a vector, or cell array of strings for a label)."""
    spec = ALL_CHANNELS[canonical]
    if spec.dimension is None:  # the condition label
        if var.kind == "cell" and sum(d > 1 for d in var.shape) <= 1:
            labels = []
            for item in var.values:
                if item.kind != "char" or not isinstance(item.values, str):
                    raise InputFileError(f"expected a cell array of strings for {canonical}, found a cell "
                                         f"holding {_describe(item)}", file=file, channel=name)
                labels.append(item.values)
            return np.array(labels, dtype=str)
        if var.kind == "char" and isinstance(var.values, str) and var.shape and var.shape[0] <= 1:
            raise InputFileError(f"expected a cell array of strings (one label per sample) for {canonical}, "
                                 f"found one string", file=file, channel=name)
        raise InputFileError(f"expected a cell array of strings for {canonical}, found {_describe(var)}",
                             file=file, channel=name)
    if var.kind != "numeric":
        raise InputFileError(f"expected a numeric vector for {canonical}, found {_describe(var)}",
                             file=file, channel=name)
    if sum(d > 1 for d in var.shape) > 1:
        raise InputFileError(f"expected a vector for {canonical}, found {_describe(var)} "
                             "(one variable per channel)", file=file, channel=name)
    return np.asarray(var.values, dtype=np.float64).reshape(-1)


class _MatSource(Source):
    def __init__(self, path, channel_map, units, columns):
        self.file = fspath(path)
        self.fmt = "mat"
        wanted, required = wanted_channels(columns)
        variables, version = _load(self.file)
        container = None
        numericish = {k: v for k, v in variables.items() if k != "units" and v.kind != "struct"}
        structs = {k: v for k, v in variables.items() if v.kind == "struct" and k != "units"}
        if not numericish and len(structs) == 1:  # one struct holding the channels
            container, = structs
            fields = structs[container].values
            variables = {**fields, **({"units": variables["units"]} if "units" in variables else {})}
        if not [k for k in variables if k != "units"]:
            raise InputFileError("empty file: no variables", file=self.file)
        prefix = f"{container}." if container else ""
        file_units = variables.get("units")
        if file_units is not None and file_units.kind != "struct":
            raise InputFileError(f"expected a struct of unit strings, found {_describe(file_units)}",
                                 file=self.file, channel=f"{prefix}units")
        file_units = file_units.values if file_units is not None else {}
        native = [k for k in variables if k != "units"]
        self.channels = resolve_channels(native, channel_map, wanted, required, file=self.file)
        given = dict(units or {})
        self.units = {}
        for canonical, name in self.channels.items():
            unit = given.get(name) or given.get(canonical)
            if not (unit or "").strip():
                unit = (_unit_text(file_units.get(name), self.file, f"{prefix}units.{name}")
                        or _unit_text(file_units.get(canonical), self.file, f"{prefix}units.{canonical}"))
            self.units[canonical] = unit.strip() if unit and unit.strip() else None
        self.data = {c: _vector(variables[n], self.file, prefix + n, c) for c, n in self.channels.items()}
        lengths = {c: v.shape[0] for c, v in self.data.items()}
        n_time = lengths["time"]
        for c, n in lengths.items():
            if n != n_time:
                raise InputFileError(f"variable has {n} samples, {prefix}{self.channels['time']} has {n_time}",
                                     file=self.file, channel=prefix + self.channels[c])
        self.channels = {c: prefix + n for c, n in self.channels.items()}
        self.extra = {"mat_version": version, "units_source": "argument" if units else
                      ("units struct" if file_units else "none")}
        if container:
            self.extra["struct"] = container

    def raw_blocks(self, block_rows):
        yield dict(self.data)


def read_mat(path: str | PathLike[str], channel_map: Mapping[str, str] | None = None, *,
             columns: Iterable[str] | None = None,
             units: Mapping[str, str] | None = None) -> tuple[Record, dict]:
    """Read a MATLAB ``.mat`` record (v5 or v7.3) into canonical SI channels.

    Parameters
    ----------
    path : str or path
        The ``.mat`` file.
    channel_map : mapping, optional
        ``{variable name: canonical name}``, before the default aliases.  Inside a struct
        the names are its field names.
    columns : iterable of str, optional
        Canonical channels to load (``time`` always); see :func:`judderlab.io.read_csv`.
    units : mapping, optional
        ``{variable or canonical name: unit string}``, overriding the ``units`` struct.

    Returns
    -------
    (Record, dict)
        Channels in SI and metadata (:mod:`judderlab.io.record`, plus ``mat_version``,
        ``units_source`` and, for channels in a struct, ``struct``).

    Raises
    ------
    ImportError
        A v7.3 file and h5py is not installed (the message says how to install it).
    InputFileError
        As :func:`judderlab.io.read_csv`; also a file that is not a MAT file or is
        truncated, a channel variable that is a matrix, a string or a struct, a unit that
        is not a string, and variables of unequal length (the message names the variable).
    """
    return _MatSource(path, channel_map, units, columns).read()


def iter_chunks(path: str | PathLike[str], channel_map: Mapping[str, str] | None = None, *,
                chunk_seconds: float, columns: Iterable[str] | None = None,
                units: Mapping[str, str] | None = None) -> Iterator[tuple[Record, dict]]:
    """Read a MAT record as ``(Record, metadata)`` chunks of ``chunk_seconds``.

    The file is loaded whole first (MAT files have no block structure scipy can stream).
    """
    return _MatSource(path, channel_map, units, columns).chunks(chunk_seconds)


def write_mat(path: str | PathLike[str], record: Record, *, overwrite: bool = False,
              version: str = "5") -> Path:
    """Write ``record`` as a MATLAB v5 MAT-file: one variable per channel and a ``units`` struct.

    Numeric channels are ``n×1`` double column vectors with their SI unit in
    ``units.<channel>``; the condition label is an ``n×1`` cell array of strings.
    :func:`read_mat` gives back the same values exactly.  Written atomically; refuses an
    existing ``path`` unless ``overwrite``.

    Raises
    ------
    judderlab.errors.OutputExistsError
        ``path`` exists and ``overwrite`` is false (an OutputError and a
        FileExistsError).
    ValueError
        ``version`` is not ``"5"`` (v7.3 files are read, not written).
    """
    if str(version) != "5":
        raise ValueError(f"version={version!r}: only MAT v5 files are written ('5'); v7.3 files are read")
    columns = {}
    for name in record.channels:
        values = getattr(record, name)
        if name == "condition":
            cell = np.empty((len(values), 1), dtype=object)
            cell[:, 0] = [str(v) for v in values]
            columns[name] = cell
        else:
            columns[name] = np.asarray(values, dtype=np.float64).reshape(-1, 1)
    units = {n: ALL_CHANNELS[n].si_unit for n in record.channels if ALL_CHANNELS[n].dimension is not None}
    return write_variables(path, columns, units, overwrite=overwrite)


def matlab_names(names: Iterable[str], reserved: Iterable[str] = ()) -> dict[str, str]:
    """``{name: MATLAB variable name}``: each character that MATLAB does not allow becomes
    ``_`` (``"clutch.w_rel"`` -> ``clutch_w_rel``), an ``x`` goes before a name not starting with a
    letter, names are cut to 63 characters, and a name already taken (or ``reserved``) gets
    ``_2``, ``_3``, ... (in the order given)."""
    import re

    taken = set(reserved)
    out = {}
    for name in names:
        base = re.sub(r"[^A-Za-z0-9_]", "_", name)
        if not base or not base[0].isalpha() or not base.isascii():
            base = "x" + base
        base = base[:63]
        candidate, k = base, 1
        while candidate in taken:
            k += 1
            candidate = f"{base[:63 - len(str(k)) - 1]}_{k}"
        taken.add(candidate)
        out[name] = candidate
    return out


def write_series(path: str | PathLike[str], columns: Mapping[str, np.ndarray], units: Mapping[str, str], *,
                 metadata: str | None = None, overwrite: bool = True) -> Path:
    """Write named time series (a simulation result) as a MAT v5 file, atomically.

    One ``n×1`` double variable per column, named by :func:`matlab_names` (``J.w`` becomes
    ``J_w``), a ``units`` struct keyed by the variable names, a ``columns`` struct giving
    each variable's original name (``columns.J_w = 'J.w'``) and, when given, ``metadata``
    as a string (JSON).
    """
    names = matlab_names(columns, reserved=("units", "columns", "metadata"))
    extra = {"columns": {v: k for k, v in names.items()}}
    if metadata is not None:
        extra["metadata"] = str(metadata)
    return write_variables(path, {names[k]: v for k, v in columns.items()},
                           {names[k]: units.get(k, "") for k in columns}, overwrite=overwrite, extra=extra)


def write_variables(path: str | PathLike[str], columns: Mapping[str, np.ndarray],
                    units: Mapping[str, str], *, overwrite: bool = False, extra: Mapping | None = None) -> Path:
    """Write ``columns`` (name -> array) and a ``units`` struct as a MAT v5 file, atomically.

    ``extra`` holds further variables written as they are (strings, dicts as structs).

    Names must be MATLAB identifiers (letters, digits, underscores, a letter first, at most
    63 characters); a ValueError names the first that is not.
    """
    import re

    from scipy.io import savemat

    for name in [*columns, *units]:
        if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,62}", name):
            raise ValueError(f"{name!r} is not a MATLAB variable name")
    path = refuse_existing(path, overwrite)
    content = {**{n: np.asarray(v) if np.asarray(v).dtype == object else
                  np.asarray(v, dtype=np.float64).reshape(-1, 1) for n, v in columns.items()},
               "units": {n: str(u) for n, u in units.items()}, **dict(extra or {})}

    def write(tmp: str) -> None:
        with open(tmp, "wb") as fh:  # a file object: savemat would append ".mat" to a name
            savemat(fh, content, format="5", do_compression=False, oned_as="column")

    return write_atomic(path, write)
