"""Shared pytest fixtures."""

from __future__ import annotations

import contextlib
import signal
import threading

import pytest


class DeadlineExceeded(TimeoutError):
    """A call under the :func:`deadline` fixture ran past its time limit."""


@pytest.fixture
def deadline():
    """Context manager factory ``with deadline(seconds, what):`` raising DeadlineExceeded.

    Some integrator bugs show up as a loop that never advances time; a test guarded by a
    deadline then fails with a message instead of hanging the whole run. Uses SIGALRM, so
    it only arms itself in the main thread of a POSIX process (elsewhere it is a no-op).
    """

    @contextlib.contextmanager
    def _deadline(seconds: float, what: str = "call"):
        usable = hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
        if not usable:
            yield
            return

        def _raise(signum, frame):
            raise DeadlineExceeded(f"{what} did not finish within {seconds:g} s")

        previous = signal.signal(signal.SIGALRM, _raise)
        signal.setitimer(signal.ITIMER_REAL, seconds)
        try:
            yield
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous)

    return _deadline
