"""The one input-opening helper: every file judderlab reads is checked here first.

Only a regular file (or a symbolic link to one) is read. A FIFO named ``x.toml`` would
block the reader forever, ``/dev/zero`` would be read until memory runs out, a directory
or a socket gives an unhelpful error, a link loop would be reported as a missing file.
Each gets an :class:`~judderlab.errors.InputFileError` (exit status 2) naming the file
and what it is. A size bound per kind of file (:data:`SIZE_LIMITS`) refuses an input
too large to be what it claims to be before it is read.

Files are opened with ``O_NONBLOCK`` and checked again on the open descriptor, so a
file swapped for a FIFO between the check and the open cannot block either.

Only the standard library is imported here.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from judderlab.errors import InputFileError

__all__ = ["SIZE_LIMITS", "MAX_LINE_CHARS", "check_input_file", "read_input_bytes", "read_input_text",
           "inside_folder"]

MiB = 1 << 20
#: Largest file read per kind. [bytes] A TOML or JSON input of judderlab is kilobytes;
#: the bounds leave three orders of magnitude.
SIZE_LIMITS: dict[str, int] = {
    "toml": 16 * MiB,
    "json": 256 * MiB,
    "png": 64 * MiB,
    "record": 64 * 1024 * MiB,  # measurement records (CSV, TDMS, MDF4) are streamed
    "default": 256 * MiB,
}
#: Longest line a CSV reader accepts: 16 Mi characters (a 100,000-column header is ~1 Mi).
MAX_LINE_CHARS = 16 * MiB


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _limit(kind: str, limit: int | None) -> int:
    return SIZE_LIMITS.get(kind, SIZE_LIMITS["default"]) if limit is None else int(limit)


def _size_text(n: float) -> str:
    return f"{n / MiB:,.1f} MiB" if n >= MiB else f"{n:,.0f} bytes"


def check_input_file(path, what: str = "input", *, kind: str = "default", limit: int | None = None) -> os.stat_result:
    """Check that ``path`` is a readable regular file within the size bound.

    Parameters
    ----------
    path : str or path
        The input.
    what : str
        What the file is, for the messages ("material", "record", ...).
    kind : str
        A key of :data:`SIZE_LIMITS`.
    limit : int, optional
        A size bound in bytes instead of the kind's.

    Returns
    -------
    os.stat_result
        Of the file (links followed).

    Raises
    ------
    InputFileError
        "no such {what} file", "is a symbolic link loop", "is a FIFO (named pipe), not a
        {what} file" (or a device, directory, socket), or "is 300.0 MiB, above the bound of
        16.0 MiB for a {what} file".
    """
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        if os.path.islink(path):
            raise InputFileError(f"is a dangling symbolic link (to {os.readlink(path)}), not a {what} file",
                                 file=path) from None
        raise InputFileError(f"no such {what} file", file=path) from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise InputFileError("is a symbolic link loop", file=path) from None
        raise InputFileError(f"cannot read the {what} file: {exc.strerror or exc}", file=path) from None
    if not stat.S_ISREG(st.st_mode):
        link = f" (a link to {os.path.realpath(path)})" if os.path.islink(path) else ""
        raise InputFileError(f"is {_kind(st.st_mode)}{link}, not a {what} file; judderlab reads only regular "
                             "files", file=path)
    bound = _limit(kind, limit)
    if st.st_size > bound:
        raise InputFileError(f"is {_size_text(st.st_size)}, above the bound of {_size_text(bound)} for a {what} "
                             "file", file=path)
    return st


def read_input_bytes(path, what: str = "input", *, kind: str = "default", limit: int | None = None) -> bytes:
    """The bytes of a regular file (see :func:`check_input_file`), never more than the bound.

    The file is opened non-blocking and checked again on the descriptor; at most
    ``bound + 1`` bytes are read, so a file growing while read is refused too.
    """
    path = Path(path)
    check_input_file(path, what, kind=kind, limit=limit)
    bound = _limit(kind, limit)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise InputFileError("is a symbolic link loop", file=path) from None
        raise InputFileError(f"cannot read the {what} file: {exc.strerror or exc}", file=path) from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise InputFileError(f"is {_kind(st.st_mode)}, not a {what} file; judderlab reads only regular files",
                                 file=path)
        chunks, total = [], 0
        while True:
            block = os.read(fd, min(1 << 20, bound + 1 - total))
            if not block:
                break
            chunks.append(block)
            total += len(block)
            if total > bound:
                raise InputFileError(f"is larger than the bound of {_size_text(bound)} for a {what} file",
                                     file=path)
    except OSError as exc:
        raise InputFileError(f"cannot read the {what} file: {exc.strerror or exc}", file=path) from None
    finally:
        os.close(fd)
    return b"".join(chunks)


def read_input_text(path, what: str = "input", *, kind: str = "default", limit: int | None = None) -> str:
    """The UTF-8 text of a regular file (a byte-order mark is dropped), see :func:`read_input_bytes`.

    Raises
    ------
    InputFileError
        As :func:`read_input_bytes`, or "not a UTF-8 text file (... at byte N)".
    """
    data = read_input_bytes(path, what, kind=kind, limit=limit)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputFileError(f"not a UTF-8 text file ({exc.reason} at byte {exc.start})", file=path) from None


def inside_folder(path, folder) -> bool:
    """Whether ``path`` (links resolved) lies inside ``folder`` (links resolved)."""
    try:
        Path(os.path.realpath(path)).relative_to(os.path.realpath(folder))
        return True
    except ValueError:
        return False
