"""The F distribution's survival function and Student's t quantile, in plain Python.

``identify`` needs one value of each per condition (its F-test for curvature,
:func:`judderlab.identify.fit.select_model`, and its bootstrap's t interval,
:func:`judderlab.identify.uncertainty.bootstrap_condition`). ``scipy.special`` gives
them as ``fdtrc`` and ``stdtrit``, but importing it takes about 0.2 s (a sixth of the
command); these are the same functions from the regularised incomplete beta function by
its continued fraction (modified Lentz; Press et al., Numerical Recipes, 3rd ed., §6.4),
with log B(a, b) by Stirling's series beyond 10 (as R's ``lbeta``: no cancellation of
log-gamma terms). Against ``scipy.special`` (tested), for F values from 1e-8 to 1e6 and
quantiles from 0.6 to 1 - 1e-9: up to 1,000 degrees of freedom within 1e-12 relative;
from 10^4 to 10^8 within 2e-8 (the continued fraction loses digits as a parameter
grows; the F survival function 2.4e-9 at 10^8 against a 40-digit evaluation, where
scipy's is within 3e-14). ``identify`` asks for F(1, n - 3) and the 0.975 quantile of
t(n - 1), n the points or engagements of one condition, and compares the p-value with
its 5 % level.
"""

from __future__ import annotations

import math

__all__ = ["betainc", "f_sf", "t_cdf", "t_ppf"]

_EPS = 2.220446049250313e-16  # the machine epsilon (sys.float_info.epsilon)
_TINY = 1e-300
_MAX_TERMS = 100_000
_LN_SQRT_2PI = 0.9189385332046728  # log(sqrt(2 pi))


def _stirling_rest(x: float) -> float:
    """log Gamma(x) - ((x - 1/2) log x - x + log sqrt(2 pi)) for x >= 10 (the Stirling series
    to x^-13: its first neglected term, 3617 / (122400 x^15), is below 3e-17 there)."""
    z = 1.0 / (x * x)
    return (1.0 / 12.0 - z * (1.0 / 360.0 - z * (1.0 / 1260.0 - z * (1.0 / 1680.0 - z * (
        1.0 / 1188.0 - z * (691.0 / 360360.0 - z / 156.0)))))) / x


def _log_beta(a: float, b: float) -> float:
    """log B(a, b) = log Gamma(a) + log Gamma(b) - log Gamma(a + b), without the cancellation of
    those terms when a or b is large (R's ``lbeta``: Stirling's series beyond 10)."""
    p, q = min(a, b), max(a, b)
    if p >= 10.0:
        corr = _stirling_rest(p) + _stirling_rest(q) - _stirling_rest(p + q)
        return -0.5 * math.log(q) + _LN_SQRT_2PI + corr + (p - 0.5) * math.log(p / (p + q)) + q * math.log1p(-p / (p + q))
    if q >= 10.0:
        corr = _stirling_rest(q) - _stirling_rest(p + q)
        return math.lgamma(p) + corr + p - p * math.log(p + q) + (q - 0.5) * math.log1p(-p / (p + q))
    return math.lgamma(p) + math.lgamma(q) - math.lgamma(p + q)


def _continued_fraction(a: float, b: float, x: float) -> float:
    """The continued fraction of I_x(a, b) (converges fast for x < (a + 1) / (a + b + 2))."""
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c = 1.0
    d = 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > _TINY else _TINY)
    h = d
    for m in range(1, _MAX_TERMS + 1):
        m2 = 2 * m
        for aa in (m * (b - m) * x / ((qam + m2) * (a + m2)), -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):
            d = 1.0 + aa * d
            d = 1.0 / (d if abs(d) > _TINY else _TINY)
            c = 1.0 + aa / c
            c = c if abs(c) > _TINY else _TINY
            step = d * c
            h *= step
        if abs(step - 1.0) < _EPS:
            return h
    raise ArithmeticError(f"the incomplete beta function's continued fraction did not converge (a={a}, b={b}, x={x})")


def betainc(a: float, b: float, x: float, y: float | None = None) -> float:
    """The regularised incomplete beta function I_x(a, b), a, b > 0, 0 <= x <= 1; ``y``:
    1 - x when the caller has it more exactly than 1 - x (x near 1)."""
    y = 1.0 - x if y is None else y
    if not (a > 0 and b > 0):
        raise ValueError(f"betainc needs a > 0 and b > 0, got a={a}, b={b}")
    if math.isnan(x) or math.isnan(y):
        return math.nan
    if x <= 0.0:
        return 0.0
    if y <= 0.0:
        return 1.0
    # log x and log y from the smaller of the two (log1p): a * log x for a large a and x near 1
    log_x = math.log1p(-y) if y < 0.5 else math.log(x)
    log_y = math.log1p(-x) if x < 0.5 else math.log(y)
    log_front = a * log_x + b * log_y - _log_beta(a, b)
    front = math.exp(log_front)
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _continued_fraction(a, b, x) / a
    return 1.0 - front * _continued_fraction(b, a, y) / b


def f_sf(d1: float, d2: float, f: float) -> float:
    """P(F > f) for F of ``d1`` and ``d2`` degrees of freedom (``scipy.special.fdtrc``)."""
    if math.isnan(f):
        return math.nan
    if not f > 0:
        return 1.0
    if math.isinf(f):
        return 0.0
    denominator = d2 + d1 * f
    return betainc(d2 / 2.0, d1 / 2.0, d2 / denominator, d1 * f / denominator)


def t_cdf(df: float, t: float) -> float:
    """P(T <= t) for Student's T of ``df`` degrees of freedom (``scipy.special.stdtr``)."""
    if math.isnan(t):
        return math.nan
    if t == 0:
        return 0.5
    denominator = df + t * t
    tail = 0.5 * betainc(df / 2.0, 0.5, df / denominator, t * t / denominator)  # P(T > |t|)
    return tail if t < 0 else 1.0 - tail


def t_ppf(df: float, p: float) -> float:
    """The ``p`` quantile of Student's T of ``df`` > 0 degrees of freedom, 0 < p < 1
    (``scipy.special.stdtrit``): the root of t_cdf(df, t) = p by Newton's method kept
    inside a bracket that halves where a step would leave it."""
    if not (df > 0 and 0 < p < 1):
        raise ValueError(f"t_ppf needs df > 0 and 0 < p < 1, got df={df}, p={p}")
    if p == 0.5:
        return 0.0
    if p < 0.5:
        return -t_ppf(df, 1.0 - p)
    q = 1.0 - p  # the upper tail, found as P(T > t) = q for t > 0 (no cancellation near p = 1)
    if df == 1:  # the Cauchy distribution, from the upper tail (exact: 1 - p for p >= 1/2)
        return 1.0 / math.tan(math.pi * q)
    if df == 2:
        return (2.0 * p - 1.0) / math.sqrt(2.0 * p * q)
    log_norm = -_log_beta(df / 2.0, 0.5) - 0.5 * math.log(df)  # the density's log at t = 0

    def upper(t):
        denominator = df + t * t
        return 0.5 * betainc(df / 2.0, 0.5, df / denominator, t * t / denominator)

    lo, hi = 0.0, 1.0
    while upper(hi) > q:  # bracket the root: upper tail falls from 1/2 at 0
        lo, hi = hi, 2.0 * hi
        if hi > 1e300:
            return math.inf
    t = 0.5 * (lo + hi)
    for _ in range(200):
        g = upper(t) - q  # decreasing in t
        if g == 0:
            return t
        if g > 0:
            lo = t
        else:
            hi = t
        density = math.exp(log_norm - (df + 1.0) / 2.0 * math.log1p(t * t / df))
        step = t + g / density
        t_new = step if lo < step < hi else 0.5 * (lo + hi)
        if abs(t_new - t) <= 4 * _EPS * abs(t_new):
            return t_new
        t = t_new
    return t
