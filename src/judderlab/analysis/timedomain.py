"""Growth rate and amplitude of an oscillation from batched simulations.

The time-domain counterpart of the linear analysis: each batch member is simulated on
the engine's fixed-step kernel and the oscillation of one column (e.g. the bench's bar
angle ``disc.phi``) is cut into whole periods of the expected mode inside a window;
each period's offset (the slipping equilibrium) is removed and its RMS taken. The growth
rate is the least-squares slope of ln(RMS) against time,

    sigma = d ln A / dt  [1/s]                                                 (1)

(for a linear mode A ~ exp(Re(lambda) t), so sigma estimates Re(lambda)), and the
amplitude is sqrt(2) * RMS of the last whole period.

Statuses per member: ``"ok"``; ``"stick-slip"`` when a clutch stuck inside the window
(the linear picture of a slipping clutch no longer holds; sigma is still reported);
``"diverged"`` when the kernel stopped on its speed limit (sigma from the valid part,
+inf if fewer than two periods were valid); ``"tie-up"`` as reported by the kernel.

The judder bench's network (``bench`` map preset) runs on the bench's fused kernel
instead (:func:`fused_plan`): it integrates the same scheme and step, locates the
clutch's sticks and breakaways inside the step as the engine does, and accumulates the
period sums of Eq. (1) per member as it goes, so no (members x samples) series is held
and the results equal the engine path's to round-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from judderlab.errors import ModelError

__all__ = ["GrowthEstimate", "envelope_growth", "fused_plan", "period_samples", "simulate_growth"]


@dataclass(frozen=True)
class GrowthEstimate:
    """Growth rates of a batch. growth [1/s], amplitude [unit of the column], status per member."""

    growth: np.ndarray
    amplitude: np.ndarray
    status: list

    def __len__(self):
        return self.growth.size


def envelope_growth(t, x, period, window, n_valid=None):
    """Eq. (1) for a batch of signals.

    Parameters
    ----------
    t : ndarray (n,)
        uniform sample times. [s]
    x : ndarray (B, n)
        the signals.
    period : float or ndarray (B,)
        period of the oscillation (one segment), one for all or one per member. [s]
    window : (float, float)
        start and end of the analysed part. [s]
    n_valid : ndarray (B,), optional
        samples valid per member (default all).

    Returns
    -------
    growth : ndarray (B,)
        d ln(A)/dt [1/s]; +inf where fewer than two whole periods are valid.
    amplitude : ndarray (B,)
        sqrt(2) * RMS of the last whole valid period, about its mean.
    """
    t = np.asarray(t, dtype=float)
    x = np.atleast_2d(np.asarray(x, dtype=float))
    B, n = x.shape
    dt = float(t[1] - t[0])
    P_all = period_samples(period, dt, B)
    i0 = int(np.searchsorted(t, window[0] - 1e-12))
    i1 = int(np.searchsorted(t, window[1] + 1e-12))
    valid = np.full(B, n) if n_valid is None else np.asarray(n_valid)
    growth = np.full(B, np.inf)
    amplitude = np.full(B, np.inf)
    full = valid >= i1
    groups = []
    for P in np.unique(P_all):
        same = P_all == P
        groups.append((np.flatnonzero(same & full), i1, int(P)))
        groups += [([b], int(valid[b]), int(P)) for b in np.flatnonzero(same & ~full)]
    for members, stop, P in groups:
        if len(members) == 0:
            continue
        nseg = (stop - i0) // P
        if nseg < 2:
            continue
        seg = x[members, i0:i0 + nseg * P].reshape(len(members), nseg, P)
        seg = seg - seg.mean(axis=2, keepdims=True)
        rms = np.sqrt(np.mean(seg * seg, axis=2))
        tc = t[i0] + (np.arange(nseg) + 0.5) * P * dt
        y = np.log(np.maximum(rms, 1e-300))
        tm = tc - tc.mean()
        growth[members] = (y - y.mean(axis=1, keepdims=True)) @ tm / (tm @ tm)
        amplitude[members] = math.sqrt(2.0) * rms[:, -1]
    return growth, amplitude


def period_samples(period, dt, B):
    """Output samples per period of each of B members (Eq. (1)'s segments): round(period / dt).

    period : float or array_like (B,) [s]; dt : the output spacing [s]. Raises ModelError
    (field ``period``) for a non-finite period or one of fewer than 4 samples.
    """
    periods = np.broadcast_to(np.asarray(period, dtype=float), (B,))
    if not np.all(np.isfinite(periods)):
        raise ModelError("expected finite periods", field="period")
    P_all = np.rint(periods / dt).astype(np.int64)
    if np.any(P_all < 4):
        bad = float(periods[np.argmin(P_all)])
        raise ModelError(f"the period {bad:g} s spans fewer than 4 samples of {dt:g} s", field="period")
    return P_all


def simulate_growth(network, parameters, *, column, period, window, t_end=None, dt=None,
                    output_interval=1e-3, clutch=None, speed_limit=1e4, progress=None,
                    fused=True) -> GrowthEstimate:
    """Simulate a batch and estimate each member's growth rate, Eq. (1).

    Parameters
    ----------
    network : Network
        the base network.
    parameters : dict of str -> array_like (B,)
        dotted parameter paths varied over the batch (``simulate_batch``).
    column : str
        the oscillating column, e.g. ``"disc.phi"``.
    period : float or array_like (B,)
        expected period of the oscillation (e.g. 1 / the linear mode's frequency), one
        for all or one per member. [s]
    window : (float, float)
        analysed time window. [s]
    t_end : float, optional
        end time [s]; default the window's end.
    clutch : str, optional
        the clutch whose sticking marks "stick-slip"; default every clutch.
    fused : bool
        allow the fast path (default): the judder bench's network
        (:func:`judderlab.bench.preset.bench_network`) with a static law the bench's fused
        kernel runs (:func:`judderlab.bench.fast.covers`) and its ``disc.phi`` column runs
        there, accumulating the period sums of Eq. (1) per member as it integrates (no
        time series held; :func:`fused_plan`); anything else runs on the engine's kernel
        (``simulate_batch``) and :func:`envelope_growth`. Both integrate the same scheme
        and step and locate the clutch's switches inside the step the same way: the
        results agree to round-off (tests/unit/analysis/test_map_fast.py).
    """
    from judderlab.drivetrain.simulate import simulate_batch

    t_end = window[1] if t_end is None else t_end
    plan = fused_plan(network, parameters, column=column, clutch=clutch, t_end=t_end, dt=dt,
                      output_interval=output_interval) if fused else None
    if plan is not None:
        return _fused_growth(plan, period=period, window=window, speed_limit=speed_limit, progress=progress)
    names = [c.name for c in network.clutches] if clutch is None else [clutch]
    res = simulate_batch(network, parameters, t_end=t_end, output_interval=output_interval, dt=dt,
                         outputs=[column] + [f"{c}.mode" for c in names], energy=False,
                         speed_limit=speed_limit, progress=progress)
    x = res.column(column)
    growth, amplitude = envelope_growth(res.t, x, period, window, res.n_valid)
    i0 = int(np.searchsorted(res.t, window[0] - 1e-12))
    stuck = np.zeros(len(res), dtype=bool)
    for c in names:
        stuck |= np.any(res.column(f"{c}.mode")[:, i0:] == 0, axis=1)
    status = []
    for b, st in enumerate(res.status):
        status.append(st if st != "ok" else ("stick-slip" if stuck[b] else "ok"))
    return GrowthEstimate(growth=growth, amplitude=amplitude, status=status)


# --- the fast path: the bench on its fused kernel ----------------------------------------------

#: The bench network's parameters the fused kernel takes per member (damping of the disc
#: to ground, motor speed, the linear law's two coefficients) ...
_PER_MEMBER = ("brake.damping", "bar.damping", "motor.speed.value", "clutch.friction.mu0", "clutch.friction.gradient")
#: ... and those it takes as one value per lockstep chunk (the members are sorted into
#: chunks of equal values).
_PER_CALL = ("disc.J", "bar.stiffness", "clutch.mean_radius", "clutch.surfaces", "clutch.peak",
             "clutch.normal_force.terms.0.value")


@dataclass(frozen=True)
class FusedPlan:
    """The bench batch as the fused kernel's inputs (:func:`fused_plan`): per member
    ``values`` (path -> (B,)), the base ``network``, its law, its normal-force table and
    the kernel step ``dt`` [s]."""

    network: object
    values: dict
    B: int
    law: object
    force_times: tuple
    force_values: tuple
    product: bool
    t_end: float
    dt: float
    output_interval: float


def fused_plan(network, parameters, *, column, clutch=None, t_end, dt=None, output_interval):
    """The fused-kernel plan of a :func:`simulate_growth` batch, or None where it does not apply.

    It applies to exactly the bench's topology (``motor`` speed source at a constant
    speed --``clutch``--> ``disc`` --``bar``--> ground, ``brake`` on the disc; as
    :func:`judderlab.bench.preset.bench_network` builds it) with a static friction law
    of the fused kernel (:func:`judderlab.bench.fast.covers`), the column ``disc.phi``,
    a normal force that is a table or a constant times a table (the maps' held load),
    parameters among :data:`_PER_MEMBER` and :data:`_PER_CALL` (the law's coefficients
    only for the linear law) and a step that is not set by the stability bound (the
    engine's default step is min(1 ms, output interval, stable step): where the stable
    step is the smaller the engine's kernel runs, so that both use one step).
    """
    from judderlab.bench.fast import covers
    from judderlab.drivetrain.components import Clutch, Damper, Inertia, SpeedSource, SpringDamper
    from judderlab.drivetrain.signals import Constant, Product, Table
    from judderlab.friction.laws import LinearFriction

    comps = getattr(network, "components", None)
    if comps is None or len(comps) != 5 or column != "disc.phi" or clutch not in (None, "clutch"):
        return None
    by = {c.name: c for c in comps}
    kinds = {"motor": SpeedSource, "disc": Inertia, "bar": SpringDamper, "brake": Damper, "clutch": Clutch}
    if set(by) != set(kinds) or any(type(by[k]) is not v for k, v in kinds.items()):
        return None
    motor, bar, brake, cl = by["motor"], by["bar"], by["brake"], by["clutch"]
    if not (motor.node == "motor" and cl.a == "motor" and cl.b == "disc" and brake.node == "disc"
            and bar.a == "disc" and bar.b == "ground" and type(motor.speed) is Constant
            and by["disc"].phi0 == 0.0 and by["disc"].w0 == 0.0 and bar.phi_rel0 == 0.0):
        return None  # the fused kernel starts the disc at rest on the untwisted bar
    law = cl.friction
    if not covers([law]):
        return None
    force = cl.normal_force
    product = type(force) is Product and len(force.terms) == 2 and type(force.terms[0]) is Constant \
        and type(force.terms[1]) is Table
    if not (product or type(force) is Table):
        return None
    table = force.terms[1] if product else force
    params = dict(parameters or {})
    allowed = set(_PER_MEMBER if type(law) is LinearFriction else _PER_MEMBER[:3]) | set(_PER_CALL[:5])
    if product:
        allowed.add(_PER_CALL[5])
    if not set(params) <= allowed:
        return None
    from judderlab.drivetrain.network import get_parameter
    from judderlab.drivetrain.simulate import _check_times, _check_work, _validate_values

    _check_times(t_end, output_interval)
    values = {k: np.atleast_1d(np.asarray(v, dtype=float)).ravel() for k, v in params.items()}
    sizes = {v.size for v in values.values()}
    if len(sizes) > 1:
        raise ModelError(f"parameter arrays must have one length, got {sorted(sizes)}", field="parameters")
    B = sizes.pop() if sizes else 1
    for name in values:
        get_parameter(network, name)
    if values:
        _validate_values(network, values)  # the engine's checks and messages
    base = {k: float(get_parameter(network, k)) for k in (*_PER_MEMBER[:3], *_PER_CALL[:5])}
    if type(law) is LinearFriction:
        base.update({"clutch.friction.mu0": float(law.mu0), "clutch.friction.gradient": float(law.gradient)})
    if product:
        base[_PER_CALL[5]] = float(force.terms[0].value)
    full = {k: (values[k] if k in values else np.full(B, v)) for k, v in base.items()}
    if dt is None:
        # the engine's default: min(1 ms, output interval, the stable step 1 / max(omega, C / J))
        J, K = full["disc.J"], full["bar.stiffness"]
        c = full["brake.damping"] + full["bar.damping"]
        fastest = float(np.max(np.maximum(np.sqrt(np.clip(K, 0.0, None) / J), c / J)))
        dt = min(1e-3, output_interval)
        if fastest > 0 and not 1.0 / fastest > dt * (1.0 + 1e-6):
            return None  # the stable step sets the engine's step: let the engine choose it
    elif not (math.isfinite(dt) and dt > 0):
        return None  # the engine reports the bad step
    # the engine's bound on the work (state-steps; nothing is recorded here)
    _check_work(None, None, t_end=t_end, output_interval=output_interval, dt=dt, max_work=None, members=B, states=2,
                columns=0)
    return FusedPlan(network=network, values=full, B=B, law=law, force_times=tuple(table.times),
                     force_values=tuple(table.values), product=product, t_end=float(t_end), dt=float(dt),
                     output_interval=float(output_interval))


def _fused_growth(plan: FusedPlan, *, period, window, speed_limit, progress) -> GrowthEstimate:
    """:func:`simulate_growth` on the bench's fused kernel (its growth mode), in one launch
    (members of equal per-call parameters share lockstep chunks)."""
    from judderlab.bench.fast import simulate_growth_arrays
    from judderlab.friction.laws import LinearFriction

    v, B = plan.values, plan.B
    P = period_samples(period, plan.output_interval, B)
    code, pars = plan.law._compiled()
    n_lp = int(pars[0]) if any(p.sequence for p in _spec_params(plan.law)) else 0
    if type(plan.law) is LinearFriction:
        lp = np.stack([v["clutch.friction.mu0"], v["clutch.friction.gradient"]])
    else:
        lp = np.repeat(np.asarray(pars, dtype=float)[:, None], B, axis=1)
    damping = v["brake.damping"] + v["bar.damping"] if np.any(v["bar.damping"] != 0) else v["brake.damping"]
    res = simulate_growth_arrays(
        code, n_lp, lp, v["motor.speed.value"], damping, inertia=v["disc.J"], stiffness=v["bar.stiffness"],
        irm=v["clutch.surfaces"] * v["clutch.mean_radius"], mean_radius=v["clutch.mean_radius"],
        peak=v["clutch.peak"], force_times=plan.force_times, force_values=plan.force_values,
        force_scale=v[_PER_CALL[5]] if plan.product else 1.0, t_end=plan.t_end, dt=plan.dt,
        output_interval=plan.output_interval, window=window, period_samples=P, speed_limit=speed_limit,
        progress=progress)
    growth, amplitude, stuck, status = res.growth, res.amplitude, res.stuck, res.status
    names = {0: "ok", 1: "diverged"}
    out = [("stick-slip" if s else "ok") if c == 0 else names[int(c)] for c, s in zip(status.tolist(), stuck.tolist())]
    return GrowthEstimate(growth=growth, amplitude=amplitude, status=out)


def _spec_params(law):
    from judderlab.friction.registry import spec_of

    return spec_of(law, exact=True).params
