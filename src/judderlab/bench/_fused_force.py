"""The normal force of the fused bench kernel (:mod:`judderlab.bench._fused_kernel`; numba).

A piecewise-linear table in time, the same for every member of a batch (the kernel
evaluates it once per stage time, not per member), times a factor: 1.0 for the bench's
own table, the held clamp load for the judder maps (the engine's ``Product(Constant(F_n),
Table)``, evaluated in the same order). The comparisons and the arithmetic are the
engine's table signal's, so both kernels see the same force to the bit.
"""

from __future__ import annotations

from numba import njit

import judderlab._numba_load  # noqa: F401  (cached kernels load without numba's compiler set-up)


@njit(cache=True, nogil=True)
def _jlb_table(t, xs, ys, left):
    """Piecewise-linear table value and slope at t; left: the left-sided limits.

    Same comparisons and arithmetic as the engine's table signal (``_OP_TABLE``).
    """
    n = xs.shape[0]
    if t < xs[0] or n == 1 or (left and t == xs[0]):
        return ys[0], 0.0
    if t > xs[n - 1] or ((not left) and t == xs[n - 1]):
        return ys[n - 1], 0.0
    k = 0
    while (t > xs[k + 1]) if left else (t >= xs[k + 1]):
        k += 1
    slope = (ys[k + 1] - ys[k]) / (xs[k + 1] - xs[k])
    return ys[k] + slope * (t - xs[k]), slope


@njit(cache=True, nogil=True, inline="always")
def _jlb_force(t, xs, ys, left, scale):
    """The normal force [N] and its slope [N/s] at t: ``scale`` times the table (the
    engine's Product(Constant(F_n), Table) of the maps; 1.0 for the bench's own table,
    where the product is exact)."""
    v, s = _jlb_table(t, xs, ys, left)
    return scale * v, scale * s
