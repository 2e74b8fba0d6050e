"""Public entry points: :func:`simulate` (one scenario) and :func:`simulate_batch`."""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Callable, Literal, Sequence

import numpy as np

from judderlab.drivetrain.layout import RawLayout, fixed_step, output_count
from judderlab.drivetrain.network import (
    Compiled,
    Network,
    compile_network,
    compile_variants,
    get_parameter,
    with_parameters,
)
from judderlab.drivetrain.result import BatchResult, Event, EventLog, SimulationResult, _column_spec, build_result
from judderlab.errors import ModelError
from judderlab.validate import check_number

__all__ = ["simulate", "simulate_batch", "stable_step"]

_KERNEL_STATUS = {0: "ok", 1: "diverged", 2: "tie-up"}


def _version():
    from judderlab import __version__

    return __version__


def _check_times(t_end, output_interval):
    check_number(t_end, "t_end", positive=True, what="an end time", unit="s")
    check_number(output_interval, "output_interval", positive=True, what="an output interval", unit="s")
    if output_interval > t_end:
        raise ModelError(f"output interval {output_interval!r} s is longer than the end time {t_end!r} s",
                         field="output_interval")


def stable_step(compiled: Compiled, floats: dict | None = None, extra=()) -> float:
    """A step [s] well inside classical RK4's stability region for the network.

    Uses the fastest undamped mode of the springs with every clutch free
    (sqrt of the largest eigenvalue of M^-1 K) and the fastest damper rate (sum c / M
    per cluster); returns 1 / max(rate). RK4's limits are 2.83/omega on the imaginary
    axis and 2.79/rate on the real axis, so this keeps a margin of about 2.8.
    ``floats`` may carry a batch axis (last); the smallest step over the batch is returned.
    ``extra``: more springs as (a_dof, b_dof, ra, rb, k, c) (dof -1: not a free cluster),
    e.g. the bristles of dynamic-law clutches.
    """
    ints = compiled.ints
    f = compiled.floats if floats is None else floats
    M = np.asarray(f["M"], dtype=float)
    M = M[:, None] if M.ndim == 1 else M
    n, B = M.shape
    if n == 0:
        return math.inf
    K = np.zeros((B, n, n))
    C = np.zeros((B, n))

    def per_member(name):
        a = np.asarray(f[name], dtype=float)
        return a[:, None] if a.ndim == 1 else a

    k, c, ra, rb = (per_member(x) for x in ("sp_k", "sp_c", "sp_ra", "sp_rb"))
    springs = [(ints["sp_a_dof"][e], ints["sp_b_dof"][e], ra[e], rb[e], k[e], c[e])
               for e in range(ints["sp_a_dof"].size)]
    for a_dof, b_dof, r_a, r_b, k_e, c_e in [*springs, *extra]:
        ends = [(a_dof, -np.asarray(r_a)), (b_dof, np.asarray(r_b))]
        for da, fa in ends:
            if da < 0:
                continue
            C[:, da] += c_e * fa * fa
            for db, fb in ends:
                if db >= 0:
                    K[:, da, db] += k_e * fa * fb
    s = 1.0 / np.sqrt(M.T)  # (B, n)
    eig = np.linalg.eigvalsh(s[:, :, None] * K * s[:, None, :])
    omega = np.sqrt(np.clip(eig.max(axis=1), 0.0, None))
    rate = (C / M.T).max(axis=1)
    fastest = float(np.max(np.maximum(omega, rate)))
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
    max_work: float | None = None,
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
        "reference": adaptive DOP853 with every mode switch located (rtol, atol); a
        network with a dynamic friction law (LuGre, Dahl) is integrated by the implicit
        Radau method instead (same rtol, atol; its friction states are returned as
        columns ``<clutch>.z`` [m] or ``<clutch>.mu_state`` [-]);
        "batch": the fixed-step kernel with a batch of one (dt); dynamic friction laws
        there take an exponential update of their state per RK4 stage (see docs/engine.md).
    dt : float, optional
        fixed step of the batch kernel [s]; default min(1 ms, output interval, stable step),
        rounded down to divide the output interval.
    speed_limit : float
        any speed beyond this ends the run with status "diverged". [rad/s]
    max_work : float, optional
        limit of the run's estimated work in state-steps (steps x state variables), checked
        before it starts; the limit of its output values is raised in proportion. Default
        and estimate: :func:`judderlab.limits.check_simulation` (2e9 state-steps, 1e8
        output values); a run above it raises :class:`~judderlab.errors.WorkLimitError`.
    """
    _check_times(t_end, output_interval)
    if solver == "batch":
        return simulate_batch([network], t_end=t_end, output_interval=output_interval, dt=dt,
                              max_events=max_events, speed_limit=speed_limit, max_work=max_work)[0]
    if solver != "reference":
        raise ModelError(f"unknown solver {solver!r}; expected 'reference' or 'batch'", field="solver")
    from judderlab.limits import check_simulation

    check_simulation(network, t_end=t_end, output_interval=output_interval, solver="reference", limit=max_work,
                     option="max_work=N", fields="")
    from judderlab.drivetrain.reference import integrate_reference

    compiled = compile_network(network)
    states: dict = {}
    t, raw, events, status, message = integrate_reference(
        network, compiled, t_end, output_interval, rtol=rtol, atol=atol, max_events=max_events,
        speed_limit=speed_limit, states=states)
    meta = dict(judderlab=_version(), solver="reference", method=states.pop("method", "DOP853"), rtol=rtol,
                atol=atol, t_end=t_end, output_interval=output_interval)
    result = build_result(compiled, t, raw, [Event(*e) for e in events], status, message, meta,
                          warnings=states.pop("warnings", []))
    for name, (unit, values) in states.items():  # friction states of dynamic clutches
        result.columns[name], result.units[name] = values, unit
    return result


def _close(a, b):
    return np.allclose(a, b, rtol=1e-11, atol=1e-14 * (1.0 + np.max(np.abs(a), initial=0.0)))


def _affine_floats(base: Network, values: dict, B: int):
    try:
        return _affine_probe(base, values, B)
    except ModelError:  # a probe (one parameter moved alone) is invalid: compile members instead
        return None


def _affine_probe(base: Network, values: dict, B: int):
    """Stacked floats for ``base`` with ``values`` (key -> (B,) array), or None.

    Probes each parameter with compilations at two of its own values and checks
    (i) a third value lies on the same affine map, (ii) the parameters superpose at a
    member where all differ, and (iii) the topology does not change; if any check fails
    the caller compiles every member instead. This makes large batches cheap without
    assuming which compiled entries a parameter touches.
    """
    c0 = compile_network(base)
    f0 = c0.floats
    key0 = c0.topology_key()
    total = {k: np.repeat(v[..., None], B, axis=-1).astype(float) for k, v in f0.items()}
    for name, arr in values.items():
        distinct = np.unique(arr)
        a = float(arr[0])
        ca = compile_network(with_parameters(base, {name: a}))
        if ca.topology_key() != key0:
            return None
        if distinct.size == 1:
            slopes = {k: np.zeros_like(v) for k, v in f0.items()}
        else:
            bval = float(distinct[-1] if distinct[-1] != a else distinct[0])
            cb = compile_network(with_parameters(base, {name: bval}))
            if cb.topology_key() != key0:
                return None
            slopes = {k: (cb.floats[k] - ca.floats[k]) / (bval - a) for k in f0}
            if distinct.size > 2:
                third = float(distinct[distinct.size // 2])
                if third in (a, bval):
                    third = float(distinct[1])
                cc = compile_network(with_parameters(base, {name: third}))
                if cc.topology_key() != key0 or not all(
                        _close(cc.floats[k], ca.floats[k] + slopes[k] * (third - a)) for k in f0):
                    return None
        for k in f0:
            total[k] += (ca.floats[k] - f0[k])[..., None] + slopes[k][..., None] * (arr - a)
    if len(values) > 1 and not _superposes(base, values, total, c0):
        return None
    return c0, {k: np.ascontiguousarray(v) for k, v in total.items()}


#: parameters of a batch whose pairwise superposition is probed (at most this many pairs)
_MAX_PAIR_PROBES = 28


def _superposes(base: Network, values: dict, total: dict, c0) -> bool:
    """Whether the per-parameter affine maps add up (check (ii) of :func:`_affine_probe`).

    The stacked floats are the base's plus each parameter's own change, which is exact
    only if no compiled entry couples two parameters (a clutch's i r_m is the product of
    its surfaces and mean radius: moving both from the base gives (s - s0)(r - r0) more
    than the sum). Checked by compiling whole and comparing: every pair of parameters
    moved together from the base to values of the batch (so a pair that interacts is
    caught even when no member moves just that pair), and the members where most
    parameters differ from the base and from member 0, and the first and last members.
    ``c0``: the base compiled.
    """
    names = list(values)
    n_params = len(names)
    f0, key0 = c0.floats, c0.topology_key()
    base_vals = {n: float(get_parameter(base, n)) for n in names}

    def agrees(point: dict, expected: dict) -> bool:
        c = compile_network(with_parameters(base, point))
        return c.topology_key() == key0 and all(_close(c.floats[k], expected[k]) for k in expected)

    if n_params * (n_params - 1) // 2 <= _MAX_PAIR_PROBES:
        # a value of each parameter away from the base (its member farthest from it)
        far = {}
        for n in names:
            arr = values[n]
            far[n] = float(arr[int(np.argmax(np.abs(arr - base_vals[n])))])
        moved = [n for n in names if far[n] != base_vals[n]]
        alone = {n: compile_network(with_parameters(base, {n: far[n]})).floats for n in moved}
        for i, p in enumerate(moved):
            for q in moved[i + 1:]:
                # the additive prediction for (p far, q far, the others at the base): base + dp + dq
                expected = {k: alone[p][k] + alone[q][k] - f0[k] for k in f0}
                if not agrees({p: far[p], q: far[q]}, expected):
                    return False
    off_base = sum((arr != base_vals[n]).astype(int) for n, arr in values.items())
    off_first = sum((arr != arr[0]).astype(int) for arr in values.values())
    B = off_base.size
    for j in sorted({0, B - 1, int(np.argmax(off_base)), int(np.argmax(off_first))}):
        if not agrees({n: float(arr[j]) for n, arr in values.items()}, {k: v[..., j] for k, v in total.items()}):
            return False
    return True


def _validate_values(base: Network, values: dict):
    """Reject NaN and parameter sets the network would refuse.

    Each parameter is first checked alone at its extremes (enough for bounds such as
    J > 0); if that fails, every member is checked with all its values together, since a
    constraint may couple parameters (a table's speeds must increase).
    """
    for name, arr in values.items():
        if not np.all(np.isfinite(arr)):
            bad = int(np.flatnonzero(~np.isfinite(arr))[0])
            raise ModelError(f"batch member {bad}: expected a finite value, got {arr[bad]!r}", field=name)
    try:
        for name, arr in values.items():
            for idx in (int(np.argmin(arr)), int(np.argmax(arr))):
                with_parameters(base, {name: float(arr[idx])})
        return
    except ModelError:
        pass
    B = next(iter(values.values())).size
    for i in range(B):
        try:
            with_parameters(base, {k: float(v[i]) for k, v in values.items()})
        except ModelError as exc:
            raise ModelError(f"batch member {i}: {exc.message}", field=exc.field) from None


def _batch_members(networks, parameters):
    """(first compiled, stacked floats, B) for the batch description."""
    if isinstance(networks, Network):
        if not parameters:
            c = compile_network(networks)
            return c, {k: v[..., None].copy() for k, v in c.floats.items()}, 1
        values = {k: np.atleast_1d(np.asarray(v, dtype=float)).ravel() for k, v in parameters.items()}
        sizes = {v.size for v in values.values()}
        if len(sizes) != 1:
            raise ModelError(f"parameter arrays must have one length, got {sorted(sizes)}", field="parameters")
        B = sizes.pop()
        for name in values:
            get_parameter(networks, name)
        _validate_values(networks, values)
        fast = _affine_floats(networks, values, B)
        if fast is not None:
            return fast[0], fast[1], B
        members = [with_parameters(networks, {k: float(v[i]) for k, v in values.items()}) for i in range(B)]
    else:
        members = list(networks)
        if parameters:
            raise ModelError("give either a list of networks or one network with parameters", field="parameters")
    if not members:
        raise ModelError("empty batch")
    # members of one structure (launches over scattered values): the first compiled whole, the
    # others where they differ from it (the same floats as compiling each, to the bit)
    return compile_variants(members)


def _check_laws(networks):
    """Every clutch's friction law must be one the batch kernel implements.

    A law the kernel does not implement (a kind it does not know, or a compiled code that
    disagrees with the kernel's code for its kind) is refused with a ModelError naming
    the kind and the clutch, instead of being evaluated as another law. (A subclass of a
    known law keeps its parent's kind and kernel code and runs as its parent.)
    """
    from judderlab.friction import registry

    KNOWN_LAWS = registry.kernel_codes()  # noqa: N806 (every registered law; the kernel is generated for them)

    from judderlab.drivetrain.components import Brake, Clutch

    seen = set()  # a law object shared by many members (a batch of variants) is checked once
    classes = set()  # (class, kind) checked of laws whose code is the registry's: one code per class
    for net in [networks] if isinstance(networks, Network) else networks:
        for c in getattr(net, "components", ()):
            if not isinstance(c, (Clutch, Brake)) or id(c.friction) in seen:
                continue
            law = c.friction
            seen.add(id(law))
            kind = getattr(law, "kind", type(law).__name__)
            # registry._compiled's code is spec_of(law).code, which follows from the law's class
            by_class = (getattr(type(law), "_compiled", None) is registry._compiled
                        and "_compiled" not in getattr(law, "__dict__", ()))
            if by_class and (type(law), kind) in classes:
                continue
            code = law._compiled()[0] if hasattr(law, "_compiled") else None
            if by_class:
                classes.add((type(law), kind))
            if KNOWN_LAWS.get(kind) != code:
                raise ModelError(
                    f"the batch kernel has no implementation of the friction law kind {kind!r} "
                    f"(known: {', '.join(sorted(KNOWN_LAWS))}); use solver=\"reference\"", field=c.name)


def _bristle_springs(compiled, floats, t_end):
    """The stiffest springs of dynamic-law clutches, for :func:`stable_step`.

    A LuGre clutch held by its bristles is a torsion spring i F_n r_m^2 sigma0 with a
    damper i F_n r_m^2 (sigma1 + sigma2) between its two nodes (Dahl: i F_n r_m^2 sigma),
    at the largest normal force over the run (the force signal sampled at 4,001 points
    and its ends). Returns (a_dof, b_dof, ra, rb, k, c) per dynamic clutch, k [N*m/rad]
    and c [N*m*s/rad] of shape (B,).
    """
    from judderlab.drivetrain._kernel import _LAW_DAHL, _LAW_LUGRE, _jl_signals

    ints = compiled.ints
    laws = ints["cl_law"]
    dyn = [c for c in range(laws.size) if laws[c] in (_LAW_LUGRE, _LAW_DAHL)]
    if not dyn:
        return []
    par = np.ascontiguousarray(floats["sig_par"])
    B = par.shape[-1]
    nsig = ints["sig_bounds"].shape[0]
    depth = max(int(ints["sig_depth"][0]), 1)
    val, der = np.zeros((nsig, B)), np.zeros((nsig, B))
    stack, dstack = np.zeros((depth + 1, B)), np.zeros((depth + 1, B))
    fmax = np.zeros((nsig, B))
    for t in np.linspace(0.0, t_end, 4001):
        _jl_signals(float(t), ints["sig_ops"], ints["sig_bounds"], par, val, der, stack, dstack, False, True, 0, B)
        np.maximum(fmax, val, out=fmax)
    out = []
    lp = floats["cl_law_par"]
    for c in dyn:
        F = np.maximum(fmax[ints["cl_sig"][c]], 0.0)
        base = floats["cl_irm"][c] * floats["cl_rm"][c] * F
        if laws[c] == _LAW_LUGRE:
            k, damp = base * lp[c, 0], base * (lp[c, 1] + lp[c, 2])
        else:
            k, damp = base * lp[c, 0], np.zeros_like(base)
        out.append((int(ints["cl_a_dof"][c]), int(ints["cl_b_dof"][c]), floats["cl_ra"][c], floats["cl_rb"][c],
                    k, damp))
    return out


def _choose_dt(compiled, floats, output_interval, dt, t_end):
    if dt is None:
        dt = min(1e-3, output_interval, stable_step(compiled, floats, _bristle_springs(compiled, floats, t_end)))
    check_number(dt, "dt", positive=True, what="a step", unit="s")
    return fixed_step(output_interval, dt)


def _extended(ints, floats, ndof, nkin):
    """Kernel arrays: endpoints as extended rows (clusters, prescribed clusters, ground)."""
    ground = ndof + nkin

    def ext(dof, kin):
        return np.where(dof >= 0, dof, np.where(kin >= 0, ndof + kin, ground)).astype(np.int64)

    B = floats["M"].shape[-1]
    Q = np.zeros((ndof + nkin + 1, B))
    Q[:ndof] = floats["q0"]
    Q[ndof:ndof + nkin] = floats["kin_phi0"]
    W = np.zeros_like(Q)
    W[:ndof] = floats["w0"]
    Minv = np.zeros_like(Q)
    Minv[:ndof] = 1.0 / floats["M"]
    return dict(
        Q=Q, W=W, Minv=Minv,
        sp_a=ext(ints["sp_a_dof"], ints["sp_a_kin"]), sp_b=ext(ints["sp_b_dof"], ints["sp_b_kin"]),
        tq_n=ext(ints["tq_dof"], ints["tq_kin"]),
        cl_a=ext(ints["cl_a_dof"], ints["cl_a_kin"]), cl_b=ext(ints["cl_b_dof"], ints["cl_b_kin"]),
    )


def simulate_batch(
    networks: Network | Sequence[Network],
    parameters: dict | None = None,
    *,
    t_end: float,
    output_interval: float = 1e-3,
    dt: float | None = None,
    max_events: int = 1024,
    speed_limit: float = 1e5,
    chunk_size: int = 512,
    threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    outputs: Sequence[str] | None = None,
    energy: bool = True,
    max_work: float | None = None,
    kernel: Literal["auto", "generated", "generic"] | None = None,
    run_members: int | None = None,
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
    outputs : sequence of column names, optional
        record only these columns (default: all). Large batches at fine output
        intervals need this: all columns of 4096 members over 4.5 s at 1 ms take ~2 GB.
        The final state, energies and events are always kept.
    energy : bool
        integrate the energy balance (clutch dissipation, damper losses, source work);
        False saves about a quarter of the kernel's work when they are not needed, and
        the energy columns are then not available.
    max_work : float, optional
        limit of the batch's estimated work in state-steps (kernel steps x state
        variables x members), checked before the kernel starts; the limit of the recorded
        output values (samples x recorded columns x members) is raised in proportion.
        Default and estimate: :func:`judderlab.limits.check_simulation` (2e9 state-steps,
        about a minute of kernel time; 2e8 values, 1.6 GB); a batch above it raises
        :class:`~judderlab.errors.WorkLimitError`.
    kernel : {"auto", "generated", "generic"}, optional
        "generic": the engine's kernel for any topology; "generated": a kernel generated
        for this topology (:mod:`judderlab.drivetrain._topology`: the same scheme and
        events, results equal to round-off, up to about 2x faster per member-step (the
        C180 launch driveline; docs/engine.md, "Generated kernels"), but
        compiled on its first use for a topology, 30-70 s, then cached on disk);
        "auto" (default, or ``$JUDDERLAB_KERNEL``): generated when the batch's members x
        steps reach :data:`GENERATED_KERNEL_MIN_WORK` (a hundredth of it when the
        topology's kernel is already compiled on disk). Topologies the generator does not
        handle (dynamic friction laws, more than three clutches) always run generic.
    run_members : int, optional
        members of the whole run this batch is one of (a Monte Carlo's chunks, each one
        batch of one topology): "auto" weighs the run's members x steps, not this batch's
        (default: this batch's members).
    """
    setup = batch_setup(networks, parameters, t_end=t_end, output_interval=output_interval, dt=dt,
                        outputs=outputs, energy=energy, max_work=max_work)
    return run_setup(setup, max_events=max_events, speed_limit=speed_limit, chunk_size=chunk_size,
                     threads=threads, progress=progress, kernel=kernel, run_members=run_members)


@dataclass(frozen=True)
class BatchSetup:
    """Everything :func:`simulate_batch` prepares before the kernel runs (the batch checked
    and compiled, its step, layout and recorded rows): :func:`batch_setup` builds it,
    :func:`run_setup` runs it. Built ahead (e.g. on another thread while the kernel runs
    the batch before, as ``launch-mc`` does) it gives the same result as ``simulate_batch``
    with the same arguments, to the bit."""

    compiled: Compiled
    floats: dict
    B: int
    dt: float
    n_sub: int
    n_out: int
    n_steps: int
    ndof: int
    nkin: int
    ncl: int
    ext: dict
    rec: np.ndarray
    kin_angles: bool
    energy: bool
    t_end: float
    output_interval: float


def batch_setup(networks: Network | Sequence[Network], parameters: dict | None = None, *, t_end: float,
                output_interval: float = 1e-3, dt: float | None = None, outputs: Sequence[str] | None = None,
                energy: bool = True, max_work: float | None = None, compiled=None) -> BatchSetup:
    """The set-up of :func:`simulate_batch` (its arguments of the same names), the same checks
    and errors; ``compiled``: :func:`~judderlab.drivetrain.network.compile_variants` of
    ``networks`` when the caller has it (its laws are checked here all the same)."""
    _check_times(t_end, output_interval)
    if not isinstance(networks, Network):
        networks = list(networks)  # an iterator is read once, here
    _check_work(networks, parameters, t_end=t_end, output_interval=output_interval, dt=dt, outputs=outputs,
                max_work=max_work)  # before any array is sized by the time grid
    _check_laws(networks)
    compiled, floats, B = _batch_members(networks, parameters) if compiled is None else compiled
    return _compiled_setup(compiled, floats, B, t_end=t_end, output_interval=output_interval, dt=dt,
                           outputs=outputs, energy=energy, max_work=max_work)


def _compiled_setup(compiled, floats: dict, B: int, *, t_end: float, output_interval: float, dt: float | None,
                    outputs: Sequence[str] | None, energy: bool, max_work: float | None) -> BatchSetup:
    """The rest of :func:`batch_setup` once the batch is checked and compiled (``compiled``,
    its stacked ``floats`` of B members): the step, the layout, the recorded rows and the
    work check with the engine's step. The caller has checked the times, the work from the
    arguments and the friction laws (``batch_setup``, or a launch Monte Carlo chunk set up
    from its values as arrays, ``judderlab.vehicle.launch``)."""
    ints = compiled.ints
    dt, n_sub = _choose_dt(compiled, floats, output_interval, dt, t_end)
    n_out = output_count(t_end, output_interval)
    n_steps = (n_out - 1) * n_sub
    layout = RawLayout.of(compiled)
    ndof, nkin, ncl = layout.ndof, layout.nkin, layout.ncl
    ext = _extended(ints, floats, ndof, nkin)
    specs = _column_spec(compiled)
    rows = layout.slices()
    e_rows = set(range(rows["E_cl"].start, layout.size))
    if outputs is None:
        z_rows = [row for _, _, row, _ in specs if row >= layout.size]
        rec = np.asarray([r for r in range(layout.size) if energy or r not in e_rows] + z_rows, dtype=np.int64)
    else:
        known = {name: row for name, _, row, _ in specs if energy or row not in e_rows}
        missing = [o for o in outputs if o not in known]
        if missing:
            hint = "" if energy else " (energy columns need energy=True)"
            raise ModelError(f"unknown output column(s) {missing}{hint}; known: {sorted(known)}", field="outputs")
        rec = np.asarray(sorted({known[o] for o in outputs}), dtype=np.int64)
    _check_work(None, None, t_end=t_end, output_interval=output_interval, dt=dt, max_work=max_work,
                members=B, states=2 * ndof + ncl, columns=int(rec.size))  # the engine's step, the recorded columns
    # prescribed clusters' angles are integrated only when a spring or an output reads them
    kin_rows = set(range(ndof, ndof + nkin))
    qk_rows = set(range(rows["qk"].start, rows["qk"].stop))
    kin_angles = bool(kin_rows & (set(ext["sp_a"].tolist()) | set(ext["sp_b"].tolist()))) or bool(
        qk_rows & set(rec.tolist()))
    return BatchSetup(compiled=compiled, floats=floats, B=B, dt=dt, n_sub=n_sub, n_out=n_out, n_steps=n_steps,
                      ndof=ndof, nkin=nkin, ncl=ncl, ext=ext, rec=rec, kin_angles=kin_angles, energy=bool(energy),
                      t_end=t_end, output_interval=output_interval)


def run_setup(setup: BatchSetup, *, max_events: int = 1024, speed_limit: float = 1e5, chunk_size: int = 512,
              threads: int | None = None, progress: Callable[[int, int], None] | None = None,
              kernel: Literal["auto", "generated", "generic"] | None = None,
              run_members: int | None = None, cancel=None, pool=None) -> BatchResult:
    """The kernel run of :func:`simulate_batch` on a :func:`batch_setup` (its arguments of the
    same names); the same BatchResult as ``simulate_batch``.

    ``cancel``: a :class:`threading.Event` another thread sets to stop the run (a pipeline
    ending on Ctrl-C): checked before each kernel call of ``chunk_size`` members (a compiled
    call sees no signal until it returns), :class:`RunCancelled` raised once it is set.
    ``pool``: an executor the kernel calls are submitted to (``threads`` then unused), shared
    by runs on other threads so that its workers go from one run's calls to the next's
    without waiting for either (``launch-mc``'s pipeline); default: a pool of ``threads``
    for this run. The members are stepped independently: the same numbers either way."""
    compiled, floats, B, dt, n_sub, n_out, n_steps = (setup.compiled, setup.floats, setup.B, setup.dt, setup.n_sub,
                                                      setup.n_out, setup.n_steps)
    ndof, nkin, ncl, ext, rec, kin_angles = setup.ndof, setup.nkin, setup.ncl, setup.ext, setup.rec, setup.kin_angles
    energy, t_end, output_interval = setup.energy, setup.t_end, setup.output_interval
    ints = compiled.ints
    ev_time = np.zeros((B, max_events))
    ev_comp = np.zeros((B, max_events), dtype=np.int64)
    ev_kind = np.zeros((B, max_events), dtype=np.int64)
    ev_mode = np.zeros((B, max_events), dtype=np.int64)
    ev_count = np.zeros(B, dtype=np.int64)
    status = np.zeros(B, dtype=np.int64)
    t_fail = np.full(B, np.inf)
    negf = np.zeros((ncl, B))  # lowest friction coefficient a static law gave (< 0: clamped)

    _jl_run = _setup_kernel(setup, kernel, run_members)  # noqa: N806

    bounds = [(s, min(s + chunk_size, B)) for s in range(0, B, chunk_size)]
    chunks = []
    done = [0]

    def run(se):
        check_cancel(cancel)
        s, e = se
        f = {k: np.ascontiguousarray(v[..., s:e]) for k, v in floats.items()}
        x = {k: (np.ascontiguousarray(v[:, s:e]) if v.ndim == 2 else v) for k, v in ext.items()}
        # the kernel integrates the state in place: its own copy, so that a setup runs again the same
        x["Q"], x["W"] = np.array(ext["Q"][:, s:e]), np.array(ext["W"][:, s:e])
        E = np.zeros((ncl + 2, e - s))
        Z = np.zeros((ncl, e - s))
        ng = np.zeros((ncl, e - s))
        modes = np.full((ncl, e - s), 2, dtype=np.int64)
        out = np.zeros((n_out, rec.size, e - s))
        et, ec, ek, em = (np.ascontiguousarray(a[s:e]) for a in (ev_time, ev_comp, ev_kind, ev_mode))
        cnt, st, tf = ev_count[s:e].copy(), status[s:e].copy(), t_fail[s:e].copy()
        _jl_run(n_steps, dt, n_sub, ndof, nkin, x["Q"], x["W"], E, Z, modes, x["Minv"], f["Mk"],
                ints["kin_sig"], f["kin_scale"],
                x["sp_a"], x["sp_b"], f["sp_ra"], f["sp_rb"], f["sp_k"], f["sp_c"], f["sp_phi0"],
                x["tq_n"], f["tq_r"], ints["tq_sig"],
                x["cl_a"], x["cl_b"], f["cl_ra"], f["cl_rb"], f["cl_irm"], f["cl_rm"], f["cl_peak"],
                ints["cl_sig"], ints["cl_law"], f["cl_law_par"],
                ints["sig_ops"], ints["sig_bounds"], f["sig_par"], int(ints["sig_depth"][0]),
                out, rec, et, ec, ek, em, cnt, st, tf, float(speed_limit), bool(energy),
                kin_angles, ng)
        negf[:, s:e] = ng
        final = np.concatenate([x["Q"][:ndof + nkin], x["W"][:ndof], E], axis=0)
        ev_time[s:e], ev_comp[s:e], ev_kind[s:e], ev_mode[s:e] = et, ec, ek, em
        ev_count[s:e], status[s:e], t_fail[s:e] = cnt, st, tf
        done[0] += e - s
        return s, out, final

    def collect(items):
        for item in items:
            chunks.append(item)
            if progress:
                progress(done[0], B)

    def on(executor):
        futures = [executor.submit(run, se) for se in bounds]
        try:
            collect(f.result() for f in futures)
        finally:  # on an error or a cancel: the calls not started are dropped
            for f in futures:
                f.cancel()

    n_threads = threads or min(len(bounds), _cores())
    if pool is not None:
        on(pool)
    elif n_threads > 1 and len(bounds) > 1:
        with ThreadPoolExecutor(n_threads) as own:
            on(own)
    else:
        collect(run(se) for se in bounds)
    from judderlab import _compile_later

    _compile_later.start()  # a generated kernel this run asked for (if any), for the next runs

    t = np.arange(n_out) * output_interval
    events = EventLog(ev_time, ev_comp, ev_kind, ev_mode, ev_count, compiled.clutch_names)
    statuses = [_KERNEL_STATUS[int(x)] for x in status]
    messages = [""] * B
    warnings = [[] for _ in range(B)]
    for b in np.flatnonzero(ev_count > max_events):
        warnings[b] = [f"event log full: {ev_count[b] - max_events} of {ev_count[b]} events not stored "
                       "(raise max_events)"]
    for c, b in zip(*np.nonzero(negf < 0.0)):
        warnings[b].append(f"clutch {compiled.clutch_names[c]}: its friction law gave mu down to {negf[c, b]:.3g} "
                           "at the sliding speeds reached; mu was clamped at 0 there")
    n_valid = np.full(B, n_out)
    for b in np.flatnonzero(status != 0):
        st = statuses[b]
        n_valid[b] = int(np.searchsorted(t, t_fail[b] - 1e-12 * max(1.0, t_fail[b]), side="left"))
        messages[b] = (
            f"speeds exceeded {speed_limit:g} rad/s or became non-finite at t = {t_fail[b]:.6g} s"
            if st == "diverged" else f"stuck clutches over-constrain the network (tie-up) at t = {t_fail[b]:.6g} s")
    meta = dict(judderlab=_version(), solver="batch", method="RK4 fixed step", dt=dt, t_end=t_end,
                output_interval=output_interval, batch=B, energy=bool(energy))
    final = np.concatenate([c[2] for c in chunks], axis=1)
    return BatchResult(t=t, chunks=[(c[0], c[1]) for c in chunks], recorded=rec, compiled=compiled, floats=floats,
                       final=final, events=events, status=statuses, messages=messages, n_valid=n_valid,
                       metadata=meta, warnings=warnings)


class RunCancelled(Exception):
    """A :func:`run_setup` stopped by its ``cancel`` event (no result: the caller gave it up)."""


def check_cancel(cancel) -> None:
    """Raise :class:`RunCancelled` if ``cancel`` (a :class:`threading.Event` or None) is set."""
    if cancel is not None and cancel.is_set():
        raise RunCancelled("the run was cancelled")


#: Members x steps from which ``simulate_batch(kernel="auto")`` runs on a kernel generated
#: for the topology. A new topology's kernel compiles in 30-70 s of CPU on its first use
#: (then it is cached on disk); the generic kernel takes about 0.15-0.6 us per
#: member-step (1-DOF bench .. 7-DOF vehicle driveline, idle machine), the generated one
#: about 0.25 us less on the vehicle driveline (nothing less on the bench), so from about
#: 1e8 member-steps the compile pays for itself in the first run. Once the kernel of the
#: topology is compiled on disk, loading it costs well under a second and it is used from
#: a hundredth of that work (1e6 member-steps). Smaller runs (a single simulation, tests)
#: stay generic.
GENERATED_KERNEL_MIN_WORK = 1e8

_KERNELS = ("auto", "generated", "generic")


def _setup_kernel(setup: BatchSetup, kernel=None, run_members=None):
    """The ``_jl_run`` :func:`run_setup` runs ``setup`` on (:func:`_kernel_run`, the whole
    run's work: ``run_members`` when the batch is one chunk of a larger run)."""
    work = max(setup.B, int(run_members or 0)) * setup.n_steps
    return _kernel_run(kernel, work, setup.ndof, setup.nkin, setup.ext, setup.compiled.ints, setup.energy,
                       setup.kin_angles)


def _kernel_run(kernel, work, ndof, nkin, ext, ints, energy, kin_angles):
    """The ``_jl_run`` to call: the generic one (the law-instantiated kernel module) or the one
    generated for this topology (see ``kernel`` of :func:`simulate_batch`)."""
    import os

    from judderlab.drivetrain._kernel import for_registered_laws

    kmod = for_registered_laws()
    if kernel is None:
        kernel = os.environ.get("JUDDERLAB_KERNEL", "") or "auto"
        field = "JUDDERLAB_KERNEL"
    else:
        field = "kernel"
    if kernel not in _KERNELS:
        raise ModelError(f"unknown kernel {kernel!r}; known: {', '.join(_KERNELS)}", field=field)
    if kernel == "generic" or (kernel == "auto" and work < GENERATED_KERNEL_MIN_WORK / 100):
        return kmod._jl_run
    from judderlab.drivetrain import _topology

    topo = _topology.Topology(ndof=ndof, nkin=nkin, sp_a=ext["sp_a"], sp_b=ext["sp_b"], tq_n=ext["tq_n"],
                              tq_sig=ints["tq_sig"], cl_a=ext["cl_a"], cl_b=ext["cl_b"], cl_sig=ints["cl_sig"],
                              cl_law=ints["cl_law"], kin_sig=ints["kin_sig"], sig_ops=ints["sig_ops"],
                              sig_bounds=ints["sig_bounds"], energy=energy, kin_angles=kin_angles)
    if _topology.unsupported(topo, kmod._LAWS.DYNAMIC):
        return kmod._jl_run
    from judderlab import _compile_later

    if kernel == "auto" and work < GENERATED_KERNEL_MIN_WORK and (
            _compile_later.asked(topo, kmod) or not _topology.compiled_on_disk(topo, kmod)):
        _compile_later.request(topo, kmod)  # compiled in the background for the next runs (CLI only)
        return kmod._jl_run
    return _topology.generated_module(topo, kmod)._jl_run


def _check_work(networks, parameters, *, t_end, output_interval, dt, max_work, outputs=None, members=None,
                states=None, columns=None):
    """:func:`judderlab.limits.check_simulation` for a batch, the limit raised by ``max_work``.

    Called twice by :func:`simulate_batch`: first from the arguments alone (members,
    the first network's states and columns, the given ``dt`` or 1 ms: a lower bound of the
    work, and a bound on the time grid before any array is sized by it), then with the
    engine's step and the recorded columns.
    """
    from judderlab.limits import BATCH_OUTPUT_LIMIT, check_simulation

    first = networks
    if members is None:
        if isinstance(networks, Network):
            members = max((int(np.size(v)) for v in (parameters or {}).values()), default=1)
        else:
            members, first = len(networks), (networks[0] if networks else None)
        columns = len(outputs) if outputs is not None else None
    check_simulation(first, t_end=t_end, output_interval=output_interval, solver="batch", limit=max_work,
                     members=max(int(members), 1), dt=dt, states=states, columns=columns, option="max_work=N",
                     fields="", output_limit=BATCH_OUTPUT_LIMIT)


def _cores():
    from judderlab._cores import cores

    return cores()
