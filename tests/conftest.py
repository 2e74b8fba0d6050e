"""Shared pytest fixtures."""

from __future__ import annotations

import contextlib
import os
import signal
import threading

import pytest

# no background compiles of generated kernels from the commands the tests run (in-process or
# as subprocesses, which inherit this): judderlab._compile_later, tested on its own
os.environ["JUDDERLAB_BACKGROUND_COMPILE"] = "0"


@pytest.fixture(autouse=True, scope="session")
def _no_compile_notice():
    """The command line's "compiling judderlab's kernels" line (judderlab._compile_watch)
    depends on what the numba cache already holds, not on the command: in-process command
    tests would see it or not by the order they run in. Marked as said for the session;
    tests/unit/test_compile_watch.py checks the line itself."""
    from judderlab import _compile_watch

    _compile_watch._STATE["told"] = True
    yield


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
