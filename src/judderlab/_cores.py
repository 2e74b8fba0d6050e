"""The cores this process may run on (standard library only: light enough for any process)."""

from __future__ import annotations

import os

__all__ = ["cores"]


def cores() -> int:
    """The CPU cores this process may run on (its affinity where the system has one), >= 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover (no affinity: macOS, Windows)
        return max(1, os.cpu_count() or 1)
