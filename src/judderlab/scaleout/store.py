"""Finished tasks on disk: one atomic ``.npz`` per task, keyed by a hash of its inputs."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import numpy as np

from judderlab.atomic import write_atomic
from judderlab.errors import InputFileError

__all__ = ["ChunkStore", "payload_key"]

_KEY = re.compile(r"[0-9a-f]{16,64}")


def payload_key(*parts) -> str:
    """SHA-256 (hex, 32 characters) of the parts: bytes as they are, arrays by dtype, shape
    and bytes, anything else by its repr (floats in repr round-trip exactly)."""
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, bytes):
            h.update(b"b")
            h.update(part)
        elif isinstance(part, np.ndarray):
            h.update(f"a{part.dtype.str}{part.shape}".encode())
            h.update(np.ascontiguousarray(part).tobytes())
        else:
            h.update(b"r")
            h.update(repr(part).encode())
        h.update(b"\x00")
    return h.hexdigest()[:32]


class ChunkStore:
    """A directory of finished tasks, ``<directory>/<prefix>_<key>.npz``.

    A task result is a dict of numpy arrays (str -> ndarray). Files are written atomically
    (:mod:`judderlab.atomic`), so an interrupted run leaves only whole files; a file that
    cannot be read is treated as missing and recomputed.
    """

    def __init__(self, directory, prefix: str = "chunk"):
        self.directory = Path(directory)
        self.prefix = prefix

    def path(self, key: str) -> Path:
        if not _KEY.fullmatch(key):
            raise ValueError(f"not a task key: {key!r}")
        return self.directory / f"{self.prefix}_{key}.npz"

    def has(self, key: str) -> bool:
        return self.path(key).is_file()

    def load(self, key: str) -> dict | None:
        """The stored result of task ``key``, or None."""
        p = self.path(key)
        if not p.is_file():
            return None
        try:
            with np.load(p, allow_pickle=False) as data:
                return {k: data[k] for k in data.files}
        except (OSError, ValueError, EOFError):
            return None

    def save(self, key: str, result: dict) -> Path:
        """Write a task result atomically."""
        if not isinstance(result, dict):
            raise InputFileError(f"a task result must be a dict of arrays, got {type(result).__name__}",
                                 file=self.directory)

        def write(tmp):
            with open(tmp, "wb") as fh:
                np.savez(fh, **{k: np.asarray(v) for k, v in result.items()})

        return write_atomic(self.path(key), write)

    def keys(self) -> list[str]:
        """Keys of the stored tasks."""
        if not self.directory.is_dir():
            return []
        n = len(self.prefix) + 1
        return sorted(p.stem[n:] for p in self.directory.glob(f"{self.prefix}_*.npz"))
