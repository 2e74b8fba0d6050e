"""The virtual bench's batch API over the scale-out backends.

:func:`run_bench_tasks` runs a list of :class:`~judderlab.bench.BenchCase` like
:func:`judderlab.bench.run_bench`, cut into tasks of ``chunk_size`` cases, in-process or
on Dask, with the finished tasks kept in a :class:`~judderlab.scaleout.ChunkStore` for
resume; it returns the per-case records (:meth:`~judderlab.bench.BenchResult.to_records`,
the keys of ``judderlab bench --json``) in case order. Every case is simulated
independently (the kernel is element-wise over the batch), so the records equal those of
one ``run_bench`` call on all cases, whatever the chunking or backend, as long as the
cases share one friction-law family (linear laws are run as polynomials when a chunk also
holds a polynomial law: keep such mixes in one chunk, or convert the laws first).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

__all__ = ["bench_task", "run_bench_tasks"]


@dataclass(frozen=True)
class _BenchTask:
    cases: tuple
    options: tuple  # sorted (name, value) pairs of run_bench keyword arguments

    def key(self) -> str:
        from judderlab import __version__
        from judderlab.scaleout.store import payload_key

        return payload_key("bench-task-1", __version__, repr(self.cases), repr(self.options))


def bench_task(task: _BenchTask, threads: int | None = None) -> dict:
    """run_bench on one task's cases; the records as one JSON text (a 0-d string array)."""
    from judderlab.bench import run_bench

    result = run_bench(list(task.cases), traces=False, threads=threads, **dict(task.options))
    return {"records": np.array(json.dumps(result.to_records()))}


def run_bench_tasks(cases, *, chunk_size: int = 2000, scheduler: str | None = None, workers: int | None = None,
                    client=None, out=None, threads: int | None = None, progress=None, **options):
    """Run bench cases in tasks of ``chunk_size``; per-case records in case order.

    Parameters
    ----------
    cases : sequence of BenchCase
    chunk_size : int
        cases per task.
    scheduler, workers, client :
        backend (see :func:`judderlab.scaleout.run_tasks`); default in-process.
    out : path, optional
        directory of finished tasks (``out/chunks``), reused on resume.
    threads : int, optional
        kernel threads per task (default: all cores in-process, 1 on Dask workers).
    **options :
        keyword arguments of :func:`judderlab.bench.run_bench` (``damping``, ``dt``,
        ``output_interval``, ``estimator``, ``strategy``, ``parameters``, ``protocol``,
        ...; ``traces`` is always False).

    Returns
    -------
    records : list of dict
    info : dict
        tasks computed and reused, backend.
    """
    from pathlib import Path

    from judderlab.errors import ModelError
    from judderlab.scaleout.backend import chunk_bounds, run_tasks
    from judderlab.scaleout.store import ChunkStore

    cases = list(cases)
    if not cases:
        raise ModelError("no bench cases to run")
    if "traces" in options or "progress" in options:
        raise ModelError("run_bench_tasks keeps no traces and reports progress per task", field="options")
    opts = tuple(sorted(options.items()))
    tasks = [_BenchTask(tuple(cases[a:b]), opts) for a, b in chunk_bounds(len(cases), int(chunk_size))]
    distributed = client is not None or scheduler is not None or workers is not None
    results, info = run_tasks(bench_task, tasks, keys=[t.key() for t in tasks],
                              store=ChunkStore(Path(out) / "chunks", prefix="bench") if out is not None else None,
                              scheduler=scheduler, workers=workers, client=client,
                              kwargs={"threads": threads if threads is not None else (1 if distributed else None)},
                              progress=progress)
    records = [rec for r in results for rec in json.loads(str(r["records"]))]
    return records, info
