"""Backends: the same list of tasks in-process, on a local Dask cluster or on a scheduler.

``run_tasks(function, payloads, keys=...)`` calls ``function(payload, **kwargs)`` for
every payload and returns the results in payload order:

* in-process (default), one task after another;
* ``workers=N``: a ``distributed.LocalCluster`` of N worker processes (one thread each)
  on the loopback interface, started and shut down by this call;
* ``scheduler="tcp://HOST:PORT"``: an existing Dask scheduler (its workers must import
  judderlab, same version).

Lost workers: Dask reschedules the tasks a worker held when it dies (up to the
scheduler's ``allowed-failures``, 3 by default); since every task is a pure function of
its payload, a redone task gives the same bits. With a :class:`ChunkStore`, each result
is written as soon as it arrives, and tasks whose file already exists are not run again
(resume after an interruption).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from judderlab.errors import ModelError

__all__ = ["chunk_bounds", "chunk_seeds", "dask_client", "run_tasks"]


def chunk_bounds(n: int, chunk_size: int) -> list[tuple[int, int]]:
    """[(start, stop), ...] cutting range(n) into consecutive chunks of chunk_size."""
    if chunk_size < 1:
        raise ModelError(f"expected a chunk size >= 1, got {chunk_size!r}", field="chunk_size")
    return [(a, min(a + chunk_size, n)) for a in range(0, n, chunk_size)]


def chunk_seeds(seed: int, n: int) -> list:
    """n independent child SeedSequences of SeedSequence(seed) (numpy's spawn)."""
    import numpy as np

    return np.random.SeedSequence(int(seed)).spawn(n)


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None) -> Iterator[Any]:
    """A ``distributed.Client``: to ``scheduler``, or to a LocalCluster of ``workers`` processes.

    The cluster (if started here) and the client are closed on exit.
    """
    if (scheduler is None) == (workers is None):
        raise ModelError("give either a scheduler address or a number of workers", field="--scheduler/--workers")
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - depends on the installation
        raise ModelError("a Dask cluster needs dask[distributed]: pip install 'judderlab[dask]'",
                         field="--scheduler/--workers") from None
    if scheduler is not None:
        if not isinstance(scheduler, str) or "://" not in scheduler:
            raise ModelError(f"expected a scheduler address such as tcp://127.0.0.1:8786, got {scheduler!r}",
                             field="--scheduler")
        scheme = scheduler.split("://", 1)[0].lower()
        if scheme not in SCHEDULER_SCHEMES:
            raise ModelError(f"expected a scheduler address such as tcp://127.0.0.1:8786, got {scheduler!r} "
                             f"(known protocols: {', '.join(SCHEDULER_SCHEMES)})", field="--scheduler")
        client = _connect(Client, scheduler)
        try:
            _wait_for_workers(client, scheduler)
        except BaseException:
            client.close()
            raise
        try:
            yield client
        finally:
            _close(client)
        return
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ModelError(f"expected a number of workers >= 1, got {workers!r}", field="--workers")
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, silence_logs=40)
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


#: Protocols of a Dask scheduler address (distributed's comm backends).
SCHEDULER_SCHEMES = ("tcp", "tls", "inproc", "ucx", "ws", "wss")
CONNECT_TIMEOUT_S = 10.0
"""Connection timeout given to the Dask client. [s]"""
HANDSHAKE_DEADLINE_S = 25.0
"""Hard bound of connecting, whatever the peer does (accepts and never answers ...). [s]"""
WORKER_WAIT_S = 30.0
"""How long a scheduler without workers is waited for before the run is refused. [s]"""
POLL_S = 5.0
"""During a run, the scheduler is asked whether it still answers after this long without a
finished task. [s]"""
LIVENESS_S = 20.0
"""How long the scheduler may leave that question (or the fetch of a finished result)
unanswered before the run is given up: a scheduler that hangs mid-run ends the run within
about POLL_S + LIVENESS_S = 25 s. [s]"""
CLOSE_S = 10.0
"""Bound of closing the client (a hung scheduler would hold it). [s]"""


def _bounded(call, seconds: float):
    """(finished, value or exception) of ``call()`` run in a daemon thread, given up after ``seconds``."""
    import threading

    box: dict = {}

    def target():
        try:
            box["value"] = call()
        except BaseException as exc:  # noqa: BLE001 - returned to the caller
            box["error"] = exc

    t = threading.Thread(target=target, name="judderlab-dask-bounded", daemon=True)
    t.start()
    t.join(seconds)
    if t.is_alive():
        return False, None
    return "error" not in box, box.get("value", box.get("error"))


def _close(client) -> None:
    """Close ``client`` within :data:`CLOSE_S`, whatever the scheduler does."""
    _bounded(client.close, CLOSE_S)


def _connect(Client, scheduler: str):
    """``Client(scheduler)`` within :data:`HANDSHAKE_DEADLINE_S`, whatever the peer does.

    distributed's own ``timeout`` covers the TCP connection, not a peer that accepts and
    never speaks the protocol (the handshake then waits forever): the client is built in
    a daemon thread and given up after the deadline.
    """
    import threading

    box: dict = {}

    def connect():
        try:
            box["client"] = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S:g}s")
        except BaseException as exc:  # noqa: BLE001 - reported below
            box["error"] = exc

    t = threading.Thread(target=connect, name="judderlab-dask-connect", daemon=True)
    t.start()
    t.join(HANDSHAKE_DEADLINE_S)
    if t.is_alive():
        raise ModelError(f"cannot connect to the Dask scheduler {scheduler}: no answer within "
                         f"{HANDSHAKE_DEADLINE_S:g} s (is it a Dask scheduler?)", field="--scheduler")
    if "error" in box:
        exc = box["error"]
        if isinstance(exc, (OSError, TimeoutError, ValueError, TypeError)) or "Timeout" in type(exc).__name__:
            raise ModelError(f"cannot connect to the Dask scheduler {scheduler}: {exc}", field="--scheduler") from None
        raise exc
    return box["client"]


def _wait_for_workers(client, scheduler: str) -> None:
    """ModelError when the scheduler has no worker within :data:`WORKER_WAIT_S` (the run would hang)."""
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_S)
    except Exception as exc:  # noqa: BLE001 - TimeoutError, or distributed's own
        if "imeout" not in type(exc).__name__ and not isinstance(exc, TimeoutError):
            raise
        raise ModelError(f"the Dask scheduler {scheduler} has no workers (none joined within {WORKER_WAIT_S:g} s); "
                         "start dask-worker processes against it, or use --workers N", field="--scheduler") from None


def run_tasks(function: Callable, payloads: Sequence, *, keys: Sequence[str] | None = None, store=None,
              scheduler: str | None = None, workers: int | None = None, client=None,
              kwargs: dict | None = None, progress: Callable[[int, int], None] | None = None,
              on_result: Callable[[int, dict], None] | None = None) -> tuple[list, dict]:
    """Run ``function(payload, **kwargs)`` for every payload; results in payload order.

    Parameters
    ----------
    function : callable
        a module-level function (Dask pickles it by reference) returning a dict of arrays.
    payloads : sequence
        picklable task inputs.
    keys : sequence of str, optional
        a key per payload (e.g. :func:`~judderlab.scaleout.payload_key`); needed with a store.
    store : ChunkStore, optional
        reuse and write finished tasks.
    scheduler, workers :
        see :func:`dask_client`; neither = in-process.
    client : distributed.Client, optional
        an open client to use instead (not closed here).
    kwargs : dict, optional
        keyword arguments of every call (not part of the keys: e.g. a thread count).
    progress : callable(done, total), optional
    on_result : callable(index, result), optional
        called as each task finishes (in completion order).

    Returns
    -------
    results : list
    info : dict
        ``computed`` and ``reused`` task counts and the ``backend`` used.
    """
    n = len(payloads)
    kwargs = dict(kwargs or {})
    if store is not None and keys is None:
        raise ModelError("a chunk store needs task keys")
    if keys is not None and len(keys) != n:
        raise ModelError("one key per task expected")
    results: list = [None] * n
    reused = 0
    if store is not None:
        for i, key in enumerate(keys):
            got = store.load(key)
            if got is not None:
                results[i] = got
                reused += 1
    todo = [i for i in range(n) if results[i] is None]
    done = n - len(todo)
    if progress is not None:
        progress(done, n)

    def finished(i, result):
        nonlocal done
        results[i] = result
        if store is not None:
            store.save(keys[i], result)
        done += 1
        if on_result is not None:
            on_result(i, result)
        if progress is not None:
            progress(done, n)

    if client is None and scheduler is None and workers is None:
        for i in todo:
            finished(i, function(payloads[i], **kwargs))
        backend = "in-process"
    elif client is not None:
        _run_dask(client, function, payloads, todo, keys, kwargs, finished)
        backend = f"dask {client.scheduler.address}"
    else:
        with dask_client(scheduler, workers) as c:
            backend = f"dask {scheduler}" if scheduler else f"dask LocalCluster ({workers} workers)"
            _run_dask(c, function, payloads, todo, keys, kwargs, finished)
    return results, {"computed": len(todo), "reused": reused, "backend": backend, "tasks": n}


def _run_dask(client, function, payloads, todo, keys, kwargs, finished):
    if not todo:
        return
    from distributed import wait

    futures = {}
    for i in todo:
        name = f"judderlab-task-{keys[i]}" if keys is not None else None
        fut = client.submit(function, payloads[i], key=name, pure=False, **kwargs) if name else \
            client.submit(function, payloads[i], pure=False, **kwargs)
        futures[fut] = i
    address = getattr(getattr(client, "scheduler", None), "address", "")
    pending = list(futures)
    done = 0
    try:
        while pending:
            try:
                ready, not_done = wait(pending, timeout=POLL_S, return_when="FIRST_COMPLETED")
            except Exception as exc:  # noqa: BLE001 - distributed's TimeoutError: nothing finished yet
                if "imeout" not in type(exc).__name__ and not isinstance(exc, TimeoutError):
                    raise
                answered, _ = _bounded(client.scheduler_info, LIVENESS_S)  # a round trip to the scheduler
                if not answered:
                    raise _hung(address, done, len(futures)) from None
                continue
            for fut in ready:
                got, value = _bounded(fut.result, LIVENESS_S)
                if not got:
                    if isinstance(value, BaseException):
                        raise value  # the task's own error, as before
                    raise _hung(address, done, len(futures))
                finished(futures[fut], value)
                done += 1
            pending = list(not_done)
    finally:
        _bounded(lambda: [fut.release() for fut in futures], CLOSE_S)


def _hung(address: str, done: int, total: int) -> ModelError:
    return ModelError(
        f"the Dask scheduler {address} stopped answering during the run (no answer within {LIVENESS_S:g} s "
        f"after {POLL_S:g} s without a finished task); {done} of {total} tasks had finished (with --out their "
        "chunks are kept and a rerun resumes)", field="--scheduler")


