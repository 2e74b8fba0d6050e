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


def _digest(key: str, arrays: dict) -> str:
    """SHA-256 (hex) of a task key and its arrays (name, dtype, shape, bytes), in name order."""
    h = hashlib.sha256(key.encode())
    for name in sorted(k for k in arrays if k != "__digest__"):
        a = np.asarray(arrays[name])
        h.update(f"\x00{name}\x00{a.dtype.str}{a.shape}".encode())
        h.update(np.ascontiguousarray(a).tobytes() if a.dtype.kind != "O" else repr(a.tolist()).encode())
    return h.hexdigest()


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
    (:mod:`judderlab.atomic`), so an interrupted run leaves only whole files. Each file
    carries a digest of its key and arrays (``__digest__``: SHA-256 over the key and each
    array's name, dtype, shape and bytes); a file that cannot be read (truncated, not a
    zip), whose digest does not match (wrong keys, shapes or values), that lacks the
    digest, or a folder in its place, is treated as missing and recomputed.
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
        if not p.is_file() or p.is_symlink():
            return None
        try:
            with np.load(p, allow_pickle=False) as data:
                result = {k: data[k] for k in data.files}
        except Exception:  # noqa: BLE001 - BadZipFile, OSError, ValueError, EOFError, KeyError ...: recompute
            return None
        digest = result.pop("__digest__", None)
        if digest is None or str(digest) != _digest(key, result):
            return None
        return result

    def save(self, key: str, result: dict) -> Path:
        """Write a task result atomically."""
        if not isinstance(result, dict):
            raise InputFileError(f"a task result must be a dict of arrays, got {type(result).__name__}",
                                 file=self.directory)

        arrays = {k: np.asarray(v) for k, v in result.items()}
        arrays["__digest__"] = np.asarray(_digest(key, arrays))

        def write(tmp):
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays)

        p = self.path(key)
        if p.is_dir() and not p.is_symlink():  # a folder in a chunk's place (ours: chunks/ is the store's)
            import shutil

            shutil.rmtree(p)
        return write_atomic(p, write)

    def keys(self) -> list[str]:
        """Keys of the stored tasks."""
        if not self.directory.is_dir():
            return []
        n = len(self.prefix) + 1
        return sorted(p.stem[n:] for p in self.directory.glob(f"{self.prefix}_*.npz"))
