"""What a result carries about where it came from: file hashes, JSON-plain values.

One place for the SHA-256 of input files (every ``run.json``, material file and report
lists its inputs with it) and for turning numpy scalars into plain JSON values.
"""

from __future__ import annotations

import hashlib
import math
from os import PathLike

__all__ = ["sha256_of", "plain"]


def sha256_of(path: str | PathLike[str]) -> str:
    """SHA-256 of a file's bytes, hex (read in 1 MiB blocks, so large records are fine)."""
    import os
    import stat

    h = hashlib.sha256()
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    if not stat.S_ISREG(os.fstat(fd).st_mode):  # a FIFO or a device never ends: not hashed
        os.close(fd)
        from judderlab.errors import InputFileError

        raise InputFileError("not a regular file; judderlab reads only regular files", file=path)
    with os.fdopen(fd, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def plain(value):
    """A JSON-plain version of a scalar: numpy bools, ints and floats to Python ones,
    non-finite floats to None (JSON has no NaN); anything else unchanged."""
    import numpy as np

    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value
