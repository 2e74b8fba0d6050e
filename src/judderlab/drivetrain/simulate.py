"""Public entry points: :func:`simulate` (one scenario) and :func:`simulate_batch`."""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, Literal, Sequence

import numpy as np

from judderlab.drivetrain.layout import EVENT_KINDS, RawLayout
from judderlab.drivetrain.network import Compiled, Network, compile_network, with_parameters
from judderlab.drivetrain.result import BatchResult, Event, SimulationResult, build_result
from judderlab.errors import ModelError

__all__ = ["simulate", "simulate_batch", "stable_step"]

_KERNEL_STATUS = {0: "ok", 1: "diverged", 2: "tie-up"}


def _version():
    from judderlab import __version__

    return __version__


def _check_times(t_end, output_interval):
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise ModelError(f"expected an end time > 0 s, got {t_end!r}", field="t_end")
    if not (isinstance(output_interval, (int, float)) and math.isfinite(output_interval) and output_interval > 0):
        raise ModelError(f"expected an output interval > 0 s, got {output_interval!r}", field="output_interval")
    if output_interval > t_end:
        raise ModelError(f"output interval {output_interval!r} s is longer than the end time {t_end!r} s",
                         field="output_interval")


def stable_step(compiled: Compiled) -> float:
    """A step [s] well inside classical RK4's stability region for the network.

    Uses the fastest undamped mode of the springs with every clutch free
    (sqrt of the largest eigenvalue of M^-1 K) and the fastest damper rate (sum c / M
    per cluster); returns 1 / max(rate). RK4's limits are 2.83/omega on the imaginary
    axis and 2.79/rate on the real axis, so this keeps a margin of about 2.8.
    """
    f, i = compiled.floats, compiled.ints
    M = f["M"]
    n = M.size
    if n == 0:
        return math.inf
    K = np.zeros((n, n))
    C = np.zeros(n)
    for e in range(i["sp_a_dof"].size):
        idx = [(i["sp_a_dof"][e], -f["sp_ra"][e]), (i["sp_b_dof"][e], f["sp_rb"][e])]
        for da, ra in idx:
            if da < 0:
                continue
            C[da] += f["sp_c"][e] * ra * ra
            for db, rb in idx:
                if db >= 0:
                    K[da, db] += f["sp_k"][e] * ra * rb
    Minv = 1.0 / np.sqrt(M)
    eig = np.linalg.eigvalsh(Minv[:, None] * K * Minv[None, :]) if n else np.zeros(0)
    omega = math.sqrt(max(float(eig.max(initial=0.0)), 0.0))
    rate = float((C / M).max(initial=0.0))
    fastest = max(omega, rate)
    return math.inf if fastest == 0 else 1.0 / fastest


def simulate(
    network: Network,
    *,
    t_end: float,
    output_interval: float = 1e-3,
    solver: Literal["reference", "batch"] = "reference",
    dt: float | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-10,
    max_events: int = 100_000,
    speed_limit: float = 1e5,
) -> SimulationResult:
    """Simulate one network from its initial conditions to ``t_end`` [s].

    Parameters
    ----------
    network : Network
    t_end : float
        end time. [s]
    output_interval : float
        spacing of the output time series. [s]
    solver : "reference" or "batch"
        "reference": adaptive DOP853 with every mode switch located (rtol, atol);
        "batch": the fixed-step kernel with a batch of one (dt).
    dt : float, optional
        fixed step of the batch kernel [s]; default min(1 ms, output interval, stable step),
        rounded down to divide the output interval.
    speed_limit : float
        any speed beyond this ends the run with status "diverged". [rad/s]
    """
    _check_times(t_end, output_interval)
    if solver == "batch":
        return simulate_batch([network], t_end=t_end, output_interval=output_interval, dt=dt,
                              speed_limit=speed_limit)[0]
    if solver != "reference":
        raise ModelError(f"unknown solver {solver!r}; expected 'reference' or 'batch'", field="solver")
    from judderlab.drivetrain.reference import integrate_reference

    compiled = compile_network(network)
    t, raw, events, status, message = integrate_reference(
        network, compiled, t_end, output_interval, rtol=rtol, atol=atol, max_events=max_events,
        speed_limit=speed_limit)
    meta = dict(judderlab=_version(), solver="reference", method="DOP853", rtol=rtol, atol=atol,
                t_end=t_end, output_interval=output_interval)
    return build_result(compiled, t, raw, [Event(*e) for e in events], status, message, meta)


def _stack(compiled: list[Compiled]):
    first = compiled[0]
    key = first.topology_key()
    for i, c in enumerate(compiled[1:], start=1):
        if c.topology_key() != key:
            raise ModelError(f"batch member {i} has a different topology (components, connections, "
                             "friction-law kinds or signal shapes) from member 0; a batch shares one topology")
    floats = {k: np.ascontiguousarray(np.stack([c.floats[k] for c in compiled], axis=-1))
              for k in first.floats}
    return first.ints, floats


def _choose_dt(compiled, output_interval, dt):
    if dt is None:
        dt = min(1e-3, output_interval, min(stable_step(c) for c in compiled))
    if not (math.isfinite(dt) and dt > 0):
        raise ModelError(f"expected a step > 0 s, got {dt!r}", field="dt")
    n_sub = max(1, math.ceil(output_interval / dt - 1e-9))
    return output_interval / n_sub, n_sub


def simulate_batch(
    networks: Network | Sequence[Network],
    parameters: dict | None = None,
    *,
    t_end: float,
    output_interval: float = 1e-3,
    dt: float | None = None,
    max_events: int = 1024,
    speed_limit: float = 1e5,
    chunk_size: int = 4096,
    threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> BatchResult:
    """Simulate a batch of parameter sets of one topology with the fixed-step kernel.

    Parameters
    ----------
    networks : Network or sequence of Network
        the batch members, or one network varied by ``parameters``.
    parameters : dict of str -> array_like (B,), optional
        dotted parameter paths (see :func:`~judderlab.drivetrain.network.with_parameters`)
        with one value per batch member.
    t_end, output_interval, dt, speed_limit :
        as in :func:`simulate`. [s], [s], [s], [rad/s]
    max_events : int
        events stored per member (more are counted and reported as a warning).
    chunk_size, threads :
        members per kernel call and worker threads (default: all cores); the kernel
        releases the GIL.
    progress : callable(done, total), optional
        called after each chunk.
    """
    _check_times(t_end, output_interval)
    if isinstance(networks, Network):
        if parameters:
            values = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in parameters.items()}
            sizes = {v.size for v in values.values()}
            if len(sizes) != 1:
                raise ModelError(f"parameter arrays must have one length, got {sorted(sizes)}", field="parameters")
            B = sizes.pop()
            members = [with_parameters(networks, {k: float(v[i]) for k, v in values.items()}) for i in range(B)]
        else:
            members = [networks]
    else:
        members = list(networks)
        if parameters:
            raise ModelError("give either a list of networks or one network with parameters", field="parameters")
    if not members:
        raise ModelError("empty batch")
    compiled = [compile_network(m) for m in members]
    ints, floats = _stack(compiled)
    dt, n_sub = _choose_dt(compiled, output_interval, dt)
    n_out = int(math.floor(t_end / output_interval + 1e-9)) + 1
    n_steps = (n_out - 1) * n_sub
    layout = RawLayout.of(compiled[0])
    B = len(members)
    out = np.zeros((n_out, layout.size, B))
    ncl = layout.ncl
    ev_time = np.zeros((B, max_events))
    ev_comp = np.zeros((B, max_events), dtype=np.int64)
    ev_kind = np.zeros((B, max_events), dtype=np.int64)
    ev_mode = np.zeros((B, max_events), dtype=np.int64)
    ev_count = np.zeros(B, dtype=np.int64)
    status = np.zeros(B, dtype=np.int64)
    t_fail = np.full(B, np.inf)

    from judderlab.drivetrain._kernel import _jl_run

    chunks = [(s, min(s + chunk_size, B)) for s in range(0, B, chunk_size)]
    done = [0]

    def run(bounds):
        s, e = bounds
        f = {k: np.ascontiguousarray(v[..., s:e]) for k, v in floats.items()}
        q, w, qk = f["q0"].copy(), f["w0"].copy(), f["kin_phi0"].copy()
        E = np.zeros((ncl + 2, e - s))
        modes = np.full((ncl, e - s), 2, dtype=np.int64)
        o = np.zeros((n_out, layout.size, e - s))
        et, ec, ek, em = (np.ascontiguousarray(a[s:e]) for a in (ev_time, ev_comp, ev_kind, ev_mode))
        cnt, st, tf = ev_count[s:e].copy(), status[s:e].copy(), t_fail[s:e].copy()
        _jl_run(n_steps, dt, n_sub, q, w, qk, E, modes, f["M"], f["Mk"], ints["kin_sig"], f["kin_scale"],
                ints["sp_a_dof"], ints["sp_a_kin"], ints["sp_b_dof"], ints["sp_b_kin"],
                f["sp_ra"], f["sp_rb"], f["sp_k"], f["sp_c"], f["sp_phi0"],
                ints["tq_dof"], ints["tq_kin"], f["tq_r"], ints["tq_sig"],
                ints["cl_a_dof"], ints["cl_a_kin"], ints["cl_b_dof"], ints["cl_b_kin"],
                f["cl_ra"], f["cl_rb"], f["cl_irm"], f["cl_rm"], f["cl_peak"], ints["cl_sig"], ints["cl_law"],
                f["cl_law_par"], ints["sig_ops"], ints["sig_bounds"], f["sig_par"], int(ints["sig_depth"][0]),
                o, et, ec, ek, em, cnt, st, tf, float(speed_limit))
        out[..., s:e] = o
        ev_time[s:e], ev_comp[s:e], ev_kind[s:e], ev_mode[s:e] = et, ec, ek, em
        ev_count[s:e], status[s:e], t_fail[s:e] = cnt, st, tf
        done[0] += e - s
        return e - s

    n_threads = threads or min(len(chunks), _cores())
    if n_threads > 1 and len(chunks) > 1:
        with ThreadPoolExecutor(n_threads) as pool:
            for _ in pool.map(run, chunks):
                if progress:
                    progress(done[0], B)
    else:
        for ch in chunks:
            run(ch)
            if progress:
                progress(done[0], B)

    t = np.arange(n_out) * output_interval
    raw = np.ascontiguousarray(np.moveaxis(out, -1, 0))
    names = compiled[0].clutch_names
    events, statuses, messages, warnings, n_valid = [], [], [], [], np.full(B, n_out)
    for b in range(B):
        n_ev = int(ev_count[b])
        kept = min(n_ev, max_events)
        events.append([Event(float(ev_time[b, k]), names[ev_comp[b, k]], EVENT_KINDS[int(ev_kind[b, k])],
                             int(ev_mode[b, k])) for k in range(kept)])
        warn = [f"event log full: {n_ev - kept} of {n_ev} events not stored (raise max_events)"] if n_ev > kept else []
        warnings.append(warn)
        st = _KERNEL_STATUS[int(status[b])]
        statuses.append(st)
        if st == "ok":
            messages.append("")
        else:
            n_valid[b] = int(np.searchsorted(t, t_fail[b] - 1e-12 * max(1.0, t_fail[b]), side="left"))
            messages.append(
                f"speeds exceeded {speed_limit:g} rad/s or became non-finite at t = {t_fail[b]:.6g} s"
                if st == "diverged" else f"stuck clutches over-constrain the network (tie-up) at t = {t_fail[b]:.6g} s")
    meta = dict(judderlab=_version(), solver="batch", method="RK4 fixed step", dt=dt, t_end=t_end,
                output_interval=output_interval, batch=B)
    return BatchResult(t=t, raw=raw, compiled=compiled, events=events, status=statuses, messages=messages,
                       n_valid=n_valid, metadata=meta, warnings=warnings)


def _cores():
    import os

    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover
        return max(1, os.cpu_count() or 1)
