"""Dynamic friction laws with an internal state: Dahl (thesis Eq. 3.9) and LuGre (Eq. 3.11).

Unlike the static laws mu(v) of :mod:`judderlab.friction.laws`, these carry a state - the
friction force itself (Dahl) or the mean bristle deflection z (LuGre) - that evolves
with the sliding velocity, so they describe presliding displacement, hysteresis and a
smooth stick-slip transition without a switch between modes.

Dahl (Eq. 3.9 in [1], after [2])::

    dF/dt = sigma (1 - F / F_C sgn v)^alpha v                                  (3.9)

LuGre (Eq. 3.11 in [1], after [3])::

    dz/dt = v - sigma0 |v| z / g(v)
    F     = sigma0 z + sigma1 dz/dt + sigma2 v                                 (3.11)
    g(v)  = F_C + (F_S - F_C) exp(-(v / v_s)^2)

with the steady state (dz/dt = 0) ``F_ss(v) = g(v) sgn v + sigma2 v``: the Stribeck
curve, Eq. (3.6). Forces are in N and velocities in m/s as in [3]; for a clutch, divide
by the normal force to read them as friction coefficients.

Friction-coefficient form. For a clutch or brake of the drivetrain engine the same
equations are read per unit normal force, so that F / F_n = mu: ``coulomb`` and
``static`` are the friction coefficients mu_C, mu_S [-], ``sigma0`` is in 1/m,
``sigma1`` and ``sigma2`` in s/m, z stays in m (bristle deflection at the mean radius)
and ``v = r_m w_rel`` [m/s]; Dahl's state is then mu itself. The clutch torque on
node b is ``-i F_n(t) r_m mu(z, v)``.

Solver. A :class:`~judderlab.drivetrain.components.Clutch` or ``Brake`` may carry one
of these laws (:func:`is_dynamic`). Such a clutch has no stick mode: its state (one
ODE state per dynamic clutch, appended to the reference integrator's state vector)
carries stiction, and a network holding one is integrated by the reference integrator
with scipy's implicit Radau method (bristles are stiff: i F_n r_m^2 sigma0 / J is
large); the batched kernel integrates the state with an exponential update per RK4
stage (kernel codes assigned by :mod:`judderlab.friction.registry`, where both laws are
registered at the end of this module; kernel parameters in field order). See docs/engine.md. The standalone solver :func:`simulate_mass_spring` (a mass pulled
through a spring over a surface with this friction, the Canudas de Wit et al. 1995
benchmark, also Radau) stays as an independent check, and :class:`LuGreFriction`
offers its steady-state curve ``mu(v)`` and slope ``dmu_dv(v)`` for the linear
analysis of slow oscillations.

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010, §3.12-§3.15.
[2] P. R. Dahl, "A solid friction model", Aerospace Corp. TOR-0158(3107-18)-1, 1968.
[3] C. Canudas de Wit, H. Olsson, K. J. Åström, P. Lischinsky, "A new model for control
    of systems with friction", IEEE Trans. Automatic Control 40(3), 1995, 419-425.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from judderlab.errors import ModelError

__all__ = [
    "CANUDAS_1995",
    "DahlFriction",
    "LuGreFriction",
    "MassSpringResult",
    "dahl_force_rate",
    "is_dynamic",
    "lugre_bristle_rate",
    "lugre_force",
    "lugre_steady_state",
    "lugre_stribeck_g",
    "simulate_mass_spring",
]


def dahl_force_rate(force, velocity, stiffness, coulomb, exponent=1.0):
    """Dahl's model, Eq. (3.9): dF/dt = sigma (1 - F/F_C sgn v)^alpha v.

    Parameters
    ----------
    force : array_like
        friction force F, |F| <= F_C. [N]
    velocity : array_like
        sliding velocity v. [m/s]
    stiffness : float
        rest stiffness sigma (slope dF/dx at F = 0). [N/m]
    coulomb : float
        Coulomb force F_C > 0. [N]
    exponent : float
        alpha >= 1 (1: the common form). [-]

    Returns
    -------
    ndarray
        dF/dt. [N/s]
    """
    v = np.asarray(velocity, dtype=float)
    base = 1.0 - np.asarray(force, dtype=float) / coulomb * np.sign(v)
    return stiffness * np.sign(base) * np.abs(base) ** exponent * v


def lugre_stribeck_g(velocity, coulomb, static, stribeck_velocity):
    """g(v) = F_C + (F_S - F_C) exp(-(v/v_s)^2) of the LuGre model, Eq. (3.11). [N]"""
    v = np.asarray(velocity, dtype=float)
    return coulomb + (static - coulomb) * np.exp(-((v / stribeck_velocity) ** 2))


def lugre_bristle_rate(z, velocity, sigma0, coulomb, static, stribeck_velocity):
    """dz/dt = v - sigma0 |v| z / g(v), Eq. (3.11). z [m], velocity [m/s] -> [m/s]."""
    v = np.asarray(velocity, dtype=float)
    return v - sigma0 * np.abs(v) * np.asarray(z, dtype=float) / lugre_stribeck_g(v, coulomb, static,
                                                                                stribeck_velocity)


def lugre_force(z, velocity, sigma0, sigma1, sigma2, coulomb, static, stribeck_velocity):
    """F = sigma0 z + sigma1 dz/dt + sigma2 v, Eq. (3.11). [N]"""
    dz = lugre_bristle_rate(z, velocity, sigma0, coulomb, static, stribeck_velocity)
    return sigma0 * np.asarray(z, dtype=float) + sigma1 * dz + sigma2 * np.asarray(velocity, dtype=float)


def lugre_steady_state(velocity, sigma2, coulomb, static, stribeck_velocity):
    """Steady-state LuGre force g(v) sgn v + sigma2 v (dz/dt = 0): the Stribeck curve. [N]"""
    v = np.asarray(velocity, dtype=float)
    return lugre_stribeck_g(v, coulomb, static, stribeck_velocity) * np.sign(v) + sigma2 * v


def is_dynamic(law) -> bool:
    """True for a friction law with an internal state (:class:`LuGreFriction`, :class:`DahlFriction`)."""
    return hasattr(law, "state_rate") and hasattr(law, "n_states")


def _check(name, positive=(), nonnegative=(), **values):
    for key, val in values.items():
        if not (isinstance(val, (int, float)) and math.isfinite(val)):
            raise ModelError(f"expected a finite number, got {val!r}", field=f"{name}.{key}")
        if key in positive and not val > 0:
            raise ModelError(f"expected a value > 0, got {val!r}", field=f"{name}.{key}")
        if key in nonnegative and not val >= 0:
            raise ModelError(f"expected a value >= 0, got {val!r}", field=f"{name}.{key}")


@dataclass(frozen=True)
class DahlFriction:
    """Dahl's law, Eq. (3.9). stiffness sigma [N/m], coulomb F_C [N], exponent alpha [-].

    State: the friction force F [N] (``n_states = 1``). On a drivetrain clutch or brake
    (friction-coefficient form) the state is mu [-], coulomb mu_C [-] and stiffness
    [1/m]: d mu/dt = sigma (1 - mu/mu_C sgn v)^alpha v with v = r_m w_rel.
    """

    stiffness: float
    coulomb: float
    exponent: float = 1.0
    kind = "dahl"
    n_states = 1

    def __post_init__(self):
        _check("dahl", positive=("stiffness", "coulomb"), stiffness=self.stiffness, coulomb=self.coulomb,
               exponent=self.exponent)
        if self.exponent < 1:
            raise ModelError(f"expected an exponent >= 1, got {self.exponent!r}", field="dahl.exponent")

    def state_rate(self, state, velocity):
        """d(state)/dt for state = (F,). [N/s]"""
        return np.atleast_1d(dahl_force_rate(state[0], velocity, self.stiffness, self.coulomb, self.exponent))

    def force(self, state, velocity):
        """Friction force [N] (the state itself)."""
        return float(state[0])

    def steady_state(self, velocity):
        """F_C sgn v: Dahl's steady state is Coulomb friction. [N]"""
        return self.coulomb * np.sign(np.asarray(velocity, dtype=float))

    def mu(self, v):
        """Steady-state curve for v > 0: F_C (Coulomb). [N, or - in friction-coefficient form]"""
        return self.coulomb * np.ones_like(np.asarray(v, dtype=float))

    def dmu_dv(self, v):
        """Slope of the steady-state curve for v > 0: zero. [N s/m]"""
        return np.zeros_like(np.asarray(v, dtype=float))


@dataclass(frozen=True)
class LuGreFriction:
    """The LuGre law, Eq. (3.11); parameters as in :func:`lugre_force` (N, m, s).

    sigma0 bristle stiffness [N/m], sigma1 bristle damping [N s/m], sigma2 viscous
    [N s/m], coulomb F_C and static F_S [N], stribeck_velocity v_s [m/s].
    State: the mean bristle deflection z [m] (``n_states = 1``).

    On a drivetrain clutch or brake the same numbers are read per unit normal force
    (friction-coefficient form): coulomb, static [-], sigma0 [1/m], sigma1, sigma2
    [s/m], z [m] at the mean radius, v = r_m w_rel; mu = sigma0 z + sigma1 dz/dt + sigma2 v.
    """

    sigma0: float
    sigma1: float
    sigma2: float
    coulomb: float
    static: float
    stribeck_velocity: float
    kind = "lugre"
    n_states = 1

    def __post_init__(self):
        _check("lugre", positive=("sigma0", "coulomb", "static", "stribeck_velocity"),
               nonnegative=("sigma1", "sigma2"), sigma0=self.sigma0, sigma1=self.sigma1, sigma2=self.sigma2,
               coulomb=self.coulomb, static=self.static, stribeck_velocity=self.stribeck_velocity)

    def _g(self):
        return {"coulomb": self.coulomb, "static": self.static, "stribeck_velocity": self.stribeck_velocity}

    def state_rate(self, state, velocity):
        """d(state)/dt for state = (z,). [m/s]"""
        return np.atleast_1d(lugre_bristle_rate(state[0], velocity, self.sigma0, **self._g()))

    def force(self, state, velocity):
        """Friction force F [N], Eq. (3.11)."""
        return float(lugre_force(state[0], velocity, self.sigma0, self.sigma1, self.sigma2, **self._g()))

    def steady_state(self, velocity):
        """g(v) sgn v + sigma2 v. [N]"""
        return lugre_steady_state(velocity, self.sigma2, **self._g())

    def mu(self, v):
        """Steady-state curve per unit force scale, for v >= 0 (the static law it reduces to). [N]"""
        return self.steady_state(np.abs(np.asarray(v, dtype=float)))

    def dmu_dv(self, v):
        """Slope of the steady-state curve for v > 0. [N s/m]"""
        v = np.abs(np.asarray(v, dtype=float))
        x = v / self.stribeck_velocity
        return -2.0 * (self.static - self.coulomb) * x * np.exp(-x * x) / self.stribeck_velocity + self.sigma2


def _scatter_lugre(law, d_mu0, d_gradient):
    """Steady state g(v) + sigma2 v: both levels and the viscous term (exact)."""
    if law.sigma2 + d_gradient < 0:
        raise ModelError(f"cannot scatter a LuGre law by a gradient of {d_gradient:g} s/m: its viscous term "
                         f"sigma2 = {law.sigma2:g} s/m would become negative (give it sigma2 >= the scatter)")
    return type(law)(law.sigma0, law.sigma1, law.sigma2 + d_gradient, law.coulomb + d_mu0, law.static + d_mu0,
                     law.stribeck_velocity)


def _scatter_dahl(law, d_mu0, d_gradient):
    """Steady state mu_C: its Coulomb level; no gradient."""
    if d_gradient != 0.0:
        raise ModelError(f"cannot scatter a {type(law).__name__} by a gradient (its steady state is Coulomb)")
    return type(law)(law.stiffness, law.coulomb + d_mu0, law.exponent)


def _register():
    """LuGre and Dahl in the registry, with the keys and units of the friction-coefficient form."""
    from judderlab.friction.registry import Param, register_law

    per_metre = dict(dimension=None, unit="1/m", gt=0)
    register_law(LuGreFriction, dynamic=True, scatter=_scatter_lugre, params=(
        Param("sigma0", doc="bristle stiffness per unit normal force", **per_metre),
        Param("sigma1", "friction_gradient", default=0.0, ge=0, doc="bristle damping"),
        Param("sigma2", "friction_gradient", default=0.0, ge=0, doc="viscous gradient"),
        Param("coulomb", "dimensionless", gt=0, doc="mu_C"),
        Param("static", "dimensionless", gt=0, doc="mu_S"),
        Param("stribeck_velocity", "linear_velocity", gt=0, doc="v_s"),
    ))
    register_law(DahlFriction, dynamic=True, scatter=_scatter_dahl, params=(
        Param("stiffness", doc="rest stiffness per unit normal force", **per_metre),
        Param("coulomb", "dimensionless", gt=0, doc="mu_C"),
        Param("exponent", "dimensionless", default=1.0, ge=1, doc="alpha"),
    ))


#: The Canudas de Wit et al. (1995) stick-slip benchmark: mass 1 kg on a spring k = 2 N/m
#: pulled at 0.1 m/s (thesis §3.15, Fig. 22), with the paper's LuGre parameters.
CANUDAS_1995 = {
    "law": {"sigma0": 1e5, "sigma1": math.sqrt(1e5), "sigma2": 0.4, "coulomb": 1.0, "static": 1.5, "stribeck_velocity": 0.001},
    "mass": 1.0, "stiffness": 2.0, "pull_speed": 0.1,
}


@dataclass(frozen=True)
class MassSpringResult:
    """Time series of :func:`simulate_mass_spring`.

    t [s]; x mass position [m]; v mass velocity [m/s]; force friction force [N];
    spring spring force k (y - x) [N]; state the friction law's state; status "ok" or
    "failed" with ``message``; metadata: version, law, inputs.
    """

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    force: np.ndarray
    spring: np.ndarray
    state: np.ndarray
    status: str
    message: str
    metadata: dict

    def to_frame(self):
        import pandas as pd

        return pd.DataFrame({"t": self.t, "x": self.x, "v": self.v, "friction": self.force,
                             "spring": self.spring})

    def stick_fraction(self, threshold=1e-3, after=0.0):
        """Fraction of the time after ``after`` [s] with |v| < threshold [m/s]. [-]"""
        m = self.t >= after
        return float(np.mean(np.abs(self.v[m]) < threshold))

    def slip_onsets(self, threshold=1e-2):
        """Times [s] at which |v| rises through ``threshold`` [m/s] (start of each slip)."""
        above = np.abs(self.v) >= threshold
        k = np.flatnonzero(~above[:-1] & above[1:]) + 1
        return self.t[k]


def simulate_mass_spring(law, *, mass, stiffness, pull_speed, t_end, output_interval=1e-3,
                         rtol=1e-8, atol=1e-10) -> MassSpringResult:
    """A mass pulled through a spring over a surface with a dynamic friction law.

    m x'' = k (y(t) - x) - F,  y(t) = pull_speed * t,  F and its state from ``law``;
    the mass starts at rest with the spring relaxed and the friction state at zero.

    Parameters
    ----------
    law : LuGreFriction or DahlFriction
    mass : float
        m. [kg]
    stiffness : float
        spring k. [N/m]
    pull_speed : float
        dy/dt of the spring's far end. [m/s]
    t_end, output_interval : float
        simulated time and output spacing. [s]

    Notes
    -----
    LuGre's bristles are stiff (sigma0 |v| / g up to ~1e4 1/s in the benchmark), so the
    solver is scipy's implicit Radau method with tolerances ``rtol``, ``atol``. A solver
    failure is returned as status "failed", never raised.
    """
    from scipy.integrate import solve_ivp

    from judderlab import __version__

    for name, val in (("mass", mass), ("stiffness", stiffness), ("t_end", t_end),
                      ("output_interval", output_interval)):
        if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
            raise ModelError(f"expected a finite value > 0, got {val!r}", field=name)
    if not (isinstance(pull_speed, (int, float)) and math.isfinite(pull_speed)):
        raise ModelError(f"expected a finite speed, got {pull_speed!r}", field="pull_speed")
    if not hasattr(law, "state_rate"):
        raise ModelError(f"not a dynamic friction law: {law!r}", field="law")

    def rhs(t, y):
        x, v, s = y[0], y[1], y[2:]
        f = law.force(s, v)
        return np.concatenate(([v, (stiffness * (pull_speed * t - x) - f) / mass], law.state_rate(s, v)))

    n = math.floor(t_end / output_interval + 1e-9)
    t_eval = np.linspace(0.0, n * output_interval, n + 1)
    y0 = np.zeros(2 + law.n_states)
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), y0, method="Radau", t_eval=t_eval, rtol=rtol, atol=atol)
    y = sol.y
    t = sol.t
    force = np.array([law.force(y[2:, i], y[1, i]) for i in range(t.size)])
    meta = {"judderlab": __version__, "law": {"kind": law.kind, **{k: getattr(law, k) for k in
                                                                  law.__dataclass_fields__}},
            "mass": mass, "stiffness": stiffness, "pull_speed": pull_speed, "t_end": t_end,
            "solver": "scipy Radau", "rtol": rtol, "atol": atol}
    return MassSpringResult(t=t, x=y[0], v=y[1], force=force, spring=stiffness * (pull_speed * t - y[0]),
                            state=y[2:], status="ok" if sol.success else "failed",
                            message="" if sol.success else str(sol.message), metadata=meta)


_register()
