"""Brent's bracketing root finder, the algorithm of :func:`scipy.optimize.brentq`.

The mode and stability analyses find one root of a growth rate each (the gradient at
which the judder mode stops being damped). Importing :mod:`scipy.optimize` for it costs
about 0.4 s of a command's start-up, several times the root's own cost, so this module
holds the same iteration: scipy's ``brentq.c`` (Charles Harris; Brent 1973, ch. 4) step
for step, inverse quadratic extrapolation or secant steps inside the bracket, bisection
when a step is not short enough, the tolerance ``2 delta = xtol + rtol |x|``. Python
floats are IEEE doubles and scipy's C code does the same operations in the same order, so
the root is the same to the bit (``tests/unit/test_brent.py`` compares the two on
functions of several kinds, including a launch's growth rate).
"""

from __future__ import annotations

import math
import operator

__all__ = ["brentq"]

RTOL_MIN = 4 * 2.220446049250313e-16  # scipy's smallest rtol (4 machine epsilons)


def brentq(f, a: float, b: float, *, xtol: float = 2e-12, rtol: float = RTOL_MIN, maxiter: int = 100) -> float:
    """A root of ``f`` in the bracket [a, b] (f(a) and f(b) of opposite signs).

    Parameters
    ----------
    f : callable(float) -> float
    a, b : float
        the bracket's ends (either order).
    xtol, rtol : float
        the root is found within ``xtol + rtol |x|`` (xtol > 0, rtol >= 4 eps).
    maxiter : int
        iterations before it gives up (>= 0; 0 evaluates the ends only).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        f(a) and f(b) of the same sign, f NaN at a point, a tolerance out of range, or
        ``maxiter`` < 0.
    TypeError
        ``maxiter`` not an integer.
    RuntimeError
        no convergence in ``maxiter`` iterations.
    """
    maxiter = operator.index(maxiter)  # as scipy: a float count is a TypeError
    if maxiter < 0:
        raise ValueError(f"maxiter must be >= 0 (got {maxiter})")
    if not xtol > 0:
        raise ValueError(f"xtol too small ({xtol:g} <= 0)")
    if rtol < RTOL_MIN:
        raise ValueError(f"rtol too small ({rtol:g} < {RTOL_MIN:g})")

    def value(x):
        y = float(f(x))
        if math.isnan(y):
            raise ValueError(f"the function value at x={x:f} is NaN; the root search cannot continue")
        return y

    xpre, xcur = float(a), float(b)
    xblk = fblk = spre = scur = 0.0
    fpre, fcur = value(xpre), value(xcur)
    if fpre == 0:
        return xpre
    if fcur == 0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise ValueError("f(a) and f(b) must have different signs")
    for _ in range(maxiter):
        if fpre != 0 and fcur != 0 and math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:  # interpolate
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:  # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):  # a good short step
                spre, scur = scur, stry
            else:  # bisect
                spre = scur = sbis
        else:  # bisect
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = value(xcur)
    raise RuntimeError(f"the root search did not converge in {maxiter} iterations (last x={xcur:g})")
