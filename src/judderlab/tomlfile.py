"""Reading a judderlab TOML input file, with the package's error conventions."""

from __future__ import annotations

import tomllib
from os import PathLike
from pathlib import Path

from judderlab.errors import InputFileError, ModelError


def read_toml(path: str | PathLike[str], what: str) -> dict:
    """The parsed TOML of ``path``, a ``what`` file (e.g. ``"material"``).

    Raises
    ------
    InputFileError
        "no such {what} file", or "cannot read the {what} file: ..." (not readable, not UTF-8).
    ModelError
        "not valid TOML: ...".
    """
    from judderlab.inputfile import read_input_bytes

    path = Path(path)
    data = read_input_bytes(path, what, kind="toml")  # regular files only, size-bounded
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputFileError(f"cannot read the {what} file: {exc}", file=path) from None
    return loads_toml(text, path)


def loads_toml(text: str, path=None) -> dict:
    """``tomllib.loads`` with the package's errors: a leading byte-order mark is dropped,
    a syntax error or nesting too deep for the parser is a :class:`ModelError` naming ``path``."""
    if text.startswith("\ufeff"):
        text = text[1:]
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"not valid TOML: {exc}", file=path) from None
    except RecursionError:
        raise ModelError("not valid TOML: nested too deeply (inline tables or arrays within each other)",
                         file=path) from None
    check_toml_integers(data, path)
    return data


_INT64 = (-(2**63), 2**63 - 1)


def check_toml_integers(data, path=None) -> None:
    """ModelError for an integer outside the 64-bit range TOML allows (TOML 1.0, "Integer":
    values that cannot be represented losslessly must be refused); walked without recursion."""
    stack = [(data, "")]
    while stack:
        value, where = stack.pop()
        if isinstance(value, dict):
            stack.extend((v, f"{where}.{k}" if where else str(k)) for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((v, f"{where}[{i}]") for i, v in enumerate(value))
        elif isinstance(value, int) and not isinstance(value, bool) and not _INT64[0] <= value <= _INT64[1]:
            raise ModelError(f"not valid TOML: an integer of {len(str(abs(value)))} digits, outside the 64-bit "
                             "range", file=path, field=where or None)
