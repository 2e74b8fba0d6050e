"""The virtual bench programme: cases x damping levels on the batched kernel, R per case.

:func:`run_bench` glues the plant (:mod:`~judderlab.bench.preset`), the protocol
(:mod:`~judderlab.bench.protocol`) and the solver (the engine's batched RK4 kernel),
then measures the damping in the coupled and free windows
(:mod:`~judderlab.bench.damping`), applies the damping escalation
(:mod:`~judderlab.bench.escalation`) and computes R, R_lin and the verdict
(:mod:`~judderlab.bench.r_factor`).

Batching: every engagement of a call - each case at each damping level - is one member
of one kernel batch (``strategy="all-levels"``); or, with ``strategy="sequential"``, as
on the real bench, level by level, re-running only the cases that diverged (at most 11
batches, less work when most cases converge at the first levels). Both give the same
results. The kernel compiles one friction-law kind per batch, so a call mixing kinds runs
one batch per family: linear laws join polynomial ones (as polynomials) when both occur,
tables are padded to a common length, Stribeck laws run on their own. The time traces of
the engagements R was measured on are recorded in the same batch when it is small (up
to 3e7 recorded values, e.g. 600 engagements of 4.31 s at 1 ms); larger programmes record
only the bar angle and re-run the chosen engagements once (one member per case).
"""

from __future__ import annotations

import gc
import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Literal, Sequence

import numpy as np

from judderlab.bench.damping import damping_both_batch, damping_pair_batch
from judderlab.bench.escalation import DampingEscalation, engagement_diverged
from judderlab.bench.preset import RPM, BenchParameters, bench_network
from judderlab.bench.protocol import EngagementProtocol
from judderlab.bench.r_factor import (
    R_THRESHOLD,
    VERDICT_PRONE,
    VERDICT_UNKNOWN,
    verdict,
)
from judderlab.drivetrain.layout import output_count
from judderlab.errors import ModelError
from judderlab.friction.laws import PARAMETER_LIMIT, LinearFriction, PolynomialFriction, TableFriction
from judderlab.quantity import as_si, as_si_list, is_quantity
from judderlab.validate import check_number

if TYPE_CHECKING:
    from judderlab.bench.result import BenchResult

__all__ = ["BenchCase", "cases_from_materials", "run_bench", "run_bench_columns", "run_bench_linear_columns",
           "DEFAULT_SPEEDS_RPM", "PROGRAMME_SPEEDS_RPM"]

DEFAULT_SPEEDS_RPM = (500.0,)  # the thesis compares at 500 rpm (best agreement with vehicles)
PROGRAMME_SPEEDS_RPM = (200.0, 500.0, 800.0)  # the real bench programme (thesis §5.1)
_TRACE_COLUMNS = ("disc.phi", "disc.w", "clutch.tau", "clutch.F_n", "clutch.v", "clutch.mode")
# run the law families the fused bench kernel covers on it (judderlab.bench.fast); False:
# everything on the engine's generic batched kernel (the reference the tests compare with)
_FUSED = True
_BLOCK_BYTES = 2.5e8  # recorded bar angle per block of simulated members [bytes]
_BLOCK_MIN = 4096  # members per block at least
# judderlab.bench.result (BenchResult, CaseResult, ...), imported by the first run_bench:
# the programme's columns path never builds those classes
_results = None


@dataclass(frozen=True)
class BenchCase:
    """One bench case: a friction law at a motor speed.

    material, condition : str
        labels (e.g. "F8", "60C").
    friction : FrictionLaw
        mu(v), v in [m/s].
    motor_speed : float, str or pint quantity
        prescribed motor speed: a plain number in rad/s, or with its unit (``"500 rpm"``,
        a pint quantity; :func:`judderlab.quantity.as_si`). Stored as a float in rad/s.
    """

    material: str
    condition: str
    friction: object
    motor_speed: float = 500.0 * RPM

    def __post_init__(self):
        if not hasattr(self.friction, "_compiled"):
            raise ModelError(f"not a friction law: {self.friction!r}", field=f"{self.material}.{self.condition}")
        # any real number type (np.int64(50), np.float32) or a unit; stored as a float [rad/s]
        speed = self.motor_speed
        if isinstance(speed, str) or is_quantity(speed):
            speed = as_si(speed, "angular_velocity", f"{self.material}.{self.condition}.motor_speed")
        object.__setattr__(self, "motor_speed", check_number(
            speed
            , "motor_speed", positive=True, what="a motor speed", unit="rad/s",
            field=f"{self.material}.{self.condition}"))

    @classmethod
    def _checked(cls, material, condition, friction, motor_speed: float):
        """A case whose law and speed (a positive finite float) the caller has checked."""
        case = object.__new__(cls)
        object.__setattr__(case, "material", material)
        object.__setattr__(case, "condition", condition)
        object.__setattr__(case, "friction", friction)
        object.__setattr__(case, "motor_speed", motor_speed)
        return case

    @property
    def speed_rpm(self) -> float:
        return self.motor_speed / RPM


def cases_from_materials(materials, conditions: Sequence[str] | None = None,
                         speeds: Sequence[float] | None = None) -> list[BenchCase]:
    """Cases for materials x conditions x motor speeds.

    Parameters
    ----------
    materials : sequence of Material
    conditions : sequence of str, optional
        condition names to run (default: all of each material). A name present in none
        of the materials is a ModelError; materials lacking a requested name skip it.
    speeds : sequence of float, str or pint quantity, optional
        motor speeds: plain numbers in rad/s or with their unit (``["200 rpm", "500 rpm"]``);
        default 500 rpm.
    """
    speeds = [s * RPM for s in DEFAULT_SPEEDS_RPM] if speeds is None else as_si_list(speeds, "angular_velocity",
                                                                                     "speeds")
    if conditions is not None:
        known = {name for m in materials for name in m.condition_names}
        missing = [c for c in conditions if c not in known]
        if missing:
            omitted = sorted({f"{m.name}: {n}" for m in materials for n, _ in m.omitted if n in missing})
            hint = f" (no numbers in the source for {', '.join(omitted)})" if omitted else ""
            raise ModelError(f"no material has the condition(s) {', '.join(missing)}{hint}; known: "
                             f"{', '.join(sorted(known))}", field="conditions")
    out = []
    for m in materials:
        for cond in m.conditions:
            if conditions is not None and cond.name not in conditions:
                continue
            for w in speeds:
                out.append(BenchCase(m.name, cond.name, cond.law, float(w)))
    return out


# --- friction-law families --------------------------------------------------------------
def _families(laws):
    """Family key per law: linear laws join polynomials when both occur."""
    kinds = {law.kind for law in laws}
    merge = "polynomial" in kinds
    return ["polynomial" if (law.kind == "linear" and merge) else law.kind for law in laws]


def _as_family(law, family, size):
    if family == "polynomial":
        c = (law.mu0, law.gradient) if isinstance(law, LinearFriction) else tuple(law.coefficients)
        return PolynomialFriction(tuple(c) + (0.0,) * (size - len(c)))
    if family == "table":
        speeds, mus = list(law.speeds), list(law.mu_values)
        top = speeds[-1]
        for k in range(size - len(speeds)):  # mu is held constant beyond the last point anyway
            speeds.append(top + 1.0 + k)
            mus.append(mus[-1])
        return TableFriction(tuple(speeds), tuple(mus))
    return law


def _size(law):
    if isinstance(law, PolynomialFriction):
        return len(law.coefficients)
    if isinstance(law, LinearFriction):
        return 2
    if isinstance(law, TableFriction):
        return len(law.speeds)
    return 0


def _check_law(case, parameters):
    v_op = parameters.mean_radius * case.motor_speed
    law = case.friction
    # a dynamic law's steady state g(v) sgn v is 0 at v = 0: its limit v -> 0+ counts
    at_rest = 1e-9 if hasattr(law, "state_rate") else 0.0
    for v in (at_rest, v_op, 2.0 * v_op):
        mu = float(law.mu(v))
        if not (math.isfinite(mu) and mu > 0):
            raise ModelError(f"the friction coefficient must stay > 0 over the bench's sliding speeds "
                             f"0 .. {2 * v_op:.3g} m/s; mu({v:.3g} m/s) = {mu:.4g}",
                             field=f"{case.material}.{case.condition}")


def _check_laws(cases, parameters):
    """:func:`_check_law` of every case, the linear laws as arrays (mu0 + gradient v, the
    arithmetic of :func:`~judderlab.friction.laws.friction_linear`); any case not shown
    valid that way (another law kind, or a failing one) is checked on its own, in order,
    so the first bad case raises the same error."""
    linear = np.array([type(case.friction) is LinearFriction for case in cases], dtype=bool)
    ok = np.zeros(len(cases), dtype=bool)
    if linear.any():
        sel = np.flatnonzero(linear)
        mu0 = np.array([cases[k].friction.mu0 for k in sel.tolist()], dtype=float)
        gradient = np.array([cases[k].friction.gradient for k in sel.tolist()], dtype=float)
        v_op = parameters.mean_radius * np.array([cases[k].motor_speed for k in sel.tolist()], dtype=float)
        with np.errstate(all="ignore"):
            good = np.ones(sel.size, dtype=bool)
            for v in (np.zeros_like(v_op), v_op, 2.0 * v_op):
                mu = mu0 + gradient * v
                good &= np.isfinite(mu) & (mu > 0)
        ok[sel] = good
    for k in np.flatnonzero(~ok).tolist():
        _check_law(cases[k], parameters)


# --- one batch of engagements -----------------------------------------------------------
@dataclass
class _Evaluated:
    C_fit: np.ndarray
    C_ld: np.ndarray
    f_fit: np.ndarray
    Cf_fit: np.ndarray
    Cf_ld: np.ndarray
    ff_fit: np.ndarray
    coupled_reason: list
    free_reason: list
    stuck: list
    status: list
    coupled_stop: np.ndarray
    lists: dict = None  # the float arrays above as lists of Python floats (fast per-case access)

    def finish(self):
        self.lists = {k: getattr(self, k).tolist() for k in ("C_fit", "C_ld", "f_fit", "Cf_fit", "Cf_ld", "ff_fit")}
        return self


def _simulate(members, cases, levels, parameters, protocol, force, *, dt, output_interval, outputs,
              threads, progress, fused=True):
    """Simulate (case index, level index) members; one kernel batch per law family.

    fused: families the fused bench kernel covers run on it (:mod:`judderlab.bench.fast`),
    recording only the bar angle in the windows (``outputs`` is then ignored); the others,
    and all with fused False, on the engine's generic batched kernel.
    """
    from judderlab.bench.fast import covers, simulate_engagements
    from judderlab.drivetrain import simulate_batch

    t_end = protocol.windows().end
    laws = [cases[c].friction for c, _ in members]
    families = _families(laws)
    results = [None] * len(members)
    for family in dict.fromkeys(families):
        idx = [j for j, f in enumerate(families) if f == family]
        size = max(_size(laws[j]) for j in idx)
        fam_laws = [_as_family(laws[j], family, size) for j in idx]
        speeds = np.array([cases[members[j][0]].motor_speed for j in idx])
        damps = np.array([levels[members[j][1]] for j in idx])
        if fused and covers(fam_laws):
            ew = simulate_engagements(fam_laws, speeds, damps, parameters, protocol, dt=dt,
                                      output_interval=output_interval, threads=threads, progress=progress)
            for k, j in enumerate(idx):
                results[j] = (ew, k)
            continue
        base_params = parameters.with_(motor_speed=float(speeds[0]), machine_damping=float(damps[0]))
        base = bench_network(fam_laws[0], base_params, normal_force=force)
        # the R factor needs only the bar's motion: no energy integrals (about a quarter less work)
        kwargs = dict(t_end=t_end, output_interval=output_interval, dt=dt, outputs=list(outputs),
                      threads=threads, progress=progress, energy=False)
        if family == "linear":
            values = {"clutch.friction.mu0": np.array([law.mu0 for law in fam_laws]),
                      "clutch.friction.gradient": np.array([law.gradient for law in fam_laws]),
                      "motor.speed.value": speeds, "brake.damping": damps}
            values = {k: v for k, v in values.items() if np.unique(v).size > 1} or {"brake.damping": damps}
            batch = simulate_batch(base, values, **kwargs)
        else:
            nets = [bench_network(law, parameters.with_(motor_speed=float(w), machine_damping=float(c)),
                                  normal_force=force) for law, w, c in zip(fam_laws, speeds, damps)]
            batch = simulate_batch(nets, **kwargs)
        for k, j in enumerate(idx):
            results[j] = (batch, k)
    return results


def _evaluate(sims, parameters, protocol, *, estimator_threads=None):
    """Damping in the coupled and free windows of every simulated member."""
    from judderlab.bench.fast import EngagementWindows

    windows = protocol.windows()
    n = len(sims)
    out = _Evaluated(*(np.full(n, np.nan) for _ in range(6)), [""] * n, [""] * n, [None] * n, [""] * n,
                     np.full(n, np.nan))
    by_batch: dict = {}
    for j, (batch, k) in enumerate(sims):
        by_batch.setdefault(id(batch), (batch, [], []))
        entry = by_batch[id(batch)]
        entry[1].append(j)
        entry[2].append(k)
    J = parameters.inertia
    for batch, js, ks in by_batch.values():
        js = np.array(js)
        ks = np.array(ks)
        t = batch.t
        if isinstance(batch, EngagementWindows):  # the fused kernel: the windows' samples only
            whole = ks.size == batch.stick.size and bool(np.all(ks == np.arange(ks.size)))
            t_c, phi_c = batch.t_coupled, batch.angle_coupled if whole else batch.angle_coupled[ks]
            t_f, phi_f = batch.t_free, batch.angle_free if whole else batch.angle_free[ks]
            stick = batch.stick[ks]
        else:
            t_c = t_f = t
            phi_c = phi_f = batch.column("disc.phi")[ks]
            stick = np.array([next((e.time for e in batch.events[k]
                                    if e.kind == "stick" and e.time <= windows.open_start), np.nan) for k in ks])
        status = [batch.status[k] for k in ks.tolist()]
        dt_out = t[1] - t[0]
        stop = np.full(ks.size, windows.coupled[1])
        free_stop = np.full(ks.size, windows.free[1])
        has_stick = np.isfinite(stick)
        stop = np.where(has_stick, np.minimum(stop, stick - dt_out), stop)
        failed = np.array([st != "ok" for st in status], dtype=bool)
        if failed.any():
            t_last = t[np.maximum(np.asarray(batch.n_valid)[ks] - 1, 0)]
            stop = np.where(failed, np.minimum(stop, t_last), stop)
            free_stop = np.where(failed, np.minimum(free_stop, t_last), free_stop)
        stuck = [None if not h else float(x) for h, x in zip(has_stick.tolist(), stick.tolist())]
        coupled = (np.full(ks.size, windows.coupled[0]), stop)
        free = (np.full(ks.size, windows.free[0]), free_stop)
        ld_c, fit_c = damping_both_batch(t_c, phi_c, J, window=coupled, threads=estimator_threads)
        ld_f, fit_f = damping_both_batch(t_f, phi_f, J, window=free, threads=estimator_threads)
        out.C_fit[js], out.C_ld[js], out.f_fit[js] = fit_c.damping, ld_c.damping, fit_c.frequency
        out.Cf_fit[js], out.Cf_ld[js], out.ff_fit[js] = fit_f.damping, ld_f.damping, fit_f.frequency
        out.coupled_stop[js] = stop
        c_reason = [a or b for a, b in zip(fit_c.reason, ld_c.reason)]
        f_reason = [a or b for a, b in zip(fit_f.reason, ld_f.reason)]
        for m in np.flatnonzero(stop <= windows.coupled[0] + 2.0 * dt_out):
            c_reason[m] = (f"the coupled window ({windows.coupled[0]:g} s on) is empty: the disc "
                           f"caught the motor at t = {stuck[m]:.3f} s" if stuck[m] is not None
                           else "the coupled window is empty: the run stopped")
        for m, j in enumerate(js.tolist()):
            out.coupled_reason[j] = c_reason[m]
            out.free_reason[j] = f_reason[m]
            out.stuck[j] = stuck[m]
            out.status[j] = status[m]
    return out.finish()


# --- the programme ---------------------------------------------------------------------
def _run_quantities(output_interval, dt, threshold):
    """(output_interval [s], dt [s], threshold [N*m*s/rad]) of a bench run in SI, each given as a
    number (SI), a unit string or a pint quantity; dt defaults to min(1 ms, output_interval)."""
    if isinstance(output_interval, str) or is_quantity(output_interval):
        output_interval = as_si(output_interval, "time", "output_interval")
    output_interval = check_number(output_interval, "output_interval", positive=True, what="an output interval",
                                   unit="s")
    dt = min(1e-3, output_interval) if dt is None else as_si(dt, "time", "dt")
    if isinstance(threshold, str) or is_quantity(threshold):
        threshold = as_si(threshold, "rotational_damping", "threshold")
    return output_interval, dt, threshold


def run_bench(
    cases: Sequence[BenchCase],
    *,
    parameters: BenchParameters | None = None,
    protocol: EngagementProtocol | None = None,
    escalation: DampingEscalation | None = None,
    speeds=None,
    damping=None,
    normal_force=None,
    estimator: Literal["fit", "log-decrement"] = "fit",
    strategy: Literal["all-levels", "sequential"] = "all-levels",
    dt: float | None = None,
    output_interval: float = 1e-3,
    traces: bool = True,
    threshold: float = R_THRESHOLD,
    threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> BenchResult:
    """Run the virtual judder bench for every case and return R, R_lin and the verdict.

    Parameters
    ----------
    cases : sequence of BenchCase
        see :func:`cases_from_materials`.
    parameters : BenchParameters, optional
        the bench (thesis defaults); its ``motor_speed`` and ``machine_damping`` are
        overridden per case and level.
    protocol : EngagementProtocol, optional
        ramp 0.3 s, slip 2 s, open 0.01 s, ring-down 2 s by default.
    escalation : DampingEscalation, optional
        0.033 ... 0.363 N*m*s/rad (11 levels) by default.
    speeds : float, str, pint quantity or a sequence of them, optional
        run every case at each of these motor speeds instead of its own (cases x speeds,
        case by case): plain numbers in rad/s, or with their unit (``["500 rpm"]``).
    damping : float, str, pint quantity or a sequence of them, optional
        a fixed machine damping (plain numbers in N*m*s/rad, or ``"0.033 N*m*s/rad"``): no
        escalation; each result says whether the engagement diverged. A sequence of levels
        runs every case at every level in one kernel batch; the results are level by level
        (all cases at the first level, then at the second, ...), equal to one call per level.
    normal_force : float, str or pint quantity, optional
        the clamp load (in N or with its unit, ``"1.8 kN"``), replacing
        ``parameters.normal_force`` (default 1800 N).
    estimator : "fit" or "log-decrement"
        the damping estimator R is computed from (both are reported).
    strategy : "all-levels" or "sequential"
        one batch with every case at every level, or level by level (see module doc).
    dt : float, str or pint quantity, optional
        kernel step, in s or with its unit (``"1 ms"``); default min(1 ms, output_interval).
    output_interval : float, str or pint quantity
        sampling of the bar angle the damping is measured on, in s or with its unit.
    traces : bool
        keep the time traces of the engagements R was measured on (one extra batch).
    threshold : float, str or pint quantity
        R threshold of the verdict, in N*m*s/rad or with its unit.
    threads : int, optional
        worker threads of the kernel and the fits (default: all cores).
    progress : callable(done, total), optional
        passed to the kernel (called per chunk of each batch).

    Notes
    -----
    Quantities take a plain SI number (a speed in rad/s: ``speeds=[500]`` is 500 rad/s,
    4,775 rpm), a unit string (``"500 rpm"``) or a pint quantity
    (:func:`judderlab.quantity.as_si`); a wrong unit is a UnitError naming the parameter.

    Returns
    -------
    BenchResult
        ``result.R``, ``result.verdict``, ... are the cases' fields as numpy arrays;
        ``result.to_frame()`` the table with the units in ``attrs["units"]``.

    Raises
    ------
    ModelError
        for invalid cases or settings (e.g. a friction coefficient <= 0 at the bench's
        sliding speeds).
    """
    # a programme builds many small objects (cases, records) and no reference cycles: with
    # the cyclic GC on, its passes over the growing heap cost more than building them
    # (about 1 s of 3 at 60,000 engagements); it is switched back on at the end
    gc_was_on = gc.isenabled()
    gc.disable()
    try:
        if normal_force is not None:
            force = check_number(as_si(normal_force, "force", "normal_force"), "normal_force", positive=True,
                                 what="a clamp load", unit="N")
            parameters = (BenchParameters() if parameters is None else parameters).with_(normal_force=force)
        if speeds is not None:
            values = as_si_list(speeds, "angular_velocity", "speeds")
            cases = [BenchCase(c.material, c.condition, c.friction, w) for c in cases for w in values]
        return _run_bench(cases, parameters, protocol, escalation, damping, estimator, strategy, dt,
                          output_interval, traces, threshold, threads, progress)
    finally:
        if gc_was_on:
            gc.enable()


def run_bench_columns(cases, *, parameters=None, protocol=None, escalation=None, damping=None, estimator="fit",
                      strategy="all-levels", dt=None, output_interval=1e-3, threshold=R_THRESHOLD, threads=None,
                      progress=None) -> dict:
    """:func:`run_bench` without traces, its results as columns (one array per field over
    the cases, no :class:`CaseResult` per case): what a programme of many engagements needs.

    Returns
    -------
    dict of ndarray
        ``R``, ``R_lin``, ``R_logdec``, ``C_coupled``, ``C_free`` [N*m*s/rad] as the
        CaseResult fields; ``verdict`` (1 judder-prone, 0 low sensitivity, -1 not
        measurable); ``converged`` (bool); ``level`` (1-based); ``damping`` [N*m*s/rad].
        Equal to the CaseResults' values to the bit (tested).
    """
    gc_was_on = gc.isenabled()
    gc.disable()
    try:
        return _run_bench(cases, parameters, protocol, escalation, damping, estimator, strategy, dt,
                          output_interval, False, threshold, threads, progress, columns=True)
    finally:
        if gc_was_on:
            gc.enable()


def run_bench_linear_columns(mu0, gradient, speeds, *, parameters=None, protocol=None, escalation=None,
                             damping=None, estimator="fit", dt=None, output_interval=1e-3, threshold=R_THRESHOLD,
                             threads=None, pool=None):
    """:func:`run_bench_columns` of linear laws mu0 + gradient v at motor speeds [rad/s]
    (arrays (B,)), with no Python object per engagement: the laws, the cases, the
    simulation and the estimates stay arrays. ``damping`` one fixed level [N*m*s/rad]
    (every engagement at it), else the escalation level by level (``strategy="sequential"``).

    Returns the columns of :func:`run_bench_columns` of the same cases, equal to the bit
    (tested); None when this path does not apply (the fused kernel off or not running the
    linear law, or an input :func:`run_bench_columns` would refuse: the caller then runs
    the cases there, which raises its error). ``pool``: the executor the tasks run on
    (:func:`~judderlab.bench.fast.simulate_evaluate`; shared by consecutive calls, the
    same numbers).
    """
    from judderlab.bench.fast import linear_code, simulate_evaluate

    code = linear_code() if _FUSED else None
    if code is None:
        return None
    mu0 = np.ascontiguousarray(mu0, dtype=float)
    gradient = np.ascontiguousarray(gradient, dtype=float)
    speeds = np.ascontiguousarray(speeds, dtype=float)
    if not (mu0.shape == gradient.shape == speeds.shape and mu0.ndim == 1 and mu0.size):
        return None
    parameters = BenchParameters() if parameters is None else parameters
    protocol = EngagementProtocol() if protocol is None else protocol
    escalation = DampingEscalation() if escalation is None else escalation
    if estimator not in ("fit", "log-decrement"):
        return None
    if damping is not None:
        if isinstance(damping, (str, bytes)) or is_quantity(damping) or hasattr(damping, "__len__"):
            return None
        levels = (check_number(damping, "damping", nonnegative=True, what="a machine damping", unit="N*m*s/rad"),)
    else:
        levels = escalation.levels
    output_interval, dt, threshold = _run_quantities(output_interval, dt, threshold)
    # the checks of LinearFriction, BenchCase and _check_laws, as arrays
    v_op = parameters.mean_radius * speeds
    with np.errstate(all="ignore"):
        good = (np.isfinite(mu0) & np.isfinite(gradient) & (np.abs(mu0) <= PARAMETER_LIMIT)
                & (np.abs(gradient) <= PARAMETER_LIMIT) & np.isfinite(speeds) & (speeds > 0))
        for v in (np.zeros_like(v_op), v_op, 2.0 * v_op):
            mu = mu0 + gradient * v
            good &= np.isfinite(mu) & (mu > 0)
    if not good.all():
        return None
    F_peak = float(protocol.ramp.force if protocol.ramp.force is not None else parameters.normal_force)
    n_out = output_count(protocol.windows().end, output_interval)
    block = max(_BLOCK_MIN, int(_BLOCK_BYTES / (8.0 * n_out)))
    n = mu0.size
    lp = np.stack([mu0, gradient])
    keys = ("C_fit", "C_ld", "Cf_fit", "Cf_ld")
    col = {k: np.full(n, np.nan) for k in keys}
    failed = np.zeros(n, dtype=bool)  # stopped or stuck at the chosen level
    chosen = np.full(n, len(levels) - 1, dtype=np.int64)
    pending = np.arange(n)
    for l, level in enumerate(levels):
        for s in range(0, pending.size, block):
            part = pending[s:s + block]
            whole = part.size == n
            # kernel and estimates task by task on every core (one thread each)
            est = simulate_evaluate(code, 0, lp if whole else lp[:, part], speeds if whole else speeds[part],
                                    np.full(part.size, level), parameters, protocol,
                                    lambda ew: _evaluate_windows(ew, parameters, protocol, 1), dt=dt,
                                    output_interval=output_interval, threads=threads, pool=pool)
            for k in keys:
                col[k][part] = est[k]
            failed[part] = est["failed"]
        # engagement_diverged at this level; the converged (or the last level's) are done
        C = col["C_fit"][pending] if estimator == "fit" else col["C_ld"][pending]
        diverged = failed[pending] | (np.isfinite(C) & (C < 0))
        if l == len(levels) - 1:
            break
        chosen[pending[~diverged]] = l
        pending = pending[diverged]
        if not pending.size:
            break
    C_c = col["C_fit"] if estimator == "fit" else col["C_ld"]
    C_f = col["Cf_fit"] if estimator == "fit" else col["Cf_ld"]
    R = -(C_c - C_f)  # r_factor, Eq. (5.8)
    R_ld = -(col["C_ld"] - col["Cf_ld"])
    R_lin = -parameters.surfaces * F_peak * parameters.mean_radius**2 * gradient  # r_factor_linearised
    diverged = failed | (np.isfinite(C_c) & (C_c < 0))  # engagement_diverged at the chosen level
    damping_of = np.array(levels, dtype=float)[chosen]
    finite = np.isfinite(R)
    verdict_code = np.where(finite, np.where(R < threshold, 0, 1), -1)  # verdict()
    verdict_code = np.where(~finite & diverged & (damping_of >= threshold), 1, verdict_code)
    return {"R": R, "R_lin": R_lin, "R_logdec": R_ld, "C_coupled": C_c, "C_free": C_f,
            "verdict": verdict_code.astype(np.int8), "converged": ~diverged, "level": (chosen + 1).astype(np.int16),
            "damping": damping_of}


def linear_columns_warmup(parameters=None, protocol=None, *, dt=None, output_interval=1e-3):
    """Load the compiled kernels :func:`run_bench_linear_columns` runs, in two steps: the
    fused kernel now (one engagement simulated), and the returned function loads the
    damping estimators' (evaluating that engagement's windows). For a caller that starts
    a batch's tasks in between (:func:`judderlab.programme.runner.run_programme`): the
    estimators then load on its thread while the tasks' kernels run, instead of on a task's
    thread while the others wait for them (numba loads one function at a time). The same
    calls with the same argument types as the batch's (nothing else is compiled), no
    result kept."""
    from judderlab.bench.fast import linear_code, simulate_evaluate

    parameters = BenchParameters() if parameters is None else parameters
    protocol = EngagementProtocol() if protocol is None else protocol
    output_interval, dt, _ = _run_quantities(output_interval, dt, R_THRESHOLD)
    windows = []

    def keep(ew):
        windows.append(ew)
        return {}

    simulate_evaluate(linear_code(), 0, np.array([[0.4], [0.0]]), np.array([50.0]), np.array([0.363]), parameters,
                      protocol, keep, dt=dt, output_interval=output_interval, threads=1)

    def estimators():
        _evaluate_windows(windows[0], parameters, protocol, 1)

    return estimators


def _evaluate_windows(ew, parameters, protocol, threads):
    """:func:`_evaluate` of one batch of the fused kernel (:func:`~judderlab.bench.fast.simulate_arrays`)
    as arrays: the four damping estimates and ``failed`` (the run stopped, or the disc
    stuck before the opening), with no reasons (the columns do not keep them)."""
    windows = protocol.windows()
    B = ew.stick.size
    t = ew.t
    dt_out = t[1] - t[0]
    stick = ew.stick
    stop = np.full(B, windows.coupled[1])
    free_stop = np.full(B, windows.free[1])
    has_stick = np.isfinite(stick)
    stop = np.where(has_stick, np.minimum(stop, stick - dt_out), stop)
    stopped = np.asarray(ew.status) != 0
    if stopped.any():
        t_last = t[np.maximum(np.asarray(ew.n_valid) - 1, 0)]
        stop = np.where(stopped, np.minimum(stop, t_last), stop)
        free_stop = np.where(stopped, np.minimum(free_stop, t_last), free_stop)
    J = parameters.inertia
    coupled = (np.full(B, windows.coupled[0]), stop)
    free = (np.full(B, windows.free[0]), free_stop)
    if threads == 1:  # the dampings only (damping_pair_batch: the same numbers, less set-up per task)
        C_ld, C_fit = damping_pair_batch(ew.t_coupled, ew.angle_coupled, J, window=coupled)
        Cf_ld, Cf_fit = damping_pair_batch(ew.t_free, ew.angle_free, J, window=free)
        return {"C_fit": C_fit, "C_ld": C_ld, "Cf_fit": Cf_fit, "Cf_ld": Cf_ld, "failed": stopped | has_stick}
    ld_c, fit_c = damping_both_batch(ew.t_coupled, ew.angle_coupled, J, window=coupled, threads=threads)
    ld_f, fit_f = damping_both_batch(ew.t_free, ew.angle_free, J, window=free, threads=threads)
    return {"C_fit": fit_c.damping, "C_ld": ld_c.damping, "Cf_fit": fit_f.damping, "Cf_ld": ld_f.damping,
            "failed": stopped | has_stick}


def _run_bench(cases, parameters, protocol, escalation, damping, estimator, strategy, dt, output_interval, traces,
               threshold, threads, progress, columns=False):
    global _results
    t_start = time.perf_counter()
    if _results is None:
        from judderlab.bench import result

        _results = result
    cases = list(cases)
    if not cases:
        raise ModelError("no bench cases to run")
    parameters = BenchParameters() if parameters is None else parameters
    protocol = EngagementProtocol() if protocol is None else protocol
    escalation = DampingEscalation() if escalation is None else escalation
    if estimator not in ("fit", "log-decrement"):
        raise ModelError(f"unknown estimator {estimator!r}; expected 'fit' or 'log-decrement'", field="estimator")
    if strategy not in ("all-levels", "sequential"):
        raise ModelError(f"unknown strategy {strategy!r}; expected 'all-levels' or 'sequential'", field="strategy")
    sweep = False  # a fixed damping per level (no escalation), every case at every level
    if damping is not None:
        given = as_si_list(damping, "rotational_damping", "damping")
        sweep = len(given) > 1 or not (isinstance(damping, (str, bytes)) or is_quantity(damping)
                                       or not hasattr(damping, "__len__"))
        if sweep and columns:
            raise ModelError("one fixed damping per call with columns", field="damping")
        levels = tuple(check_number(d, "damping" if len(given) == 1 else f"damping[{k}]", nonnegative=True,
                                    what="a machine damping", unit="N*m*s/rad") for k, d in enumerate(given))
        if sweep:
            strategy = "all-levels"
            damping = list(levels)
        else:
            damping = levels[0]
    else:
        levels = escalation.levels
    output_interval, dt, threshold = _run_quantities(output_interval, dt, threshold)
    _check_laws(cases, parameters)
    force = protocol.normal_force(parameters.normal_force)
    F_peak = float(protocol.ramp.force if protocol.ramp.force is not None else parameters.normal_force)
    sim_kw = dict(dt=dt, output_interval=output_interval, threads=threads, progress=progress)

    # outcome[c][l] = (C_fit, C_ld, f, Cf_fit, Cf_ld, ff, reasons, stuck, status, stop)
    outcome: list[dict] = [dict() for _ in cases]
    batches = []

    timing = {"simulation": 0.0, "estimation": 0.0, "traces": 0.0}

    n_out = output_count(protocol.windows().end, output_interval)
    # small programmes record the trace columns in the main batch (no re-run for the traces)
    # (not when the fused kernel runs: it records the windows' bar angle only)
    fused = _FUSED
    inline = (traces and strategy == "all-levels" and not fused
              and len(cases) * len(levels) * n_out * len(_TRACE_COLUMNS) <= 3e7)

    # members simulated and evaluated together: the recorded bar angle of one block stays
    # under ~250 MB (all of a call's members at the usual samplings; 1 ms sampling of
    # 60,000 engagements would otherwise hold ~2 GB)
    block = max(_BLOCK_MIN, int(_BLOCK_BYTES / (8.0 * n_out)))

    def run(members):
        for s in range(0, len(members), block):
            part = members[s:s + block]
            kw = dict(sim_kw)
            if progress is not None and len(part) < len(members):
                kw["progress"] = lambda done, total, s=s: progress(s + done, len(members))
            t0 = time.perf_counter()
            sims = _simulate(part, cases, levels, parameters, protocol, force,
                             outputs=_TRACE_COLUMNS if inline else ("disc.phi",), fused=fused, **kw)
            t1 = time.perf_counter()
            ev = _evaluate(sims, parameters, protocol, estimator_threads=threads)
            timing["simulation"] += t1 - t0
            timing["estimation"] += time.perf_counter() - t1
            kernel_batches.append(len({id(b) for b, _ in sims}))  # one per friction-law family
            for j, (c, l) in enumerate(part):
                outcome[c][l] = j, ev
            if inline:
                sim_of.update(zip(part, sims))
            del sims
        batches.append(len(members))

    kernel_batches: list = []
    sim_of: dict = {}

    t_sim = time.perf_counter()
    if strategy == "all-levels":
        run([(c, l) for c in range(len(cases)) for l in range(len(levels))])
    pending = [] if sweep else list(range(len(cases)))
    chosen = [None] * len(cases)
    for l in range(len(levels)):
        if strategy == "sequential" and pending:
            run([(c, l) for c in pending])
        still = []
        for c in pending:
            j, ev = outcome[c][l]
            C = ev.lists["C_fit"][j] if estimator == "fit" else ev.lists["C_ld"][j]
            diverged, _ = engagement_diverged(C, ev.stuck[j], ev.status[j])
            if not diverged or l == len(levels) - 1:
                chosen[c] = l
            else:
                still.append(c)
        pending = still
        if not pending:
            break
    t_eval = time.perf_counter()

    # the (case, level) pairs reported: the chosen level of each case, or every case at every level
    members = ([(c, l) for l in range(len(levels)) for c in range(len(cases))] if sweep
               else [(c, chosen[c]) for c in range(len(cases))])
    trace_list = [None] * len(members)
    t_traces = time.perf_counter()
    if traces:
        if inline:
            sims = [sim_of[m] for m in members]
        else:
            # full traces come from the generic kernel (same scheme and step as the fused one)
            sims = _simulate(members, cases, levels, parameters, protocol, force, outputs=_TRACE_COLUMNS,
                             fused=False, **sim_kw)
        windows = protocol.windows()
        for i, ((c, l), (batch, k)) in enumerate(zip(members, sims)):
            j, ev = outcome[c][l]
            res = batch[k]
            trace_list[i] = _results.EngagementTrace(
                material=cases[c].material, condition=cases[c].condition, speed_rpm=cases[c].speed_rpm,
                damping=levels[l], t=res.t, angle=res["disc.phi"], speed=res["disc.w"],
                clutch_torque=res["clutch.tau"], normal_force=res["clutch.F_n"], sliding_speed=res["clutch.v"],
                mode=res["clutch.mode"], windows=windows, coupled_stop=float(ev.coupled_stop[j]))

    timing["traces"] = time.perf_counter() - t_traces
    if columns:
        return _case_columns(chosen, outcome, levels, estimator, cases, parameters, F_peak, threshold)
    results = [_case_result(c, cases[c], l, outcome[c], levels, estimator, damping is not None,
                            parameters, F_peak, threshold, first=l if sweep else 0) for c, l in members]
    from judderlab import __version__

    meta = dict(judderlab=__version__, dt=dt, output_interval=output_interval, strategy=strategy,
                estimator=estimator, levels=list(levels), fixed_damping=damping, batches=batches,
                kernel_batches=sum(kernel_batches), traces_rerun=bool(traces and not inline),
                engagements=int(sum(batches)), seconds_total=time.perf_counter() - t_start,
                seconds_programme=t_eval - t_sim, seconds_simulation=timing["simulation"],
                seconds_estimation=timing["estimation"], seconds_traces=timing["traces"])
    return _results.BenchResult(cases=results, traces=trace_list, parameters=parameters, protocol=protocol,
                       escalation=None if damping is not None else escalation, metadata=meta)


def _case_result(c, case, level, outcome, levels, estimator, fixed, parameters, F_peak, threshold, first=0):
    history = []
    for l in range(first, level + 1):
        j, ev = outcome[l]
        cf, cl = ev.lists["C_fit"][j], ev.lists["C_ld"][j]
        stuck = ev.stuck[j]
        diverged, reason = engagement_diverged(cf if estimator == "fit" else cl, stuck, ev.status[j])
        history.append(_results.LevelOutcome(levels[l], cf, cl, diverged, reason, stuck))
    j, ev = outcome[level]
    L = ev.lists
    last = history[-1]
    C_ld, Cf_ld = L["C_ld"][j], L["Cf_ld"][j]
    C_c = L["C_fit"][j] if estimator == "fit" else C_ld
    C_f = L["Cf_fit"][j] if estimator == "fit" else Cf_ld
    R = -(C_c - C_f)  # r_factor, Eq. (5.8)
    R_ld = -(C_ld - Cf_ld)
    v_op = parameters.mean_radius * case.motor_speed  # operating_sliding_speed at the case's speed
    law = case.friction
    slope = law.gradient if isinstance(law, LinearFriction) else float(law.dmu_dv(v_op))
    R_lin = -parameters.surfaces * F_peak * parameters.mean_radius**2 * slope  # r_factor_linearised
    verdict_text, margin, marginal = verdict(R, threshold)
    notes = []
    if not math.isfinite(C_c):
        notes.append(f"coupled window: {ev.coupled_reason[j]}")
    if not math.isfinite(C_f):
        notes.append(f"free window: {ev.free_reason[j]}")
    flag = ""
    if last.diverged:
        what = (f"diverged at the fixed damping {levels[level]:.3f} N*m*s/rad" if fixed else
                f"did not converge at the design limit ({levels[level]:.3f} N*m*s/rad)")
        if math.isfinite(R):
            flag = f"{what}; R estimated from the growth rate"
        else:
            flag = f"{what}; R not measurable, R > {levels[level]:.3f} N*m*s/rad implied by the divergence"
            if levels[level] >= threshold:
                verdict_text = VERDICT_PRONE
            if not any("caught the motor" in n for n in notes):
                notes.append(last.reason)
    if verdict_text == VERDICT_UNKNOWN and not notes:
        notes.append("R not measurable")
    return _results.CaseResult._from_fields(
        material=case.material, condition=case.condition, speed_rpm=case.speed_rpm, law=_describe(case.friction),
        R=R, R_lin=R_lin, R_logdec=R_ld, C_coupled=C_c, C_free=C_f,
        C_coupled_logdec=C_ld, C_free_logdec=Cf_ld,
        f_coupled=L["f_fit"][j], f_free=L["ff_fit"][j], damping=levels[level],
        level=level + 1 - first, escalations=0 if fixed else level, diverged=last.diverged, converged=not last.diverged,
        stuck=last.stuck is not None, verdict=verdict_text, margin=margin, marginal=marginal, v_op=v_op,
        dmu_dv=slope, estimator=estimator, flag=flag, note="; ".join([n for n in notes if n]) if notes else "",
        history=tuple(history))


def _case_columns(chosen, outcome, levels, estimator, cases, parameters, F_peak, threshold):
    """The fields of :func:`_case_result` a programme keeps, as arrays over the cases (same
    arithmetic, element by element)."""
    n = len(cases)
    groups: dict = {}  # the cases measured in one evaluated block: gathered by index arrays
    for c in range(n):
        j, ev = outcome[c][chosen[c]]
        entry = groups.setdefault(id(ev), (ev, [], []))
        entry[1].append(c)
        entry[2].append(j)
    names = ("C_fit", "C_ld", "Cf_fit", "Cf_ld")
    col = {k: np.full(n, np.nan) for k in names}
    failed = np.zeros(n, dtype=bool)  # stopped or stuck: diverged whatever the damping
    for ev, cs, js in groups.values():
        cs, js = np.array(cs), np.array(js)
        for k in names:
            col[k][cs] = getattr(ev, k)[js]
        failed[cs] = np.array([ev.status[j] != "ok" or ev.stuck[j] is not None for j in js.tolist()], dtype=bool)
    C_c = col["C_fit"] if estimator == "fit" else col["C_ld"]
    C_f = col["Cf_fit"] if estimator == "fit" else col["Cf_ld"]
    R = -(C_c - C_f)  # r_factor, Eq. (5.8)
    R_ld = -(col["C_ld"] - col["Cf_ld"])
    slope = np.array([case.friction.gradient if isinstance(case.friction, LinearFriction) else
                      float(case.friction.dmu_dv(parameters.mean_radius * case.motor_speed)) for case in cases],
                     dtype=float)
    R_lin = -parameters.surfaces * F_peak * parameters.mean_radius**2 * slope  # r_factor_linearised
    diverged = failed | (np.isfinite(C_c) & (C_c < 0))  # engagement_diverged at the chosen level
    level = np.array(chosen, dtype=np.int64)
    damping = np.array(levels, dtype=float)[level]
    finite = np.isfinite(R)
    code = np.where(finite, np.where(R < threshold, 0, 1), -1)  # verdict()
    # not measurable after a divergence at a level at or above the threshold: judder-prone
    code = np.where(~finite & diverged & (damping >= threshold), 1, code)
    return {"R": R, "R_lin": R_lin, "R_logdec": R_ld, "C_coupled": C_c, "C_free": C_f,
            "verdict": code.astype(np.int8), "converged": ~diverged, "level": (level + 1).astype(np.int16),
            "damping": damping}


def _describe(law):
    return _describe_law(law)


def _describe_law(law):  # replaced by judderlab.friction.materials.describe_law on first use
    global _describe_law
    from judderlab.friction.materials import describe_law

    _describe_law = describe_law
    return describe_law(law)
