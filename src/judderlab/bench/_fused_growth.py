"""What the growth mode of the fused bench kernel keeps of the bar angle: the sums of Eq. (1) (numba).

The growth mode (:func:`judderlab.bench._fused_kernel._jlb_growth_fused`, the fast path
of the judder maps, :func:`judderlab.analysis.timedomain.simulate_growth`) records
nothing: per member the kernel keeps the running sums of Eq. (1) of
:mod:`judderlab.analysis.timedomain` over whole periods of the bar angle inside the
window (:func:`_jlb_period_sums`, one output sample at a time), the stuck flag and the
status, and at the end turns the sums into the growth rate and the amplitude
(:func:`_jlb_growth_rates`) - O(B) memory whatever the window.
"""

from __future__ import annotations

import math

from numba import njit

import judderlab._numba_load  # noqa: F401  (cached kernels load without numba's compiler set-up)


@njit(cache=True, nogil=True)
def _jlb_period_sums(inside, theta, mode, status, P_, stuck, a_j, a_k, a_ref, a_s1, a_s2, a_y0, a_sy, a_sky,
                     a_last):
    """One output sample of the growth mode (every member still running): the stuck flag,
    and, ``inside`` the analysed window, the sample into its period's sums.

    A period's sums are taken about its first sample (the slipping equilibrium, about
    1.5 rad, is removed before squaring: the RMS keeps full precision however small the
    oscillation); a whole period gives its mean, its RMS about the mean and y = ln RMS,
    which enter the regression sums of Eq. (1) (about the first period's y)."""
    for b in range(theta.shape[0]):
        if status[b] != 0:
            continue
        if mode[b] == 0:
            stuck[b] = 1
        if not inside:
            continue
        x = theta[b]
        j = a_j[b]
        if j == 0:
            a_ref[b] = x
            a_s1[b] = 0.0
            a_s2[b] = 0.0
        d = x - a_ref[b]
        a_s1[b] += d
        a_s2[b] += d * d
        j += 1
        P = P_[b]
        if j == P:
            mean = a_s1[b] / P
            rms = math.sqrt(max(a_s2[b] / P - mean * mean, 0.0))
            y = math.log(max(rms, 1e-300))
            k = a_k[b]
            if k == 0:
                a_y0[b] = y
            y -= a_y0[b]
            a_sy[b] += y
            a_sky[b] += k * y
            a_last[b] = rms
            a_k[b] = k + 1
            j = 0
        a_j[b] = j


@njit(cache=True, nogil=True)
def _jlb_growth_rates(P_, out_dt, a_k, a_sy, a_sky, a_last, growth, amplitude):
    """Eq. (1) from the period sums of :func:`_jlb_period_sums` (members b < a_k.shape[0]):
    growth[b] the slope of ln RMS [1/s] over the whole periods of P_[b] output samples
    (spacing out_dt [s]), amplitude[b] sqrt(2) RMS of the last one [rad]; +inf both with
    fewer than two whole periods."""
    for b in range(a_k.shape[0]):
        k = a_k[b]
        if k < 2:
            growth[b] = math.inf
            amplitude[b] = math.inf
            continue
        # least-squares slope of ln RMS over the period centres t_k = t_0 + (k + 1/2) P dt:
        # sum_k (k - (n-1)/2) y_k / (P dt n (n^2 - 1) / 12), with y_k taken about y_0
        span = P_[b] * out_dt
        growth[b] = (a_sky[b] - 0.5 * (k - 1) * a_sy[b]) / (span * (k * (k * k - 1) / 12.0))
        amplitude[b] = math.sqrt(2.0) * a_last[b]
