"""Synthetic wear-dynamometer records with known friction laws (thesis §5.3).

Each engagement is simulated on the engine (:func:`~judderlab.dyno.preset.dyno_network`):
the clutch closes with a normal-force ramp, the motor at its prescribed speed drags the
flywheel from rest to lock-up, the clutch then stays closed for ``hold`` seconds, opens,
and the dynamometer brakes the flywheel back to rest (a linear run-down over
``brake_time``, clutch open, no torque) before a ``rest`` pause and the next closing.

The recorded torque is the engine's clutch torque on the flywheel (``clutch.tau``) plus
seeded white noise; speeds may be quantised like a pick-up; the normal force is the
engine's ``clutch.F_n``; the temperature is a lumped pressure-plate model (below).
Everything is sampled at ``sample_rate`` (50 Hz like the KDK24, thesis §5.3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from judderlab.dyno.preset import DynoParameters, dyno_network
from judderlab.errors import ModelError
from judderlab.validate import check_number
from judderlab.friction.laws import LinearFriction, PolynomialFriction

__all__ = ["EngagementTruth", "SyntheticRecord", "synthesize_engagements"]


@dataclass(frozen=True)
class EngagementTruth:
    """What the synthesiser used for one engagement.

    Attributes
    ----------
    start_time : float
        closing time (normal force starts rising). [s]
    lock_time : float or None
        synchronisation time from the engine's stick event; None if the record was cut
        before it. [s]
    friction : LinearFriction or PolynomialFriction
        the law of this engagement (after scatter).
    normal_force : float
        clamp load after the ramp. [N]
    dissipated_energy : float
        clutch dissipation from the engine's energy balance (whole engagement). [J]
    """

    start_time: float
    lock_time: float | None
    friction: object
    normal_force: float
    dissipated_energy: float


@dataclass(frozen=True)
class SyntheticRecord:
    """A synthetic record: 1-D arrays of one length (n samples) and the truth.

    Attributes
    ----------
    time : ndarray (n,)  [s]
    motor_speed : ndarray (n,)  [rad/s]
    disc_speed : ndarray (n,)  flywheel (clutch disc side) speed. [rad/s]
    torque : ndarray (n,)  clutch torque on the flywheel, with noise. [N*m]
    normal_force : ndarray (n,)  clamp load (0 while open). [N]
    temperature : ndarray (n,)  pressure-plate temperature. [degC]
    truth : tuple of EngagementTruth
    parameters : DynoParameters
    cut : bool
        True when the record ends during the last engagement's slip.
    """

    time: np.ndarray
    motor_speed: np.ndarray
    disc_speed: np.ndarray
    torque: np.ndarray
    normal_force: np.ndarray
    temperature: np.ndarray
    truth: tuple
    parameters: DynoParameters
    cut: bool = False
    metadata: dict = field(default_factory=dict)


def _coefficients(law) -> np.ndarray:
    if isinstance(law, LinearFriction):
        return np.array([law.mu0, law.gradient], dtype=float)
    if isinstance(law, PolynomialFriction):
        return np.array(law.coefficients, dtype=float)
    raise ModelError(f"coefficient scatter needs a LinearFriction or PolynomialFriction, got "
                     f"{type(law).__name__}", field="friction")


def _law_like(template, coefficients):
    if isinstance(template, LinearFriction):
        return LinearFriction(float(coefficients[0]), float(coefficients[1]))
    return PolynomialFriction(tuple(float(c) for c in coefficients))


def synthesize_engagements(
    friction,
    n_engagements: int,
    *,
    parameters: DynoParameters | None = None,
    seed: int | None = 0,
    sample_rate: float = 50.0,
    mu0_scatter: float = 0.0,
    gradient_scatter: float = 0.0,
    normal_force_scatter: float = 0.0,
    torque_noise: float = 0.0,
    speed_resolution: float = 0.0,
    hold: float = 0.5,
    brake_time: float = 2.0,
    rest: float = 0.5,
    start_temperature: float = 60.0,
    ambient_temperature: float = 25.0,
    heat_capacity: float = 4000.0,
    cooling_time: float = 600.0,
    cut_last: bool = False,
) -> SyntheticRecord:
    """Simulate ``n_engagements`` dynamometer engagements with known friction laws.

    Parameters
    ----------
    friction : FrictionLaw, or a sequence of them
        the law of every engagement, or one law per engagement. ``mu0_scatter`` and
        ``gradient_scatter`` need LinearFriction or PolynomialFriction; other laws
        (Stribeck, table) are used as given.
    n_engagements : int
        number of engagements (>= 1).
    parameters : DynoParameters, optional
        the KDK24 defaults if omitted.
    seed : int or None
        seed of ``numpy.random.default_rng`` for all scatter and noise.
    sample_rate : float
        samples per second of the record. [Hz] (50, the KDK24's)
    mu0_scatter : float
        standard deviation of a per-engagement offset added to mu0 (the constant
        coefficient). [-]
    gradient_scatter : float
        standard deviation of a per-engagement offset added to the gradient (the linear
        coefficient). [s/m]
    normal_force_scatter : float
        standard deviation of the per-engagement clamp load around
        ``parameters.normal_force``. [N]
    torque_noise : float
        standard deviation of white torque-sensor noise as a fraction of the nominal
        clamp torque i * F_n * r_m * mu(0) of the first law. [-] (0.02 = 2 %)
    speed_resolution : float
        quantisation step of both speed channels (0: none). [rad/s]
    hold, brake_time, rest : float
        closed after lock-up, flywheel run-down with the clutch open, pause. [s]
    start_temperature, ambient_temperature : float
        pressure-plate temperature at the first closing and of the surroundings. [degC]
    heat_capacity : float
        lumped heat capacity of the pressure plate: an engagement raises the
        temperature by its dissipated energy / heat_capacity, in step with the
        dissipation. [J/K] (4000: about 9 kg of cast iron, ~6 K per 25 kJ engagement)
    cooling_time : float
        time constant of Newtonian cooling towards ambient. [s]
    cut_last : bool
        end the record half-way through the last engagement's slip (a cut recording).

    Returns
    -------
    SyntheticRecord
        arrays and truth; time starts at 0 with the first closing.
    """
    p = DynoParameters() if parameters is None else parameters
    n = int(n_engagements)
    if n < 1:
        raise ModelError(f"expected at least one engagement, got {n_engagements!r}", field="n_engagements")
    check_number(sample_rate, "sample_rate", positive=True, what="a sample rate", unit="Hz")
    laws = list(friction) if isinstance(friction, (list, tuple)) else [friction] * n
    if len(laws) != n:
        raise ModelError(f"got {len(laws)} friction laws for {n} engagements", field="friction")
    rng = np.random.default_rng(seed)
    dt = 1.0 / sample_rate

    # per-engagement laws and loads (the draws happen in a fixed order for reproducibility)
    d_mu0 = rng.normal(0.0, mu0_scatter, n) if mu0_scatter > 0 else np.zeros(n)
    d_grad = rng.normal(0.0, gradient_scatter, n) if gradient_scatter > 0 else np.zeros(n)
    forces = p.normal_force + (rng.normal(0.0, normal_force_scatter, n) if normal_force_scatter > 0 else 0.0)
    forces = np.broadcast_to(forces, (n,)).astype(float)
    if np.any(forces <= 0):
        raise ModelError("normal-force scatter gave a clamp load <= 0 N", field="normal_force_scatter")
    true_laws = []
    for k, law in enumerate(laws):
        if not isinstance(law, (LinearFriction, PolynomialFriction)):
            if hasattr(law, "mu") and hasattr(law, "_compiled") and d_mu0[k] == 0 and d_grad[k] == 0:
                true_laws.append(law)  # any engine law, used as given (no coefficient scatter)
                continue
        c = _coefficients(law).copy()
        c[0] += d_mu0[k]
        if c.size > 1:
            c[1] += d_grad[k]
        elif d_grad[k] != 0:
            c = np.append(c, d_grad[k])
        true_laws.append(_law_like(law, c))

    # one simulation length for all: slip time bounded with the smallest mu over the slip
    v_max = p.mean_radius * p.motor_speed
    vv = np.linspace(0.0, v_max, 201)
    mu_min = min(float(np.min(law.mu(vv))) for law in true_laws)
    if mu_min <= 0:
        raise ModelError(f"a friction law falls to mu = {mu_min:.3g} <= 0 within 0..{v_max:.3g} m/s",
                         field="friction")
    t_slip = p.inertia * p.motor_speed / (p.surfaces * forces.min() * p.mean_radius * mu_min)
    t_sim = dt * math.ceil((p.ramp_duration + 1.1 * t_slip + hold) / dt)

    from judderlab.drivetrain import simulate_batch

    nets = [dyno_network(true_laws[k], p.with_(normal_force=float(forces[k]))) for k in range(n)]
    cols = ["flywheel.w", "clutch.tau", "clutch.F_n"]
    # members of one topology (law kind and coefficient count) are simulated together
    groups: dict = {}
    for k, law in enumerate(true_laws):
        groups.setdefault((type(law).__name__, len(law._compiled()[1])), []).append(k)
    sims = [None] * n
    for members in groups.values():
        res = simulate_batch([nets[k] for k in members], t_end=t_sim, output_interval=dt, outputs=cols)
        # each column once for the whole group (a row per member view of it, not a copy per member)
        w_all, tau_all, fn_all = (res.column(c) for c in cols)
        dissipated = res.dissipated
        for j, k in enumerate(members):
            if res.status[j] != "ok":
                raise ModelError(f"engagement {k}: simulation failed: {res.messages[j]}", field="friction")
            lock = [e.time for e in res.events[j] if e.kind == "stick"]
            sims[k] = (w_all[j], tau_all[j], fn_all[j], lock[0] if lock else None, float(dissipated[j, 0]))
    n_sim = sims[0][0].size

    n_brake = max(1, int(round(brake_time / dt)))
    n_rest = max(1, int(round(rest / dt)))
    w_m = float(p.motor_speed)
    disc, torque, force, energy_rate, truths = [], [], [], [], []
    t0 = 0.0
    for k in range(n):
        w, tau, fn, t_lock, e_diss = sims[k]
        slip_power = tau * np.abs(w_m - w)  # [W], for the temperature model
        last = k == n - 1
        if last and cut_last:
            if t_lock is None:
                raise ModelError("cannot cut an engagement that never locks", field="cut_last")
            m = int((p.ramp_duration + t_lock) / 2.0 / dt)  # half-way through the slip
            w, tau, fn, slip_power = w[:m], tau[:m], fn[:m], slip_power[:m]
        disc.append(w)
        torque.append(tau)
        force.append(fn)
        energy_rate.append(slip_power)
        truths.append(EngagementTruth(t0, None if (last and cut_last) or t_lock is None else t0 + t_lock,
                                      true_laws[k], float(forces[k]), e_diss))
        if not (last and cut_last):
            w_end = w[-1]
            run_down = w_end * (1.0 - np.arange(1, n_brake + 1) / n_brake)
            gap = np.concatenate([run_down, np.zeros(n_rest)])
            disc.append(gap)
            torque.append(np.zeros(gap.size))
            force.append(np.zeros(gap.size))
            energy_rate.append(np.zeros(gap.size))
        t0 += (n_sim + n_brake + n_rest) * dt

    disc_speed = np.concatenate(disc)
    m_total = disc_speed.size
    time = np.arange(m_total) * dt
    motor_speed = np.full(m_total, w_m)
    clean_torque = np.concatenate(torque)
    normal_force = np.concatenate(force)
    power = np.concatenate(energy_rate)

    # lumped pressure-plate temperature: C dT/dt = P - C (T - T_amb) / tau_cool (explicit, exact decay)
    temperature = np.empty(m_total)
    temp = float(start_temperature)
    decay = math.exp(-dt / cooling_time)
    for j in range(m_total):
        temperature[j] = temp
        temp = ambient_temperature + (temp - ambient_temperature) * decay + power[j] * dt / heat_capacity

    sigma = torque_noise * p.surfaces * p.normal_force * p.mean_radius * float(true_laws[0].mu(0.0))
    torque_out = clean_torque + (rng.normal(0.0, sigma, m_total) if sigma > 0 else 0.0)
    if speed_resolution > 0:
        motor_speed = np.round(motor_speed / speed_resolution) * speed_resolution
        disc_speed = np.round(disc_speed / speed_resolution) * speed_resolution
    return SyntheticRecord(time, motor_speed, disc_speed, torque_out, normal_force, temperature,
                           tuple(truths), p, bool(cut_last),
                           dict(sample_rate=sample_rate, seed=seed, torque_noise_std=sigma,
                                engagement_duration=t_sim))
