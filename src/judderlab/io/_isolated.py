"""Readers of compiled libraries run in a child process, so a damaged file cannot take the
interpreter down.

asammdf's compiled parts (MDF4) and scipy's MAT v5 reader crashed the interpreter on
fuzzed files (segmentation faults), and any of them may run without end on a damaged
one. :func:`run_isolated` runs ``function(file, *args)`` in a child of multiprocessing's
forkserver (not a bare fork: forking a process with threads can deadlock the child); the
child dies, or is stopped after ``seconds + seconds_per_mb * size``, and either becomes an
:class:`~judderlab.errors.InputFileError` naming the file. The child's exceptions (an
InputFileError with its message, an ImportError with the install hint) and its result
travel back pickled. Where there is no forkserver (Windows), or inside a daemon process
(a pool worker may not start children), the function runs in-process.
"""

from __future__ import annotations

import contextlib
import os
import sys

from judderlab.errors import InputFileError, JudderlabError

__all__ = ["run_isolated"]


def run_isolated(function, file, *args, what: str, preload: list[str], seconds: float,
                 seconds_per_mb: float):
    """``function(file, *args)`` in a forkserver child, bounded in time.

    ``what`` names the format in messages ("MDF", "MAT": "not a readable MAT file (the
    MAT reader crashed on it: signal 11)"); ``preload`` are the modules the forkserver
    imports once, so that children start in milliseconds.
    """
    import multiprocessing
    import pickle

    try:
        ctx = multiprocessing.get_context("forkserver")
    except ValueError:  # no forkserver on this system (Windows): in-process
        return function(file, *args)
    if multiprocessing.current_process().daemon:  # a pool worker may not start children
        return function(file, *args)
    ctx.set_forkserver_preload(preload)
    try:
        size_mb = os.path.getsize(file) / 1e6 if isinstance(file, (str, os.PathLike)) else 0.0
    except OSError:
        size_mb = 0.0
    bound = seconds + seconds_per_mb * size_mb
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_child, args=(send, function, file, args, what), daemon=True)
    with _main_hidden(sys.modules.get("__main__")):
        child.start()
    send.close()
    payload = None
    try:
        if receive.poll(bound):
            payload = receive.recv_bytes()
    except EOFError:
        payload = None
    finally:
        receive.close()
        if payload is None and child.is_alive():
            child.kill()
        child.join()
    if payload is None:
        code = child.exitcode
        file = os.fspath(file) if isinstance(file, (str, os.PathLike)) else str(file)
        if code == -9:
            raise InputFileError(f"not a readable {what} file (the {what} reader did not finish within "
                                 f"{bound:.0f} s)", file=file)
        how = f"signal {-code}" if code is not None and code < 0 else f"exit status {code}"
        raise InputFileError(f"not a readable {what} file (the {what} reader crashed on it: {how})", file=file)
    ok, value = pickle.loads(payload)
    if ok:
        return value
    raise value


@contextlib.contextmanager
def _main_hidden(main):
    """Start a child that does not re-run the caller's ``__main__``.

    multiprocessing's forkserver children import the parent's main module (by path or
    by name) before running the target; a plain script calling a reader without
    ``if __name__ == "__main__":`` would run again in the child, and a main read from
    stdin cannot be imported at all. The target needs nothing from ``__main__``, so its
    ``__file__`` and ``__spec__`` are hidden while the child starts.
    """
    if main is None:
        yield
        return
    saved = {k: main.__dict__[k] for k in ("__file__", "__spec__") if k in main.__dict__}
    main.__dict__.pop("__file__", None)
    main.__dict__["__spec__"] = None
    try:
        yield
    finally:
        main.__dict__.pop("__spec__", None)
        main.__dict__.update(saved)


def _child(send, function, file, args, what):  # pragma: no cover - runs in the child process
    import pickle

    try:
        message = (True, function(file, *args))
    except BaseException as exc:  # noqa: BLE001 - sent to the parent
        if not isinstance(exc, (JudderlabError, ImportError)):  # the install hint stays an ImportError
            exc = InputFileError(f"not a readable {what} file ({type(exc).__name__}: {exc})", file=file)
        message = (False, exc)
    try:
        send.send_bytes(pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL))
    finally:
        send.close()
        os._exit(0)
