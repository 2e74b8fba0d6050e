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
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise InputFileError(f"no such {what} file", file=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(f"cannot read the {what} file: {exc}", file=path) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"not valid TOML: {exc}", file=path) from None
