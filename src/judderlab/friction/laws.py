"""Friction-coefficient laws mu(v) of the sliding speed.

``v`` is the sliding speed at the mean friction radius, v = r_m * |w_rel| [m/s] (thesis §5.3 and
docs/thesis.md, Maucher's driveline); every law is defined for v >= 0 and gives the friction
coefficient [-] and its gradient dmu/dv [s/m].

Plain functions work on scalars and arrays alike; the frozen dataclasses hold a law's
parameters (keys equal the functions' keyword arguments). Each law is registered at the
end of this module (:func:`judderlab.friction.registry.register_law`): its parameters
with their units and defaults, and its kernel evaluation ``_kernel_<name>(p, v)`` of the
kernel parameter vector p, from which the registry derives the file schema, the text
form, the kernel code and the kernels' dispatch.

References
----------
[1] I. R. S. Gregori, "Estudo da influência do material de atrito dos discos de
    embreagem sobre o fenômeno de trepidação (judder) em veículos", MSc thesis,
    FEI, 2010.
[2] B. Armstrong-Hélouvry, P. Dupont, C. Canudas de Wit, "A survey of models, analysis
    tools and compensation methods for the control of machines with friction",
    Automatica 30 (1994).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Union

import numpy as np

__all__ = [
    "friction_linear",
    "friction_polynomial",
    "friction_stribeck",
    "friction_table",
    "LinearFriction",
    "PolynomialFriction",
    "StribeckFriction",
    "TableFriction",
    "FrictionLaw",
]


def friction_linear(v, mu0, gradient):
    """Coulomb + viscous law mu = mu0 + gradient * v.

    Parameters
    ----------
    v : array_like
        sliding speed at the mean radius. [m/s]
    mu0 : float
        friction coefficient at zero sliding speed. [-]
    gradient : float
        friction gradient mu' = dmu/dv. [s/m]

    Returns
    -------
    mu, dmu_dv : ndarray
        friction coefficient [-] and its gradient [s/m].

    Notes
    -----
    The law the thesis found best for organic facings, e.g. mu = 0.418 + 0.013 v,
    and the gradient definition mu' = (mu2 - mu1)/(v2 - v1), Eq. (4.1) in [1].
    """
    v = np.asarray(v, dtype=float)
    return mu0 + gradient * v, np.full_like(v, gradient)


def friction_polynomial(v, coefficients):
    """Polynomial law mu = sum_k coefficients[k] * v**k.

    Parameters
    ----------
    v : array_like
        sliding speed. [m/s]
    coefficients : sequence of float
        c_0 [-], c_1 [s/m], c_2 [s²/m²], ... in increasing power.

    Notes
    -----
    The thesis needed a 2nd-degree polynomial for material F6 at 250 °C (thesis §6.1, Fig. 56).
    """
    v = np.asarray(v, dtype=float)
    c = np.asarray(coefficients, dtype=float)
    mu = np.polynomial.polynomial.polyval(v, c)
    dmu = np.polynomial.polynomial.polyval(v, np.polynomial.polynomial.polyder(c)) if c.size > 1 else np.zeros_like(v)
    return mu, dmu


def friction_stribeck(v, mu_coulomb, mu_static, stribeck_velocity, exponent=2.0, viscous=0.0):
    """Stribeck law mu = mu_C + (mu_S - mu_C) exp(-|v/v_s|^delta) + mu_v v.

    Parameters
    ----------
    v : array_like
        sliding speed. [m/s]
    mu_coulomb, mu_static : float
        Coulomb (kinetic) and static friction coefficients. [-]
    stribeck_velocity : float
        Stribeck velocity v_s > 0. [m/s]
    exponent : float
        shape exponent delta_s > 0. [-]
    viscous : float
        viscous gradient. [s/m]

    Notes
    -----
    Eq. (3.6) in [1], divided by the normal force; see also [2].
    """
    v = np.abs(np.asarray(v, dtype=float))
    x = v / stribeck_velocity
    e = np.exp(-(x**exponent))
    mu = mu_coulomb + (mu_static - mu_coulomb) * e + viscous * v
    with np.errstate(divide="ignore", invalid="ignore"):
        # d(x^delta)/dx at x = 0 (the right-sided limit): 0 for delta > 1, 1 for delta = 1
        at_zero = 0.0 if exponent > 1 else (1.0 if exponent == 1 else np.inf)
        dx = np.where(x > 0, exponent * x ** (exponent - 1.0), at_zero)
    dmu = -(mu_static - mu_coulomb) * e * dx / stribeck_velocity + viscous
    return mu, dmu


def friction_table(v, speeds, mu):
    """Piecewise-linear law through (speeds [m/s], mu [-]), held constant outside."""
    v = np.asarray(v, dtype=float)
    x = np.asarray(speeds, dtype=float)
    y = np.asarray(mu, dtype=float)
    val = np.interp(v, x, y)
    if x.size < 2:
        return val, np.zeros_like(v)
    slopes = np.diff(y) / np.diff(x)
    k = np.clip(np.searchsorted(x, v, side="right") - 1, 0, x.size - 2)
    inside = (v >= x[0]) & (v < x[-1])
    return val, np.where(inside, slopes[k], 0.0)


#: Largest magnitude of any friction-law parameter (a coefficient, gradient, speed) [SI];
#: far beyond any clutch facing (|mu| < 1, |dmu/dv| < 1 s/m), it keeps 1e308 from
#: overflowing to inf inside the solvers and the linear analysis.
PARAMETER_LIMIT = 1e6
#: Most coefficients of a polynomial law and most points of a table law.
MAX_COEFFICIENTS = 64
MAX_TABLE_POINTS = 100_000


def _check_finite(name, **values):
    for key, val in values.items():
        if isinstance(val, (int, float)):  # the common case, without numpy's overhead
            ok = math.isfinite(val)
            big = ok and abs(val) > PARAMETER_LIMIT
        else:
            a = np.asarray(val, dtype=float)
            ok = bool(np.all(np.isfinite(a)))
            big = ok and a.size > 0 and float(np.max(np.abs(a))) > PARAMETER_LIMIT
        if not ok:
            raise ValueError(f"{name}.{key} must be finite, got {val!r:.80}")
        if big:
            raise ValueError(f"{name}.{key} must stay within +-{PARAMETER_LIMIT:g}, got {val!r:.80}")


@dataclass(frozen=True)
class LinearFriction:
    """mu = mu0 + gradient * v. mu0 [-], gradient [s/m]."""

    mu0: float
    gradient: float = 0.0
    kind = "linear"

    def __post_init__(self):
        _check_finite("linear", mu0=self.mu0, gradient=self.gradient)

    def mu(self, v):
        return friction_linear(v, self.mu0, self.gradient)[0]

    def dmu_dv(self, v):
        return friction_linear(v, self.mu0, self.gradient)[1]


@dataclass(frozen=True)
class PolynomialFriction:
    """mu = sum_k coefficients[k] v^k, coefficients in increasing power."""

    coefficients: tuple
    kind = "polynomial"

    def __post_init__(self):
        c = tuple(float(x) for x in np.atleast_1d(np.asarray(self.coefficients, dtype=float)))
        if not c:
            raise ValueError("polynomial.coefficients must not be empty")
        if len(c) > MAX_COEFFICIENTS:
            raise ValueError(f"polynomial.coefficients: {len(c):,} coefficients, above the bound of "
                             f"{MAX_COEFFICIENTS}")
        _check_finite("polynomial", coefficients=c)
        object.__setattr__(self, "coefficients", c)

    def mu(self, v):
        return friction_polynomial(v, self.coefficients)[0]

    def dmu_dv(self, v):
        return friction_polynomial(v, self.coefficients)[1]


@dataclass(frozen=True)
class StribeckFriction:
    """Stribeck law; see :func:`friction_stribeck` for the parameters and units."""

    mu_coulomb: float
    mu_static: float
    stribeck_velocity: float
    exponent: float = 2.0
    viscous: float = 0.0
    kind = "stribeck"

    def __post_init__(self):
        _check_finite(
            "stribeck", mu_coulomb=self.mu_coulomb, mu_static=self.mu_static,
            stribeck_velocity=self.stribeck_velocity, exponent=self.exponent, viscous=self.viscous,
        )
        if not self.stribeck_velocity > 0:
            raise ValueError(f"stribeck.stribeck_velocity must be > 0 m/s, got {self.stribeck_velocity!r}")
        if not self.exponent >= 1:
            raise ValueError(f"stribeck.exponent must be >= 1, got {self.exponent!r}")

    def _params(self):
        return dict(mu_coulomb=self.mu_coulomb, mu_static=self.mu_static,
                    stribeck_velocity=self.stribeck_velocity, exponent=self.exponent,
                    viscous=self.viscous)

    def mu(self, v):
        return friction_stribeck(v, **self._params())[0]

    def dmu_dv(self, v):
        return friction_stribeck(v, **self._params())[1]


@dataclass(frozen=True)
class TableFriction:
    """Piecewise-linear mu(v) through ``speeds`` [m/s] (strictly increasing) and ``mu`` [-]."""

    speeds: tuple
    mu_values: tuple
    kind = "table"

    def __post_init__(self):
        x = np.asarray(self.speeds, dtype=float)
        y = np.asarray(self.mu_values, dtype=float)
        if x.ndim != 1 or x.size < 1 or x.shape != y.shape:
            raise ValueError("table friction needs 1-D speeds and mu_values of equal, non-zero length")
        if x.size > MAX_TABLE_POINTS:
            raise ValueError(f"table friction: {x.size:,} points, above the bound of {MAX_TABLE_POINTS:,}")
        _check_finite("table", speeds=x, mu_values=y)
        if np.any(np.diff(x) <= 0):
            raise ValueError("table.speeds must be strictly increasing")
        if x[0] < 0:
            raise ValueError("table.speeds must be >= 0 m/s")
        object.__setattr__(self, "speeds", tuple(float(v) for v in x))
        object.__setattr__(self, "mu_values", tuple(float(v) for v in y))

    def mu(self, v):
        return friction_table(v, self.speeds, self.mu_values)[0]

    def dmu_dv(self, v):
        return friction_table(v, self.speeds, self.mu_values)[1]


FrictionLaw = Union[LinearFriction, PolynomialFriction, StribeckFriction, TableFriction]


# --- kernel evaluations: (p, v) -> (mu, dmu/dv), p the kernel parameters, v >= 0 [m/s] ---------
# Plain Python the registry compiles with numba (inlined into the kernels); the arithmetic
# is the kernels' own, operation for operation, so their numbers do not change.
def _kernel_linear(p, v):
    """p = (mu0, gradient)."""
    return p[0] + p[1] * v, p[1]


def _kernel_polynomial(p, v):
    """p = (n, c_0 .. c_{n-1}); Horner's scheme."""
    n = int(p[0])
    acc = 0.0
    for k in range(n, 0, -1):
        acc = acc * v + p[k]
    der = 0.0  # a loop of its own: the kernels use mu only, and compile this loop away
    for k in range(n, 1, -1):
        der = der * v + (k - 1) * p[k]
    return acc, der


def _kernel_stribeck(p, v):
    """p = (mu_coulomb, mu_static, stribeck_velocity, exponent, viscous)."""
    mc = p[0]
    x = v / p[2]
    e = math.exp(-(x ** p[3]))
    mu = mc + (p[1] - mc) * e + p[4] * v
    dx = p[3] * x ** (p[3] - 1.0) if x > 0.0 else 0.0
    return mu, -(p[1] - mc) * e * dx / p[2] + p[4]


def _kernel_table(p, v):
    """p = (n, v_0 .. v_{n-1}, mu_0 .. mu_{n-1}); held constant outside the speeds."""
    n = int(p[0])
    if v <= p[1] or n == 1:
        return p[1 + n], 0.0
    if v >= p[n]:
        return p[2 * n], 0.0
    k = 1
    while v >= p[k + 1]:
        k += 1
    x0 = p[k]
    y0 = p[k + n]
    slope = (p[k + n + 1] - y0) / (p[k + 1] - x0)
    return y0 + (p[k + n + 1] - y0) * (v - x0) / (p[k + 1] - x0), slope


# --- scatter (programmes): the law plus d_mu0 + d_gradient * v ----------------------------------
def _scatter_linear(law, d_mu0, d_gradient):
    return LinearFriction(law.mu0 + d_mu0, law.gradient + d_gradient)


def _scatter_polynomial(law, d_mu0, d_gradient):
    c = list(law.coefficients) + [0.0] * max(0, 2 - len(law.coefficients))
    c[0] += d_mu0
    c[1] += d_gradient
    return PolynomialFriction(tuple(c))


def _scatter_stribeck(law, d_mu0, d_gradient):
    return StribeckFriction(law.mu_coulomb + d_mu0, law.mu_static + d_mu0, law.stribeck_velocity,
                            law.exponent, law.viscous + d_gradient)


def _scatter_table(law, d_mu0, d_gradient):  # exact: the table is linear between nodes
    return TableFriction(tuple(law.speeds), tuple(m + d_mu0 + d_gradient * v
                                                  for v, m in zip(law.speeds, law.mu_values)))


def _register():
    from judderlab.friction.registry import Param, register_law

    gradient = dict(dimension="friction_gradient")
    register_law(LinearFriction, function=friction_linear, kernel=_kernel_linear, scatter=_scatter_linear, params=(
        Param("mu0", "dimensionless", doc="friction coefficient at v = 0"),
        Param("gradient", aliases=("slope",), doc="dmu/dv", **gradient),
    ))
    register_law(PolynomialFriction, kernel=_kernel_polynomial, scatter=_scatter_polynomial,
                 function=lambda v, coefficients: friction_polynomial(v, coefficients), params=(
        Param("coefficients", "dimensionless", sequence=True, entries=("dimensionless", "friction_gradient"),
              unit="-, s/m, s^2/m^2, ...", doc="c_0 [-], c_1 [s/m], then plain numbers in (s/m)^k"),
    ))
    register_law(StribeckFriction, function=friction_stribeck, kernel=_kernel_stribeck, scatter=_scatter_stribeck,
                 params=(
        Param("mu_coulomb", "dimensionless", doc="Coulomb (kinetic) level mu_C"),
        Param("mu_static", "dimensionless", doc="static level mu_S"),
        Param("stribeck_velocity", "linear_velocity", gt=0, doc="v_s"),
        Param("exponent", "dimensionless", default=2.0, ge=1, doc="shape exponent delta_s"),
        Param("viscous", default=0.0, doc="viscous gradient", **gradient),
    ))
    register_law(TableFriction, kernel=_kernel_table, scatter=_scatter_table,
                 function=lambda v, speeds, mu_values: friction_table(v, speeds, mu_values), params=(
        Param("speeds", "linear_velocity", sequence=True, ge=0, increasing=True, doc="strictly increasing"),
        Param("mu_values", "dimensionless", sequence=True, aliases=("mu",), same_length_as="speeds",
              doc="mu at each speed"),
    ))


_register()
