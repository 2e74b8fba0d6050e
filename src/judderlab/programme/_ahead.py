"""Chunks computed ahead of the caller, in stages on threads (the in-process pipelines).

:class:`Ahead` is the task function :func:`judderlab.scaleout.run_tasks` calls chunk by
chunk in chunk order: when a chunk is asked for, it starts that chunk and the next ones
ahead, each as far as its distance allows, and returns the asked chunk's result when it
is there. The bench programme (:mod:`judderlab.programme.runner`) has one stage (a chunk's
bench run on a driver thread, two chunks at once on one pool of kernel threads); the launch
Monte Carlo (:mod:`judderlab.programme.montecarlo`) has two (a chunk's set-up, then its
engine run, each on a thread of its own, while the caller rates the chunk before). Only
when the stages run is decided here; what they compute is the caller's.
"""

from __future__ import annotations

from itertools import islice

__all__ = ["Ahead"]


class Ahead:
    """Chunks' stages started ahead of the caller.

    ``stages``: the chunk's stages in order, each a callable ``submit(payload, previous,
    **kwargs)`` that submits stage s of a chunk to its executor and returns the future;
    ``previous`` is the future of the chunk's stage s - 1 (None for stage 0), ``kwargs``
    those of the call that starts it (run_tasks' ``kwargs``). ``wanted``:
    the chunk indices to be computed, increasing (default all; the others, e.g. reused
    from a chunk store, are never started ahead); ``executors``: shut down by
    :meth:`close` in this order; ``started``: called once, on the caller's thread, when
    the first chunks have been started.

    When chunk i is asked for, its last stage is started, then the d-th chunk of
    ``wanted`` after i (d = 1 .. number of stages) up to stage ``stages - d`` (at most
    the last): with one stage, the chunk and the next; with two, the chunk's and the
    next one's last stage and the one after's first. A stage is started once, its
    earlier stages before it. The result (or error) of the chunk's last stage is
    returned; the chunk's futures are dropped then.
    """

    def __init__(self, payloads, wanted, stages, executors, started=None):
        self.payloads = payloads
        self.wanted = list(range(len(payloads)) if wanted is None else wanted)
        self.index = {id(p): i for i, p in enumerate(payloads)}
        self.stages = tuple(stages)
        self.futures = [{} for _ in self.stages]  # per stage: chunk index -> future
        self.executors = tuple(executors)
        self.started = started

    def _start(self, s, i, kwargs):
        """Stage s of chunk i, submitted (after its earlier stages) unless it was already."""
        futures = self.futures[s]
        if i not in futures:
            previous = self._start(s - 1, i, kwargs) if s else None
            futures[i] = self.stages[s](self.payloads[i], previous, **kwargs)
        return futures[i]

    def __call__(self, payload, **kwargs):
        i = self.index[id(payload)]
        last = len(self.stages) - 1
        self._start(last, i, kwargs)
        for d, j in enumerate(islice((j for j in self.wanted if j > i), last + 1), start=1):
            self._start(min(last, last + 1 - d), j, kwargs)
        if self.started is not None:
            started, self.started = self.started, None
            started()
        future = self.futures[last].pop(i)
        for futures in self.futures[:last]:
            futures.pop(i, None)
        return future.result()

    def close(self):
        """Drop what has not started (last stage first) and wait for what runs."""
        for futures in reversed(self.futures):
            for f in futures.values():
                f.cancel()
        for executor in self.executors:
            executor.shutdown(wait=True)
