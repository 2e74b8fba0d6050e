"""Run a bench programme: the temperature history first, then the engagements in chunks.

:func:`run_programme` glues the friction map (:mod:`judderlab.friction.thermal_map`),
the thermal time line (:mod:`judderlab.programme.schedule`), the virtual bench
(:func:`judderlab.bench.run_bench`, the batched kernel) and the scale-out backends
(:mod:`judderlab.scaleout`):

1. the programme's temperature history and facing states are advanced engagement by
   engagement (closed form, in-process, milliseconds per thousand engagements);
2. every engagement gets its friction law: the map's law at its plate temperature (or
   the after-cooling law in force), plus its scatter;
3. the engagements are cut into chunks of ``chunk_size`` (in time order); each chunk is
   one task, a pure function of its payload (laws, speeds, bench settings) computed by
   ``run_bench`` in-process or on Dask workers; with ``out`` each finished chunk is
   written to ``out/chunks/`` and reused on a later run with the same inputs;
4. R, the verdict and the per-stage statistics are assembled
   (:class:`~judderlab.programme.result.ProgrammeResult`).

The numbers depend on the material, the programme (stages, scatter, seed, bench and
thermal settings) and the engagement count only, never on the chunk size, the backend or
the number of workers: the random draws are made per stage in step 1, and all laws of a
programme are brought to one friction-law family before chunking, so that every chunk
runs the same kernel arithmetic.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction, PolynomialFriction, TableFriction
from judderlab.programme._ahead import Ahead

__all__ = ["DEFAULT_CHUNK_SIZE", "ChunkPayload", "compute_chunk", "run_programme"]

DEFAULT_CHUNK_SIZE = 5000
_VERDICT_CODE = {"judder-prone": 1, "low judder sensitivity": 0, "not measurable": -1}


@dataclass(frozen=True)
class ChunkPayload:
    """One task: consecutive engagements of a programme.

    start : index of the first engagement; speeds [rad/s]; either ``mu0`` and
    ``gradient`` arrays (linear laws, compact) or ``laws`` (a tuple of friction laws);
    the bench settings (``damping`` None = escalate, ``dt``, ``output_interval`` [s],
    ``estimator``) and set-up (``parameters``, ``protocol``).
    """

    start: int
    speeds: np.ndarray
    mu0: np.ndarray | None
    gradient: np.ndarray | None
    laws: tuple | None
    damping: float | None
    dt: float
    output_interval: float
    estimator: str
    threshold: float
    parameters: object
    protocol: object

    def __len__(self):
        return int(self.speeds.size)

    def key(self) -> str:
        from judderlab import __version__
        from judderlab.scaleout import payload_key

        laws = "linear" if self.laws is None else repr(self.laws)
        return payload_key("programme-chunk-1", __version__, self.start, self.speeds, self.mu0, self.gradient, laws,
                           self.damping, self.dt, self.output_interval, self.estimator, self.threshold,
                           repr(self.parameters), repr(self.protocol))


def compute_chunk(payload: ChunkPayload, threads: int | None = None, pool=None) -> dict:
    """Simulate one chunk on the virtual bench; per-engagement arrays.

    ``pool``: an executor of ``threads`` threads the linear laws' tasks run on
    (:func:`~judderlab.bench.fast.simulate_evaluate`), shared by consecutive chunks.

    Returns
    -------
    dict of ndarray
        ``R``, ``R_lin``, ``R_logdec``, ``C_coupled``, ``C_free`` [N*m*s/rad];
        ``verdict`` (1 judder-prone, 0 low sensitivity, -1 not measurable);
        ``converged`` (bool); ``level`` (damping level, 1..11); ``damping`` [N*m*s/rad].
    """
    from judderlab.bench.run import BenchCase, run_bench_columns, run_bench_linear_columns

    n = len(payload)
    strategy = "sequential" if payload.damping is None else "all-levels"
    if payload.laws is None:  # linear laws as arrays, no object per engagement (None: not on that path)
        out = run_bench_linear_columns(payload.mu0, payload.gradient, payload.speeds, parameters=payload.parameters,
                                       protocol=payload.protocol, damping=payload.damping,
                                       estimator=payload.estimator, dt=payload.dt,
                                       output_interval=payload.output_interval, threshold=payload.threshold,
                                       threads=threads, pool=pool)
        if out is not None:
            out["n"] = np.array(n)
            return out
    if payload.laws is None:
        laws = [LinearFriction(float(a), float(b)) for a, b in zip(payload.mu0.tolist(), payload.gradient.tolist())]
    else:
        laws = list(payload.laws)
    speeds = payload.speeds.tolist()
    if bool(np.all(np.isfinite(payload.speeds) & (payload.speeds > 0))) and all(hasattr(x, "_compiled") for x in laws):
        # BenchCase's checks shown for the whole chunk at once: the cases made without them
        cases = [BenchCase._checked("programme", str(payload.start + k), laws[k], float(w))
                 for k, w in enumerate(speeds)]
    else:  # the first bad case raises BenchCase's error
        cases = [BenchCase("programme", str(payload.start + k), laws[k], float(w)) for k, w in enumerate(speeds)]
    out = run_bench_columns(cases, parameters=payload.parameters, protocol=payload.protocol, damping=payload.damping,
                            estimator=payload.estimator,
                            strategy=strategy,
                            dt=payload.dt, output_interval=payload.output_interval,
                            threshold=payload.threshold, threads=threads)
    out["n"] = np.array(n)
    return out


class _Ahead(Ahead):
    """:func:`compute_chunk` in-process with the next chunk started while one runs.

    For chunks of linear laws on the fused kernel (the columns' path of
    :func:`~judderlab.bench.run.run_bench_linear_columns`: no other state is shared by
    two chunks at once). Called as run_tasks calls the task function (in chunk order), it
    starts the chunk asked for and the next one of ``wanted`` on a driver thread each; both chunks' tasks
    run on one pool of ``threads`` worker threads, the next chunk's queued behind the
    current one's, so that no core idles at the end of a chunk. Each chunk's tasks and
    numbers are those of a call of its own; its result (or error) is returned when asked
    for. :meth:`close` drops what has not started and waits for the rest. (The scheduling:
    :class:`~judderlab.programme._ahead.Ahead`'s, one stage.)
    """

    def __init__(self, payloads, wanted, threads, started=None):
        from concurrent.futures import ThreadPoolExecutor

        workers = ThreadPoolExecutor(threads, thread_name_prefix="judderlab-bench")
        drivers = ThreadPoolExecutor(2, thread_name_prefix="judderlab-chunk")

        def bench(payload, _, threads=None):  # threads: the task's (run_tasks' kwargs)
            return drivers.submit(compute_chunk, payload, threads=threads, pool=workers)

        super().__init__(payloads, wanted, stages=(bench,), executors=(drivers, workers), started=started)


# --- laws per engagement ---------------------------------------------------------------------
def _all_linear(fmap) -> bool:
    return all(isinstance(law, LinearFriction) for law in fmap.laws) and \
        all(isinstance(law, LinearFriction) for _, _, law in fmap.after_cooling)


def _linear_coefficients(fmap, plate, applies):
    """mu0 and gradient per engagement by the map's rule, vectorised (linear laws only)."""
    ts = np.asarray(fmap.temperatures, dtype=float)
    m0 = np.array([law.mu0 for law in fmap.laws])
    g = np.array([law.gradient for law in fmap.laws])
    mu0 = np.interp(plate, ts, m0)  # linear between the conditions, held constant outside
    grad = np.interp(plate, ts, g)
    for k, (_, _, law) in enumerate(fmap.after_cooling):
        sel = applies == k
        mu0[sel] = law.mu0
        grad[sel] = law.gradient
    return mu0, grad


_BLOCK = 65536  # engagements per block of the element-wise work on a whole programme (bounded temporaries)


def _labels(fmap, plate, applies):
    """Label index per engagement into a label table (condition names, 'A..B', after-cooling names)."""
    ts = np.asarray(fmap.temperatures, dtype=float)
    names = list(fmap.names)
    table = names + [f"{a}..{b}" for a, b in zip(names, names[1:])] + [n for _, n, _ in fmap.after_cooling]
    labels = np.empty(plate.size, dtype=np.int16)
    clamped = np.empty(plate.size, dtype=bool)
    for a in range(0, plate.size, _BLOCK):  # element-wise: block by block, the temporaries a block's
        p, app = plate[a:a + _BLOCK], applies[a:a + _BLOCK]
        k = np.searchsorted(ts, p, side="right") - 1  # condition at or below
        between = (k >= 0) & (k < ts.size - 1) & (p > ts[np.clip(k, 0, ts.size - 1)])
        idx = np.where(between, len(names) + k, np.clip(k, 0, ts.size - 1))
        ac = app >= 0
        labels[a:a + _BLOCK] = np.where(ac, len(names) + max(len(names) - 1, 0) + app, idx)
        clamped[a:a + _BLOCK] = ~ac & ((p < ts[0] - fmap.range_margin) | (p > ts[-1] + fmap.range_margin))
    return labels, table, clamped


def _harmonise(laws):
    """Bring laws to one kernel family (so every chunk runs the same arithmetic)."""
    kinds = {type(law) for law in laws}
    if kinds <= {LinearFriction, PolynomialFriction} and PolynomialFriction in kinds:
        size = max(2 if isinstance(law, LinearFriction) else len(law.coefficients) for law in laws)
        out = []
        for law in laws:
            c = (law.mu0, law.gradient) if isinstance(law, LinearFriction) else tuple(law.coefficients)
            out.append(PolynomialFriction(tuple(float(x) for x in c) + (0.0,) * (size - len(c))))
        return out
    if TableFriction in kinds:
        laws = [law if isinstance(law, TableFriction) else _as_table(law) for law in laws]
        size = max(len(law.speeds) for law in laws)
        out = []
        for law in laws:
            s, m = list(law.speeds), list(law.mu_values)
            top = s[-1]
            for k in range(size - len(s)):  # the law holds mu beyond its last node anyway
                s.append(top + 1.0 + k)
                m.append(m[-1])
            out.append(TableFriction(tuple(s), tuple(m)))
        return out
    if len(kinds) > 1:
        return [_as_table(law) for law in laws]
    return list(laws)


def _as_table(law, speed=12.0, points=49):
    v = np.linspace(0.0, speed, points)
    return TableFriction(tuple(float(x) for x in v), tuple(float(m) for m in np.asarray(law.mu(v), dtype=float)))


# --- the run -----------------------------------------------------------------------------
def run_programme(material, programme=None, *, engagements: int | None = None, seed: int | None = None,
                  scheduler: str | None = None, workers: int | None = None, client=None, out=None,
                  chunk_size: int | None = None, threads: int | None = None, parameters=None, protocol=None,
                  progress=None, on_chunk=None, keep=None, engagement_sink=None):
    """Run a bench programme on a material.

    Parameters
    ----------
    material : Material
        its conditions give the friction map mu(v, T) (see thermal_map).
    programme : Programme, optional
        default: the thesis-like 60,000-engagement programme.
    engagements : int, optional
        total engagements, shared out over the stages in proportion.
    seed : int, optional
        overrides the programme's seed.
    scheduler, workers, client :
        scale-out backend (see :func:`judderlab.scaleout.run_tasks`); default in-process.
    out : path, optional
        directory for finished chunks (``out/chunks``; reused on resume). The result
        files are written by :meth:`ProgrammeResult.write`.
    chunk_size : int, optional
        engagements per task (default: the programme's ``[bench] chunk_size``).
    threads : int, optional
        kernel threads per task (default: all cores in-process, 1 on Dask workers).
    parameters : BenchParameters, optional
    protocol : EngagementProtocol, optional
    progress : callable(done, total), optional
        called per finished chunk (engagements done, total).
    on_chunk : callable(index, result), optional
        called as each chunk finishes.
    keep : collection of str, optional
        the engagement columns the result holds (default all); the columns of the stage
        statistics (:data:`~judderlab.programme.result.SUMMARY_KEYS`) are always kept. A
        long programme's result is then smaller (the command line keeps only these).
    engagement_sink : callable(columns), optional
        called with the engagement columns (all of them, as :attr:`ProgrammeResult.engagements`
        holds them) of each chunk in engagement order as the chunks finish (e.g. an
        :class:`~judderlab.programme.result.EngagementCsvWriter`'s ``write``): the table
        streamed to disk chunk by chunk.

    Returns
    -------
    ProgrammeResult
    """
    _import_steps()
    t0 = time.perf_counter()
    programme, parameters, protocol = _inputs(programme, engagements, seed, parameters, protocol)
    thermal, fmap, sched = _schedule(material, programme, parameters, protocol)
    t_plan = time.perf_counter()
    laws = _engagement_laws(material, fmap, sched, parameters)
    held, laws_needed = _release_unused(sched, laws, keep, engagement_sink)
    chunks = _plan_chunks(programme, sched, laws, parameters, protocol, chunk_size, out)
    stream = _InOrder(chunks.bounds, sched, laws, held, on_chunk, engagement_sink)
    t_run = time.perf_counter()
    results, info = _run_chunks(chunks, stream, programme.bench, parameters, protocol, linear=laws.linear,
                                scheduler=scheduler, workers=workers, client=client, threads=threads,
                                progress=progress)
    t_done = time.perf_counter()
    size, n_chunks = chunks.size, len(chunks.payloads)
    del chunks  # the chunks' views of the inputs
    if not laws_needed:  # only the per-engagement laws' columns use them (mu_op, dmu_dv_s_m)
        laws.mu0 = laws.gradient = laws.laws = None
    merged = _merge(results)
    del results
    meta = _metadata(material, programme, thermal, fmap, laws, engagements=len(sched), chunk_size=size,
                     chunks=n_chunks, info=info, times=(t0, t_plan, t_run, t_done))
    return _result(material, programme, sched, laws, merged, meta, keep)


# --- the run's steps (in the order run_programme takes them) -----------------------------------
def _import_steps():
    """The steps' modules loaded before the clock starts (the seconds_* time the work, not imports)."""
    from judderlab.bench import BenchParameters, EngagementProtocol  # noqa: F401
    from judderlab.friction.thermal_map import ExtrapolationWarning, friction_map  # noqa: F401
    from judderlab.programme.file import _positive_int, default_programme, scale_engagements  # noqa: F401
    from judderlab.programme.result import ProgrammeResult  # noqa: F401
    from judderlab.programme.schedule import plan_programme, scatter_law  # noqa: F401
    from judderlab.scaleout import ChunkStore, chunk_bounds, run_tasks  # noqa: F401
    from judderlab.thermal import shipped_thermal  # noqa: F401


def _inputs(programme, engagements, seed, parameters, protocol):
    """The programme (default, scaled to ``engagements``, reseeded) and the bench's set-up (defaults)."""
    from dataclasses import replace

    from judderlab.bench import BenchParameters, EngagementProtocol
    from judderlab.programme.file import _positive_int, default_programme, scale_engagements

    programme = default_programme() if programme is None else programme
    if engagements is not None:
        programme = scale_engagements(programme, engagements)
    if seed is not None:
        programme = replace(programme, seed=_positive_int(seed, "seed", None, minimum=0))
    parameters = BenchParameters() if parameters is None else parameters
    protocol = EngagementProtocol() if protocol is None else protocol
    return programme, parameters, protocol


def _schedule(material, programme, parameters, protocol):
    """The thermal model, the friction map and the programme's temperature history (step 1)."""
    from judderlab.friction.thermal_map import friction_map
    from judderlab.programme.schedule import plan_programme
    from judderlab.thermal import shipped_thermal

    thermal = shipped_thermal().with_(**programme.thermal)
    fmap = friction_map(material, cooled_below=programme.facing.cooled_below,
                        stress_margin=programme.facing.stress_margin, range_margin=programme.facing.range_margin)
    try:
        sched = plan_programme(fmap, programme, thermal, parameters, protocol)
    except ModelError as exc:
        if exc.file is None and (exc.field or "").startswith("conditions.") and getattr(material, "file", None):
            raise ModelError(exc.message, file=material.file, field=exc.field) from None  # name the material file
        raise
    return thermal, fmap, sched


@dataclass
class _Laws:
    """Every engagement's friction law and label (:func:`_engagement_laws`).

    ``linear``: all laws linear, held as ``mu0`` and ``gradient`` arrays (``laws`` None);
    otherwise ``laws``, a list brought to one kernel family (``mu0``, ``gradient`` None).
    ``v_op`` [m/s]; ``labels`` index ``label_table``; ``clamped``: outside the conditions'
    range. A field is set to None once nothing needs it any more (run_programme).
    """

    linear: bool
    mu0: np.ndarray | None
    gradient: np.ndarray | None
    laws: list | None
    v_op: np.ndarray | None
    labels: np.ndarray
    label_table: list
    clamped: np.ndarray


def _engagement_laws(material, fmap, sched, parameters) -> _Laws:
    """Every engagement's law (map, after-cooling, scatter), label and v_op, checked (step 2)."""
    from judderlab.friction.thermal_map import ExtrapolationWarning
    from judderlab.programme.schedule import scatter_law

    # mu(v_op) is taken from the laws (ProgrammeResult.build): the schedule's copy goes at
    # once, and the scatter's once it is in the laws (a long programme holds fewer arrays at once)
    sched.mu_op = None
    linear = _all_linear(fmap)
    if linear:
        mu0, grad = _linear_coefficients(fmap, sched.plate, sched.applies)
        mu0 += sched.d_mu0  # in place: fresh arrays of np.interp (the same sums)
        grad += sched.d_gradient
        sched.d_mu0 = sched.d_gradient = None
        laws = None
    label_idx, label_table, clamped = _labels(fmap, sched.plate, sched.applies)
    if clamped.any():
        lo, hi = fmap.range
        # stacklevel: run_programme's caller (this step is called by run_programme)
        warnings.warn(f"{material.name}: {int(clamped.sum())} engagement(s) at plate temperatures more than "
                      f"{fmap.range_margin:g} K outside the conditions' range {lo:g} .. {hi:g} degC; the nearest "
                      f"condition's law was used (no extrapolation)", ExtrapolationWarning, stacklevel=3)
    if not linear:
        base, _, _ = fmap.laws_at(sched.plate, sched.applies) if not clamped.any() else _quiet_laws(fmap, sched)
        laws = _harmonise([scatter_law(law, a, b) for law, a, b in
                           zip(base, sched.d_mu0.tolist(), sched.d_gradient.tolist())])
        sched.d_mu0 = sched.d_gradient = None
        mu0 = grad = None
    v_op = parameters.mean_radius * sched.speed
    _check_positive(mu0, grad, laws, v_op, material)
    return _Laws(linear, mu0, grad, laws, v_op, label_idx, label_table, clamped)


def _release_unused(sched, laws: _Laws, keep, engagement_sink):
    """The engagement columns held (None: all) and whether the laws are; the unneeded inputs dropped."""
    from judderlab.programme.result import SUMMARY_KEYS

    # the columns the result holds (ProgrammeResult.build) and the sink's: a schedule array
    # or an input neither needs goes as soon as nothing else does (with keep, e.g. the command
    # line's SUMMARY_KEYS, a long programme's peak memory is that of fewer arrays)
    held = None if keep is None else set(keep) | set(SUMMARY_KEYS)
    if engagement_sink is None and held is not None:
        if "time_h" not in held:
            sched.time = None
        if "peak_degC" not in held:
            sched.peak = None
        laws_needed = bool(held & {"mu_op", "dmu_dv_s_m"})
        if not laws_needed:
            laws.v_op = None
    else:
        laws_needed = True
    return held, laws_needed


@dataclass
class _Chunks:
    """The programme's chunks (:func:`_plan_chunks`): ``size`` of its ``engagements`` each, their
    ``bounds``, ``payloads`` and store ``keys``; ``store`` the ``out/chunks`` store (or None)."""

    size: int
    engagements: int
    bounds: list
    payloads: list
    keys: list
    store: object


def _plan_chunks(programme, sched, laws: _Laws, parameters, protocol, chunk_size, out) -> _Chunks:
    """The engagements cut into chunk payloads (in time order), their keys and the chunk store (step 3)."""
    from judderlab.bench.r_factor import R_THRESHOLD
    from judderlab.scaleout import ChunkStore, chunk_bounds

    size = programme.bench.chunk_size if chunk_size is None else int(chunk_size)
    bounds = chunk_bounds(len(sched), size)
    # views of the programme's arrays (pickled as their own data for Dask workers, hashed
    # alike): no second copy of the inputs in memory
    mu0, grad, all_laws = laws.mu0, laws.gradient, laws.laws
    payloads = [ChunkPayload(start=a, speeds=sched.speed[a:b],
                             mu0=None if all_laws is not None else mu0[a:b],
                             gradient=None if all_laws is not None else grad[a:b],
                             laws=None if all_laws is None else tuple(all_laws[a:b]),
                             damping=programme.bench.damping,
                             dt=programme.bench.dt, output_interval=programme.bench.output_interval,
                             estimator=programme.bench.estimator, threshold=R_THRESHOLD, parameters=parameters,
                             protocol=protocol)
                for a, b in bounds]
    keys = [p.key() for p in payloads]
    store = ChunkStore(Path(out) / "chunks") if out is not None else None
    return _Chunks(size, len(sched), bounds, payloads, keys, store)


class _InOrder:
    """Each finished chunk's result to ``on_chunk``, then in engagement order to the sink and
    stripped of the bench columns the result does not hold (``drop``)."""

    def __init__(self, bounds, sched, laws: _Laws, held, on_chunk, engagement_sink):
        from judderlab.programme.result import bench_columns_used

        self.bounds, self.sched, self.laws = bounds, sched, laws
        self.on_chunk, self.sink = on_chunk, engagement_sink
        # the bench columns the result does not hold (C_coupled, C_free; with keep, the columns
        # left out) are dropped from each chunk's result once the store and the sink have it
        used = bench_columns_used(held)
        self.drop = tuple(k for k in ("R", "R_lin", "R_logdec", "C_coupled", "C_free", "verdict", "converged",
                                      "level", "damping") if k not in used)
        self.pending: dict = {}
        self.written = 0  # chunks given to the sink so far (engagement order)

    def on_result(self):
        """run_tasks' ``on_result``: :meth:`finished`, or None when there is nothing to do per chunk."""
        return self.finished if (self.on_chunk or self.sink or self.drop) else None

    def finished(self, i, r):
        """Chunk i finished: to ``on_chunk`` now, to the sink once the chunks before it are there."""
        if self.on_chunk is not None:
            self.on_chunk(i, dict(r))
        self.pending[i] = r
        self._flush()  # in engagement order (Dask finishes chunks in any order)

    def rest(self, results):
        """The chunks not reported as finished (the reused ones) and those still pending."""
        if self.sink is not None or self.drop:
            for i in range(self.written, len(results)):
                if i not in self.pending:
                    self.pending[i] = results[i]
            self._flush()

    def _flush(self):
        """The pending chunks that come next in engagement order, emitted."""
        while self.written in self.pending:
            self._emit(self.written, self.pending.pop(self.written))
            self.written += 1

    def _emit(self, i, r):
        """Chunk i's engagement columns to the sink; its unheld bench columns dropped."""
        from judderlab.programme.result import engagement_columns

        a, b = self.bounds[i]
        if self.sink is not None:
            sched, laws = self.sched, self.laws
            self.sink(engagement_columns(
                speed=sched.speed[a:b], time=sched.time[a:b], plate=sched.plate[a:b], flywheel=sched.flywheel[a:b],
                peak=sched.peak[a:b], applies=sched.applies[a:b], stage=sched.stage[a:b], energy=sched.energy[a:b],
                labels=laws.labels[a:b], label_table=laws.label_table, clamped=laws.clamped[a:b],
                mu0=None if laws.mu0 is None else laws.mu0[a:b],
                gradient=None if laws.gradient is None else laws.gradient[a:b],
                laws=None if laws.laws is None else laws.laws[a:b], v_op=laws.v_op[a:b], bench=r))
        for k in self.drop:  # the chunk store has saved it whole already
            r.pop(k, None)


def _run_chunks(chunks: _Chunks, stream: _InOrder, bench, parameters, protocol, *, linear, scheduler, workers,
                client, threads, progress):
    """The chunks computed in-process (flowing on one pool), on Dask or reused from the store (step 3)."""
    from judderlab.scaleout import run_tasks

    payloads, total = chunks.payloads, chunks.engagements
    distributed = client is not None or scheduler is not None or workers is not None
    task_threads = threads if threads is not None else (1 if distributed else None)

    def chunk_progress(done, n):
        if progress is not None:
            progress(sum(len(payloads[i]) for i in range(done)) if done < n else total, total)

    ahead = None
    if not distributed and linear and _fused_linear():
        ahead = _flowing(chunks, task_threads, bench, parameters, protocol)
    try:
        results, info = run_tasks(compute_chunk if ahead is None else ahead, payloads, keys=chunks.keys,
                                  store=chunks.store, scheduler=scheduler, workers=workers, client=client,
                                  kwargs={"threads": task_threads},
                                  progress=chunk_progress if progress is not None else None,
                                  on_result=stream.on_result())
    finally:
        if ahead is not None:
            ahead.close()
        ahead = None  # (its payloads)
    stream.rest(results)
    return results, info


def _flowing(chunks: _Chunks, task_threads, bench, parameters, protocol):
    """In-process linear laws: the chunks' tasks flowing from one chunk to the next on one pool
    (:class:`_Ahead`, the kernels warmed up), or None (one thread, or one chunk to compute)."""
    from judderlab.drivetrain.simulate import _cores

    n_threads = int(task_threads) if task_threads else _cores()
    wanted = [i for i, k in enumerate(chunks.keys) if chunks.store is None or not chunks.store.has(k)]
    if n_threads > 1 and len(wanted) > 1:
        from judderlab.bench.run import linear_columns_warmup

        # the fused kernel loaded here, the damping estimators while the first chunks' kernels run
        estimators = linear_columns_warmup(parameters, protocol, dt=bench.dt, output_interval=bench.output_interval)
        return _Ahead(chunks.payloads, wanted, n_threads, started=estimators)
    return None


def _merge(results) -> dict:
    """The chunks' bench columns end to end (step 4)."""
    # column by column, each chunk's array dropped once copied (one copy of the results at a time)
    merged = {}
    for k in [k for k in results[0] if k != "n"]:
        merged[k] = np.concatenate([r.pop(k) for r in results])
    return merged


def _metadata(material, programme, thermal, fmap, laws: _Laws, *, engagements, chunk_size, chunks, info,
              times) -> dict:
    """The run's metadata (run.json): inputs, settings, chunks and seconds (step 4)."""
    from judderlab import __version__

    t0, t_plan, t_run, t_done = times
    return dict(judderlab=__version__, material=material.name, material_file=material.file,
                programme=programme.name, programme_file=programme.file, seed=programme.seed,
                engagements=engagements, chunk_size=chunk_size, chunks=chunks, chunks_computed=info["computed"],
                chunks_reused=info["reused"], backend=info["backend"], linear_laws=laws.linear,
                damping=programme.bench.damping, dt=programme.bench.dt,
                output_interval=programme.bench.output_interval, estimator=programme.bench.estimator,
                thermal={k: getattr(thermal, k) for k in ("plate_mass", "flywheel_mass", "specific_heat",
                                                         "plate_share", "plate_time_constant",
                                                         "flywheel_time_constant", "ambient")},
                facing=dict(cooled_below=fmap.cooled_below, stress_margin=fmap.stress_margin,
                            range_margin=fmap.range_margin,
                            conditions=list(fmap.names), temperatures=list(fmap.temperatures),
                            after_cooling=[[x, name] for x, name, _ in fmap.after_cooling]),
                scatter=dict(distribution="normal", mu0_std=programme.scatter.mu0,
                             gradient_std_s_m=programme.scatter.gradient),
                clamped_engagements=int(laws.clamped.sum()),
                seconds_plan=t_plan - t0, seconds_bench=t_done - t_run, seconds_total=time.perf_counter() - t0)


def _result(material, programme, sched, laws: _Laws, merged, meta, keep):
    """R, the verdicts and the per-stage statistics (:meth:`ProgrammeResult.build`, step 4)."""
    from judderlab.programme.result import ProgrammeResult

    return ProgrammeResult.build(material=material, programme=programme, schedule=sched, labels=laws.labels,
                                 label_table=laws.label_table, clamped=laws.clamped, mu0=laws.mu0,
                                 gradient=laws.gradient, laws=laws.laws, v_op=laws.v_op, bench=merged,
                                 metadata=meta, keep=keep)


def _fused_linear() -> bool:
    """The linear laws run on the fused kernel's columns path (run_bench_linear_columns)."""
    from judderlab.bench import run
    from judderlab.bench.fast import linear_code

    return bool(run._FUSED) and linear_code() is not None


def _quiet_laws(fmap, sched):
    from judderlab.friction.thermal_map import ExtrapolationWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)  # warned once above, per run
        return fmap.laws_at(sched.plate, sched.applies)


def _check_positive(mu0, grad, laws, v_op, material):
    """mu > 0 over 0 .. 2 v_op (as run_bench requires), before anything is simulated."""
    if laws is None:  # element-wise, block by block (the temporaries a block's)
        bad = np.concatenate([a + np.flatnonzero(~(np.minimum(m, m + g * 2.0 * v) > 0)) for a, m, g, v in
                              ((a, mu0[a:a + _BLOCK], grad[a:a + _BLOCK], v_op[a:a + _BLOCK])
                               for a in range(0, mu0.size, _BLOCK))] or [np.zeros(0, dtype=np.intp)])
    else:
        from judderlab.friction.dynamic import is_dynamic

        # a dynamic law's steady state mu_ss(v) = g(v) sgn v is 0 at v = 0: its limit v -> 0+ counts
        bad = [k for k, law in enumerate(laws)
               if not all(math.isfinite(m) and m > 0 for m in np.atleast_1d(law.mu(np.array(
                   [1e-9 if is_dynamic(law) else 0.0, v_op[k], 2 * v_op[k]]))))]
    if len(bad):
        k = int(bad[0])
        raise ModelError(f"{len(bad)} engagement(s) get a friction coefficient <= 0 over the bench's sliding "
                         f"speeds (first: engagement {k}); reduce the scatter", field=f"{material.name}.scatter")
