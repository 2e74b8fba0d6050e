"""The programme's time line: temperatures, facing states and friction laws per engagement.

The thermal model is cheap and exact in closed form (:mod:`judderlab.thermal.lumped`),
so the whole programme's temperature history is advanced first, engagement by
engagement, in time order; the engagements are then simulated in batches on the bench
kernel (:mod:`judderlab.programme.runner`). Each engagement uses the temperature state at
its own index.

The energy an engagement dissipates is taken in closed form from its own friction law
(after the temperature map, the facing state and its scatter):

    E = i mu(v_op) v_op int F_n dt  -  (i F_n r_m mu(v_op))^2 / (2 K),   v_op = r_m w_motor,   (1)

int F_n dt = F_n (t_ramp / 2 + t_slip + t_open / 2) over the protocol's force profile
(2.155 s x 1800 N by default): the clutch's sliding work i F_n mu v with the disc at
rest, less the work the clutch torque does on the disc as it winds the bar up to its
equilibrium angle theta_eq = i F_n r_m mu / K (that energy leaves through the brake in the
ring-down, not as friction heat; ~80 J of 6-23 kJ). The disc's oscillation about
theta_eq averages out for a linear law; for a curved mu(v) the second-order average of mu
over the swing is neglected. ``tests/unit/programme/test_schedule.py`` checks (1) against
the engine's integrated clutch energy (within 0.1 %). This is the one approximation of the
coupling: the temperature history is computed from (1) before the batch runs, instead of
from each simulated engagement's own energy integral.

Thermostat of a stage (target T*, band +-tol, pause p between engagements, cycle
c = protocol length + p):

* before each measured engagement, while the plate is below T* - tol, an unmeasured
  warm-up slip (same speed, the facing's mean law, no scatter) heats it, then a cycle of
  cooling; a ModelError is raised when the target cannot be reached at that pause (the
  periodic steady state, :func:`judderlab.thermal.steady_cycle_temperature`, stays below);
* above T* + tol the bench waits until the plate has cooled to T* (closed form), so
  engagements start between T* - tol and T* + tol;
* the measured engagement heats both bodies (plate share / flywheel share of E), then a
  cycle of cooling follows; after the stage, ``cool_to`` and ``cool_for`` idle the bench.

Scatter: per stage, one ``numpy.random.Generator`` seeded by the stage's child of
``SeedSequence(seed).spawn(n_stages)`` draws (n, 2) standard normals, scaled by the
programme's standard deviations (mu0, gradient). The draws depend only on the seed and
the stage sizes, never on how the engagements are later cut into tasks.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

from judderlab.errors import ModelError
from judderlab.friction.registry import scatter_law as _scatter
from judderlab.friction.thermal_map import STATE_MAP
from judderlab.thermal.lumped import cooling_time, steady_cycle_temperature

__all__ = ["Schedule", "engagement_energy", "force_impulse", "plan_programme", "scatter_law", "stage_rngs"]


def force_impulse(protocol, normal_force: float) -> float:
    """int F_n dt of one engagement: F_n (t_ramp / 2 + t_slip + t_open / 2). [N*s]"""
    w = protocol.windows()
    peak = float(protocol.ramp.force if protocol.ramp.force is not None else normal_force)
    return peak * (0.5 * w.slip_start + (w.open_start - w.slip_start) + 0.5 * (w.open_end - w.open_start))


def engagement_energy(mu, sliding_speed, impulse, surfaces, *, normal_force=0.0, mean_radius=0.0, stiffness=math.inf):
    """Friction energy of one engagement, Eq. (1) of the module docstring. [J]

    Parameters
    ----------
    mu : array_like
        friction coefficient at the operating sliding speed. [-]
    sliding_speed : array_like
        v_op = r_m w_motor. [m/s]
    impulse : float
        int F_n dt. [N*s]
    surfaces : int
        friction surfaces i.
    normal_force, mean_radius, stiffness : float, optional
        F_n [N], r_m [m] and the bar's K [N*m/rad] for the wind-up term (left out by
        default).
    """
    mu = np.asarray(mu, dtype=float)
    wind_up = (surfaces * normal_force * mean_radius * mu) ** 2 / (2.0 * stiffness)
    return surfaces * mu * np.asarray(sliding_speed, dtype=float) * impulse - wind_up


def stage_rngs(seed: int, n_stages: int) -> list:
    """One numpy Generator per stage from SeedSequence(seed).spawn(n_stages)."""
    from judderlab.scaleout.backend import chunk_seeds

    return [np.random.default_rng(s) for s in chunk_seeds(seed, n_stages)]


def scatter_law(law, d_mu0: float, d_gradient: float):
    """The law plus d_mu0 + d_gradient * v (the per-engagement scatter).

    Each registered law declares its scatter (:func:`judderlab.friction.registry.scatter_law`):
    linear: mu0 and gradient; polynomial: c0 and c1; Stribeck and LuGre: both levels and
    the viscous term (exact for LuGre's steady state); Dahl: its Coulomb level (no
    gradient); table: every node value (exact: the table is linear between nodes).
    """
    return _scatter(law, d_mu0, d_gradient)


@dataclass
class Schedule:
    """Per-engagement inputs of a programme (arrays of length n, time order).

    stage : int stage index; speed [rad/s]; time: programme clock at the engagement's
    start [s]; plate, flywheel: temperatures at its start [degC]; peak: highest plate
    temperature reached so far [degC]; applies: index of the after-cooling law in force,
    or -1 (the temperature map); d_mu0 [-], d_gradient [s/m]: the scatter; mu_op: its
    friction coefficient at v_op [-]; energy [J]. Per stage: warmups (unmeasured slips),
    wait [s] (thermostat waits), start/end [s] of the stage on the programme clock.
    """

    stage: np.ndarray
    speed: np.ndarray
    time: np.ndarray
    plate: np.ndarray
    flywheel: np.ndarray
    peak: np.ndarray
    applies: np.ndarray
    d_mu0: np.ndarray
    d_gradient: np.ndarray
    mu_op: np.ndarray
    energy: np.ndarray
    warmups: list = field(default_factory=list)
    wait: list = field(default_factory=list)
    start: list = field(default_factory=list)
    end: list = field(default_factory=list)

    def __len__(self):
        return int(self.stage.size)


def _interp(ts, values, T):
    """Piecewise-linear in T, held constant outside (the map's rule at one speed)."""
    if T <= ts[0]:
        return values[0]
    if T >= ts[-1]:
        return values[-1]
    k = bisect.bisect_right(ts, T) - 1
    w = (T - ts[k]) / (ts[k + 1] - ts[k])
    return (1.0 - w) * values[k] + w * values[k + 1]


_MAX_WARMUPS = 1_000_000  # warm-up slips of one stage before it is called unreachable (about 1 s of loop)


def plan_programme(fmap, programme, thermal, parameters, protocol) -> Schedule:
    """Advance the temperatures and facing states through the whole programme.

    Parameters
    ----------
    fmap : FrictionMap
    programme : Programme
    thermal : ClutchThermal
    parameters : BenchParameters
    protocol : EngagementProtocol

    Returns
    -------
    Schedule
    """
    n = programme.engagements
    out = {k: np.empty(n) for k in ("speed", "time", "plate", "flywheel", "peak", "d_mu0", "d_gradient",
                                     "mu_op", "energy")}
    stage_of = np.empty(n, dtype=np.int32)  # small integers: a long programme's arrays stay small
    applies = np.empty(n, dtype=np.int16)
    impulse = force_impulse(protocol, parameters.normal_force)
    torque_per_mu = parameters.surfaces * parameters.normal_force * parameters.mean_radius  # i F_n r_m [N*m]
    two_k = 2.0 * parameters.stiffness
    i_surf = parameters.surfaces
    length = protocol.windows().end
    Ta = thermal.ambient
    Cp, Cf, share = thermal.plate_capacity, thermal.flywheel_capacity, thermal.plate_share
    tau_p, tau_f = thermal.plate_time_constant, thermal.flywheel_time_constant
    X = [x - fmap.stress_margin for x in fmap.stress_temperatures.tolist()]
    cooled_below = fmap.cooled_below
    ts = list(fmap.temperatures)

    T0 = programme.facing.initial_temperature
    plate = flywheel = Ta if T0 is None else float(T0)
    clock = 0.0
    peak = plate
    rngs = stage_rngs(programme.seed, len(programme.stages))
    sched = Schedule(stage_of, out["speed"], out["time"], out["plate"], out["flywheel"], out["peak"], applies,
                     out["d_mu0"], out["d_gradient"], out["mu_op"], out["energy"])

    def level_of(pk):
        return bisect.bisect_right(X, pk) - 1  # highest X - margin <= peak, or -1

    def mean_mu(T, pk, mu_map, mu_ac):
        """mu(v_op) of the facing's mean law at plate temperature T after the peak pk, and its state."""
        lvl = level_of(pk)
        if lvl >= 0 and T < cooled_below:
            return mu_ac[lvl], lvl
        return _interp(ts, mu_map, T), STATE_MAP

    def energy(mu):
        """Eq. (1) at the current stage's v_op: engagement_energy with the wind-up term, on scalars. [J]"""
        return i_surf * mu * v_op * impulse - (torque_per_mu * mu) ** 2 / two_k

    from judderlab.programme._plan_kernel import PLAN_BELOW_AMBIENT, PLAN_NO_WARMUP, _jl_plan_stage

    j = 0
    X_arr, ts_arr = np.asarray(X, dtype=float), np.asarray(ts, dtype=float)
    for s, stage in enumerate(programme.stages):
        v_op = parameters.mean_radius * stage.speed
        mu_map = [float(law.mu(v_op)) for law in fmap.laws]
        mu_ac = [float(law.mu(v_op)) for _, _, law in fmap.after_cooling]
        for name, mu in [*zip(fmap.names, mu_map), *zip([c[1] for c in fmap.after_cooling], mu_ac)]:
            if not mu > 0:  # the warm-up would never heat the plate
                raise ModelError(f"the law of condition {name} gives mu({v_op:.3g} m/s) = {mu:.3g} at the "
                                 f"{stage.speed_rpm:g} rpm of stage {stage.name!r}; a friction coefficient must "
                                 "stay > 0", field=f"conditions.{name}")
        z = rngs[s].standard_normal((stage.engagements, 2))
        d0 = programme.scatter.mu0 * z[:, 0]
        dg = programme.scatter.gradient * z[:, 1]
        cycle = length + stage.pause
        qp, qf = math.exp(-cycle / tau_p), math.exp(-cycle / tau_f)
        lo, hi = stage.temperature - stage.tolerance, stage.temperature + stage.tolerance
        start = clock

        # is the band reachable at this pause? periodic steady state with the law at the target
        mu_target, _ = mean_mu(lo, max(peak, lo), mu_map, mu_ac)
        rise = share * energy(mu_target) / Cp
        steady = steady_cycle_temperature(rise, Ta, cycle, tau_p)
        if plate < lo and steady < lo:
            raise ModelError(f"stage {stage.name!r}: the target {stage.temperature:g} degC cannot be reached at "
                             f"{stage.speed_rpm:g} rpm with a pause of {stage.pause:g} s (the plate settles at "
                             f"{steady:.0f} degC); shorten the pause", file=programme.file, field=f"stages[{s}]")
        # the stage's engagements, compiled: mean_mu and energy inlined, the same operations
        # in the same order (the bits of the element-wise version; tests/unit/programme/
        # test_schedule.py and test_plan_kernel.py)
        j1 = j + stage.engagements
        st = np.array([plate, flywheel, peak, clock, 0.0, 0.0])
        code, _ = _jl_plan_stage(
            st, lo, hi, float(stage.temperature), Ta, cycle, qp, qf, tau_p, tau_f, share, Cp, Cf, float(i_surf),
            v_op, impulse, torque_per_mu, two_k, X_arr, cooled_below, ts_arr, np.asarray(mu_map, dtype=float),
            np.asarray(mu_ac, dtype=float), STATE_MAP, d0, dg, float(stage.speed), _MAX_WARMUPS,
            out["speed"][j:j1], out["time"][j:j1], out["plate"][j:j1], out["flywheel"][j:j1], out["peak"][j:j1],
            out["mu_op"][j:j1], out["energy"][j:j1], applies[j:j1])
        plate, flywheel, peak, clock = float(st[0]), float(st[1]), float(st[2]), float(st[3])
        warm, wait = int(st[4]), float(st[5])
        if code == PLAN_NO_WARMUP:
            raise ModelError(f"stage {stage.name!r}: the plate does not warm up to {lo:g} degC (stuck at "
                             f"{plate:.0f} degC after {warm} warm-up slips at {stage.speed_rpm:g} rpm)",
                             file=programme.file, field=f"stages[{s}]")
        if code == PLAN_BELOW_AMBIENT:
            raise ModelError(f"stage {stage.name!r}: the target {stage.temperature:g} degC is not above the "
                             f"ambient {Ta:g} degC (never reached by cooling)", file=programme.file,
                             field=f"stages[{s}].temperature")
        out["d_mu0"][j:j1] = d0
        out["d_gradient"][j:j1] = dg
        stage_of[j:j1] = s
        j = j1
        if stage.cool_to is not None and plate > stage.cool_to:
            if stage.cool_to <= Ta:
                raise ModelError(f"cool_to {stage.cool_to:g} degC is not above the ambient {Ta:g} degC (never "
                                 f"reached)", file=programme.file, field=f"stages[{s}].cool_to")
            w = cooling_time(plate, stage.cool_to, Ta, tau_p)
            plate = stage.cool_to
            flywheel = Ta + (flywheel - Ta) * math.exp(-w / tau_f)
            clock += w
        if stage.cool_for > 0:
            plate = Ta + (plate - Ta) * math.exp(-stage.cool_for / tau_p)
            flywheel = Ta + (flywheel - Ta) * math.exp(-stage.cool_for / tau_f)
            clock += stage.cool_for
        sched.warmups.append(warm)
        sched.wait.append(wait)
        sched.start.append(start)
        sched.end.append(clock)
    return sched
