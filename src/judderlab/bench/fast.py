"""The bench's fast path: engagements on the fused kernel, recording only what R needs.

:func:`run_bench` simulates each friction-law family of a call with
:func:`simulate_engagements` when :func:`covers` says the fused kernel
(:mod:`judderlab.bench._fused_kernel`) runs the law kind (any registered static law),
else on the engine's generic batched kernel (:func:`judderlab.drivetrain.simulate_batch`),
which stays the readable reference. Both integrate the same equations with the same scheme and step; the fused
kernel keeps only the bar angle on the output grid inside the coupled and free windows,
the first stick before the opening and the run status, instead of full time traces.

:func:`simulate_evaluate` is the programme's path (:func:`judderlab.bench.run.run_bench_linear_columns`):
the kernel and the damping estimates of its windows task by task, each thread running a
task's kernel and then its estimates on one core, so that the cores stay busy through
both (the same numbers as :func:`simulate_arrays` and the estimates of its whole result).

:func:`simulate_growth_arrays` is the judder maps' fast path
(:func:`judderlab.analysis.timedomain.simulate_growth` on the bench's network): the
kernel's growth mode, which keeps per member only the sums of the growth rate's
Eq. (1) and locates breakaways inside the step as the engine does.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from judderlab.drivetrain.layout import fixed_step, output_count
from judderlab.friction.registry import spec_of

__all__ = ["covers", "simulate_engagements", "simulate_evaluate", "simulate_growth_arrays", "EngagementWindows",
           "GrowthSums"]

_STATUS = {0: "ok", 1: "diverged"}
SPEED_LIMIT = 1e5  # [rad/s], the engine's default divergence bound (simulate_batch)
# one parallel (prange) kernel launch at a time: numba's fallback threading layer
# (workqueue) aborts on concurrent launches from several Python threads (e.g. a threaded
# Dask worker); every launch already uses all cores, so serialising costs nothing
PARALLEL_LOCK = threading.Lock()


_FUSED_MODULE: list = [None, None]  # (law dispatch, the fused kernel's module generated for it)


def _fused_module():
    """:func:`judderlab.bench._fused_kernel.for_registered_laws`, kept per law dispatch (one
    look-up per task) and without importing the template module itself (its generated
    copy is the module that runs)."""
    from judderlab.friction.registry import kernel_module, law_dispatch

    key = law_dispatch()
    if _FUSED_MODULE[0] is not key:
        _FUSED_MODULE[:] = [key, kernel_module("judderlab.bench._fused_kernel")]
    return _FUSED_MODULE[1]


def covers(laws) -> bool:
    """True if the fused kernel handles every law of one family: one registered static law
    (the registry gives the kernel its evaluation; dynamic laws run on the engine)."""
    kinds = {type(law) for law in laws}  # exact types: a subclass may change mu(v)
    if len(kinds) != 1:
        return False
    spec = spec_of(next(iter(laws)), exact=True)
    return spec is not None and not spec.dynamic


@dataclass
class EngagementWindows:
    """What the fused kernel kept of a batch of engagements.

    t : (n_out,) the output grid [s]; t_coupled, angle_coupled (B, n_c) and t_free,
    angle_free (B, n_f): the bar angle [rad] on that grid inside the coupled and free
    windows; stick : (B,) first stick of the clutch (not undone at once) [s], NaN if none;
    status : list of str ("ok", "diverged"); n_valid : (B,) valid output samples;
    mu_min : (B,) the lowest friction coefficient the law gave while sliding [-] (< 0: it
    was clamped at zero there); warnings : per member, a list of str (the clamping).
    """

    t: np.ndarray
    t_coupled: np.ndarray
    angle_coupled: np.ndarray
    t_free: np.ndarray
    angle_free: np.ndarray
    stick: np.ndarray
    status: list
    n_valid: np.ndarray
    dt: float
    mu_min: np.ndarray | None = None
    warnings: list | None = None


def _window_indices(t, window):
    sel = np.flatnonzero((t >= window[0]) & (t <= window[1]))
    return (int(sel[0]), int(sel[-1])) if sel.size else (1, 0)


def simulate_engagements(laws, speeds, damps, parameters, protocol, *, dt, output_interval, threads=None,
                         progress=None, chunk=256):
    """Bench engagements of one law family on the fused kernel.

    Parameters
    ----------
    laws : sequence of FrictionLaw
        one kind (see :func:`covers`); polynomials and tables padded to a common size.
    speeds, damps : array_like (B,)
        motor speed [rad/s] and machine damping [N*m*s/rad] per engagement.
    parameters : BenchParameters
    protocol : EngagementProtocol
    dt, output_interval : float
        RK4 step and output grid [s] (dt is rounded down to output_interval / n_sub, as
        the engine does).
    threads : int, optional
        numba threads (default: all).
    progress : callable(done, total), optional
    chunk : int
        members integrated in lockstep per task.

    Returns
    -------
    EngagementWindows
    """
    spec = spec_of(laws[0])
    if spec.name == "linear":
        lp = np.array([[law.mu0 for law in laws], [law.gradient for law in laws]], dtype=float)
    else:
        pars = [spec.kernel_params(law) for law in laws]
        sized = any(p.sequence for p in spec.params)  # kernel parameters lead with the size
        if sized and any(len(p) != len(pars[0]) or p[0] != pars[0][0] for p in pars):
            raise ValueError(f"{spec.name} laws of one batch must have a common size (pad them)")
        lp = np.ascontiguousarray(np.array(pars, dtype=float).T)
    n_lp = int(lp[0, 0]) if any(p.sequence for p in spec.params) else 0
    raw = simulate_arrays(spec.code, n_lp, lp, speeds, damps, parameters, protocol, dt=dt,
                          output_interval=output_interval, threads=threads, progress=progress, chunk=chunk)
    mu_min = raw.mu_min
    return EngagementWindows(t=raw.t, t_coupled=raw.t_coupled, angle_coupled=raw.angle_coupled,
                             t_free=raw.t_free, angle_free=raw.angle_free, stick=raw.stick,
                             status=[_STATUS[int(s)] for s in raw.status], n_valid=raw.n_valid, dt=raw.dt,
                             mu_min=mu_min,
                             warnings=[[] if m >= 0 else [f"clutch: its friction law gave mu down to {m:.3g} at the "
                                                          "sliding speeds reached; mu was clamped at 0 there"]
                                       for m in mu_min.tolist()])


def linear_code() -> int:
    """The registry's kernel code of the linear law (for :func:`simulate_arrays`), or None
    if the fused kernel does not run it."""
    from judderlab.friction.laws import LinearFriction

    spec = spec_of(LinearFriction(0.4, 0.0), exact=True)
    return None if spec is None or spec.dynamic else int(spec.code)


def simulate_arrays(code, n_lp, lp, speeds, damps, parameters, protocol, *, dt, output_interval, threads=None,
                    progress=None, chunk=256) -> EngagementWindows:
    """:func:`simulate_engagements` on the kernel's own inputs: the law's registry ``code``,
    ``n_lp`` (the size of a sized law, else 0) and its kernel parameters ``lp`` (P, B) (the
    linear law: rows mu0, gradient). Returns EngagementWindows whose ``status`` is the
    kernel's code per member (int array: 0 ok, 1 diverged) and ``warnings`` None: what the
    programme's columnar path needs, with no Python object per member."""
    _jl_bench_fused = _fused_module()._jl_bench_fused  # noqa: N806

    g = _Grid(parameters, protocol, dt, output_interval)
    B = int(np.shape(lp)[1])
    Wm = np.ascontiguousarray(speeds, dtype=float)
    C = np.ascontiguousarray(damps, dtype=float)
    lp = np.ascontiguousarray(lp, dtype=float)
    out = g.outputs(B)
    with PARALLEL_LOCK:
        _run(_jl_bench_fused, threads, progress, B, chunk, g.n_steps, g.dt, g.n_sub, code, n_lp, g.J, g.K, g.irm,
             g.rm, Wm, C, lp, g.f_t, g.f_y, g.c_lo, g.c_hi, g.f_lo, g.f_hi, *out)
    return g.windows_of(*out)


class _Grid:
    """What one call of the fused kernel shares: the step, the output grid, the windows'
    sample indices, the normal-force table and the bench's constants."""

    def __init__(self, parameters, protocol, dt, output_interval):
        windows = protocol.windows()
        self.open_start = windows.open_start
        self.dt, self.n_sub = fixed_step(output_interval, dt)
        n_out = output_count(windows.end, output_interval)
        self.n_steps = (n_out - 1) * self.n_sub
        self.t = t = np.arange(n_out) * output_interval
        self.c_lo, self.c_hi = _window_indices(t, windows.coupled)
        self.f_lo, self.f_hi = _window_indices(t, windows.free)
        force = protocol.normal_force(parameters.normal_force)
        self.f_t = np.array(force.times, dtype=float)
        self.f_y = np.array(force.values, dtype=float)
        self.J, self.K = float(parameters.inertia), float(parameters.stiffness)
        self.irm, self.rm = float(parameters.surfaces * parameters.mean_radius), float(parameters.mean_radius)

    def outputs(self, B):
        """The kernel's output arrays for B members: out_c, out_f, stick, status, t_fail, mu_min."""
        return (np.zeros((B, max(self.c_hi - self.c_lo + 1, 0))), np.zeros((B, max(self.f_hi - self.f_lo + 1, 0))),
                np.zeros(B), np.zeros(B, dtype=np.int64), np.zeros(B), np.zeros(B))

    def windows_of(self, out_c, out_f, stick, status, t_fail, mu_min) -> EngagementWindows:
        t = self.t
        n_valid = np.full(stick.size, t.size)
        for b in np.flatnonzero(status != 0):
            n_valid[b] = int(np.searchsorted(t, t_fail[b] - 1e-12 * max(1.0, t_fail[b]), side="left"))
        stick = np.where(stick <= self.open_start, stick, np.nan)  # only sticks before the opening count
        return EngagementWindows(t=t, t_coupled=t[self.c_lo:self.c_hi + 1], angle_coupled=out_c,
                                 t_free=t[self.f_lo:self.f_hi + 1], angle_free=out_f, stick=stick, status=status,
                                 n_valid=n_valid, dt=self.dt, mu_min=mu_min)


def simulate_evaluate(code, n_lp, lp, speeds, damps, parameters, protocol, evaluate, *, dt, output_interval,
                      threads=None, chunk=256, task=None, pool=None) -> dict:
    """:func:`simulate_arrays` and ``evaluate`` of its result, in tasks spread over threads.

    The batch is cut into tasks of whole lockstep chunks of ``chunk`` members; each thread
    takes the next task, runs the fused kernel on it on its own core
    (:func:`_jlb_bench_serial`, the GIL released: the same lockstep chunks as
    :func:`simulate_arrays`, so the same arithmetic per member) and then
    ``evaluate(windows)`` (the task's :class:`EngagementWindows`; it should run its
    compiled parts on one thread), so that the kernel of one task and the evaluation of
    another keep every core busy. ``evaluate`` returns a dict of arrays (one value per
    member); the result is those arrays over the whole batch, in member order.

    threads : int, optional
        worker threads (default: all cores; 1: every task on the calling thread).
    task : int, optional
        members per task (rounded down to whole chunks, at least one); default two chunks,
        the last two tasks per thread one chunk (the threads finish closer together).
    pool : concurrent.futures.Executor, optional
        run the tasks there (with more than one thread) instead of on threads made for
        this call: an executor shared by consecutive calls (made by the caller, of
        ``threads`` threads) queues one call's tasks behind another's, so that no thread
        idles while the last tasks of a call finish. The tasks and their numbers are the
        same.
    """
    from concurrent.futures import ThreadPoolExecutor

    from judderlab.drivetrain.simulate import _cores

    kernel = _fused_module()._jlb_bench_serial
    g = _Grid(parameters, protocol, dt, output_interval)
    B = int(np.shape(lp)[1])
    Wm = np.ascontiguousarray(speeds, dtype=float)
    C = np.ascontiguousarray(damps, dtype=float)
    lp = np.ascontiguousarray(lp, dtype=float)
    chunk = int(chunk)
    n_threads = max(1, min(int(threads) if threads else _cores(), -(-B // chunk)))
    bounds = _task_bounds(B, chunk, task, n_threads) or [(0, 0)]  # an empty batch: one empty task

    def run(se):
        s, e = se
        part = g.outputs(e - s)  # the task's windows, dropped once evaluated (not the batch's at once)
        kernel(g.n_steps, g.dt, g.n_sub, int(code), int(n_lp), g.J, g.K, g.irm, g.rm, 1.0, Wm[s:e], C[s:e],
               np.ascontiguousarray(lp[:, s:e]), g.f_t, g.f_y, g.c_lo, g.c_hi, g.f_lo, g.f_hi, SPEED_LIMIT, *part,
               chunk)
        return evaluate(g.windows_of(*part))

    if n_threads == 1:
        results = [run(se) for se in bounds]
    elif pool is not None:
        futures = [pool.submit(run, se) for se in bounds]
        try:
            results = [f.result() for f in futures]
        finally:  # after an error, the call's tasks not started yet are dropped
            for f in futures:
                f.cancel()
    else:
        with ThreadPoolExecutor(n_threads, thread_name_prefix="judderlab-bench") as own:
            results = list(own.map(run, bounds))
    return {k: np.concatenate([r[k] for r in results]) for k in results[0]}


def _task_bounds(B, chunk, task, n_threads):
    """(start, end) of the tasks of :func:`simulate_evaluate`: whole chunks of ``chunk``
    members from the batch's start (the last one may be short)."""
    n_chunks = -(-B // chunk)
    if task is not None:
        per = [max(1, int(task) // chunk)] * n_chunks
    else:  # two chunks per task, the last 2 n_threads tasks one chunk
        small = min(n_chunks, 2 * n_threads)
        per = [2] * ((n_chunks - small) // 2) + [1] * (small + (n_chunks - small) % 2)
    bounds = []
    c = 0
    for k in per:
        if c >= n_chunks:
            break
        bounds.append((c * chunk, min((c + k) * chunk, B)))
        c += k
    return bounds


def _run(kernel, threads, progress, B, chunk, n_steps, dt, n_sub, code, n_lp, J, K, irm, rm, Wm, C, lp, f_t, f_y,
         c_lo, c_hi, f_lo, f_hi, out_c, out_f, stick, status, t_fail, mu_min):
    """The kernel over all members (in slices of 8,192 when progress is reported)."""
    import numba

    before = numba.get_num_threads()
    if threads:
        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    try:
        step = B if progress is None else max(chunk, 8192)
        for s in range(0, B, step):
            e = min(s + step, B)
            kernel(n_steps, dt, n_sub, code, n_lp, J, K, irm, rm, 1.0, Wm[s:e], C[s:e],
                   np.ascontiguousarray(lp[:, s:e]), f_t, f_y, c_lo, c_hi, f_lo, f_hi, SPEED_LIMIT,
                   out_c[s:e], out_f[s:e], stick[s:e], status[s:e], t_fail[s:e], mu_min[s:e], int(chunk))
            if progress:
                progress(e, B)
    finally:
        numba.set_num_threads(before)


@dataclass
class GrowthSums:
    """What the fused kernel's growth mode keeps of a batch (no time series).

    growth (B,) d ln A / dt [1/s] and amplitude (B,) sqrt(2) RMS of the last whole
    period [rad] of the bar angle, Eq. (1) of :mod:`judderlab.analysis.timedomain` (+inf
    with fewer than two whole valid periods); stuck (B,) bool: the clutch stuck at an
    output sample from the window's start on; status (B,) int (0 ok, 1 diverged);
    n_valid (B,) valid output samples; dt the step [s].
    """

    growth: np.ndarray
    amplitude: np.ndarray
    stuck: np.ndarray
    status: np.ndarray
    n_valid: np.ndarray
    dt: float


def simulate_growth_arrays(code, n_lp, lp, speeds, damps, *, inertia, stiffness, irm, mean_radius, peak, force_times,
                           force_values, force_scale, t_end, dt, output_interval, window, period_samples,
                           speed_limit=SPEED_LIMIT, threads=None, progress=None, chunk=256) -> GrowthSums:
    """The bench's growth over a window on the fused kernel (the map's fast path).

    Parameters
    ----------
    code, n_lp, lp :
        as for :func:`simulate_arrays` (lp (P, B)).
    speeds, damps : array_like (B,)
        motor speed [rad/s] and damping of the disc to ground [N*m*s/rad] per member.
    inertia, stiffness, irm, mean_radius, peak : float or array_like (B,)
        J [kg*m^2], K [N*m/rad], i r_m [m], r_m [m], the static peak factor [-].
    force_times, force_values : sequence
        the normal-force table [s], [-] ...
    force_scale : float or array_like (B,)
        ... times this [N].
    t_end, dt, output_interval : float
        end, RK4 step (rounded down to output_interval / n_sub), output grid [s].
    window : (float, float)
        the analysed window [s] (the output samples inside it, as ``envelope_growth``).
    period_samples : array_like of int (B,)
        output samples per period.
    speed_limit : float
        divergence bound [rad/s].

    Breakaways are located inside the step (as the engine's kernel locates them), so a
    member that sticks and slips again follows the engine's path. Members of equal
    J, K, i r_m, r_m, peak and force factor share lockstep chunks (the kernel takes those
    per chunk); the whole batch is one kernel launch (one per 8,192 members with progress).
    """
    kernel = _fused_module()._jlb_growth_fused

    import numba

    B = int(np.shape(lp)[1])
    dt, n_sub = fixed_step(output_interval, dt)
    n_out = output_count(t_end, output_interval)
    n_steps = (n_out - 1) * n_sub
    t = np.arange(n_out) * output_interval
    i0 = int(np.searchsorted(t, window[0] - 1e-12))
    i1 = int(np.searchsorted(t, window[1] + 1e-12))
    out_dt = float(t[1] - t[0]) if n_out > 1 else float(output_interval)
    scal = np.stack([np.broadcast_to(np.asarray(v, dtype=float), (B,))
                     for v in (inertia, stiffness, irm, mean_radius, peak, force_scale)], axis=1)
    if np.all(scal == scal[:1]):  # one set (a map over per-member axes): the members in order
        order, group = np.arange(B), np.zeros(B, dtype=np.int64)
    else:
        _, group = np.unique(scal, axis=0, return_inverse=True)
        group = np.asarray(group).reshape(-1)
        order = np.argsort(group, kind="stable")
        group = group[order]
    Wm = np.ascontiguousarray(np.asarray(speeds, dtype=float)[order])
    C = np.ascontiguousarray(np.asarray(damps, dtype=float)[order])
    lp = np.ascontiguousarray(np.asarray(lp, dtype=float)[:, order])
    P = np.ascontiguousarray(np.asarray(period_samples, dtype=np.int64)[order])
    scal = scal[order]
    f_t = np.ascontiguousarray(force_times, dtype=float)
    f_y = np.ascontiguousarray(force_values, dtype=float)
    growth, amplitude = np.zeros(B), np.zeros(B)
    stuck = np.zeros(B, dtype=np.int64)
    status = np.zeros(B, dtype=np.int64)
    t_fail = np.zeros(B)
    before = numba.get_num_threads()
    with PARALLEL_LOCK:
        if threads:
            numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
        # chunks handed to the threads one at a time (not in equal blocks): stick-slip
        # members cost more and lie together on a map (e.g. its steepest-falling rows)
        chunksize = numba.set_parallel_chunksize(1)
        try:
            n_threads = numba.get_num_threads()
            step = B if progress is None else max(chunk, 8192)
            for s in range(0, B, step):
                e = min(s + step, B)
                # chunks of one parameter set, no larger than a share of the slice so that
                # every core gets work
                size = int(max(16, min(chunk, -(-(e - s) // n_threads))))
                cuts = np.flatnonzero(np.diff(group[s:e])) + 1
                bounds = np.concatenate([[0], cuts, [e - s]])
                starts = [np.arange(a, b, size) for a, b in zip(bounds[:-1], bounds[1:])]
                c_s = np.concatenate(starts).astype(np.int64)
                c_e = np.concatenate([np.minimum(st + size, b) for st, b in zip(starts, bounds[1:])]).astype(np.int64)
                par = [np.ascontiguousarray(scal[s + c_s, j]) for j in range(6)]
                kernel(n_steps, dt, n_sub, int(code), int(n_lp), *par, c_s, c_e, Wm[s:e], C[s:e],
                       np.ascontiguousarray(lp[:, s:e]), f_t, f_y, float(speed_limit), i0, i1, out_dt, P[s:e],
                       growth[s:e], amplitude[s:e], stuck[s:e], status[s:e], t_fail[s:e])
                if progress:
                    progress(e, B)
        finally:
            numba.set_parallel_chunksize(chunksize)
            numba.set_num_threads(before)
    inverse = np.empty(B, dtype=np.int64)
    inverse[order] = np.arange(B)
    growth, amplitude, stuck, status, t_fail = (a[inverse] for a in (growth, amplitude, stuck, status, t_fail))
    n_valid = np.full(B, n_out)
    for b in np.flatnonzero(status != 0):
        n_valid[b] = int(np.searchsorted(t, t_fail[b] - 1e-12 * max(1.0, t_fail[b]), side="left"))
    return GrowthSums(growth=growth, amplitude=amplitude, stuck=stuck.astype(bool), status=status, n_valid=n_valid,
                      dt=dt)
