"""Compiled least-squares damped-sinusoid fits of many windows (numba; arrays only).

Private; :func:`judderlab.bench.damping.damping_sinusoid_fit_batch` wraps it. The model
and objective are those of :func:`judderlab.bench.damping.damping_sinusoid_fit` (which
uses ``scipy.optimize.least_squares`` and is the reference the tests compare with):

    x(t) ~ e + exp(-delta tau) (a cos(omega tau) + b sin(omega tau)),  tau = t - t[first]

minimised over p = (e, a, b, delta, omega) in the sum of squared residuals over the
samples first..last (inclusive) of each member, by Levenberg-Marquardt with Marquardt's
diagonal scaling and the analytic Jacobian, started from (delta, omega) given and the
linear least-squares (e, a, b) for them.

Axis convention: x has shape (members, samples), the member first (one window per row);
t (samples,) is shared. On uniformly sampled windows exp(-delta tau) cos/sin(omega tau)
are advanced by a complex recurrence (one complex product per sample), else computed
directly. The pass over the samples accumulates the normal equations in scalars and lets
the compiler fuse multiply-adds (``fastmath={"contract"}``, no reassociation).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

import judderlab._numba_load  # noqa: F401  (cached kernels load without numba's compiler set-up)

from judderlab.drivetrain._kernel import _jl_solve as _jl_solve_small  # small dense solve, shared


@njit(cache=True, nogil=True, inline="always", fastmath={"contract"})
def _jl_basis_step(uniform, k, t, t0, zr, zi, qr, qi, delta, omega):
    """exp(-delta tau) (cos, sin)(omega tau) at sample k, and the recurrence's next (zr, zi)."""
    if uniform:
        return zr, zi, zr * qr - zi * qi, zr * qi + zi * qr
    tau = t[k] - t0
    E = math.exp(-delta * tau)
    return E * math.cos(omega * tau), E * math.sin(omega * tau), zr, zi


@njit(cache=True, nogil=True, fastmath={"contract"})
def _jl_pass(t, x, b, i0, i1, p, uniform, A, g, n_par):
    """Cost at p and, if n_par > 0, J^T J (n_par x n_par) and J^T r of member b.

    n_par = 3: only the linear parameters (e, a, b) for fixed delta, omega. The sums are
    accumulated in scalars (one loop per n_par, unrolled), each in sample order.
    """
    e = p[0]
    a = p[1]
    bb = p[2]
    delta = p[3]
    omega = p[4]
    for i in range(n_par):
        g[i] = 0.0
        for j in range(n_par):
            A[i, j] = 0.0
    cost = 0.0
    t0 = t[i0]
    zr = 1.0
    zi = 0.0
    if uniform and i1 > i0:
        h = (t[i1] - t0) / (i1 - i0)
        qm = math.exp(-delta * h)
        qr = qm * math.cos(omega * h)
        qi = qm * math.sin(omega * h)
    else:
        qr = 1.0
        qi = 0.0
    if n_par == 0:
        for k in range(i0, i1 + 1):
            Ec, Es, zr, zi = _jl_basis_step(uniform, k, t, t0, zr, zi, qr, qi, delta, omega)
            r = e + (a * Ec + bb * Es) - x[b, k]
            cost += r * r
        return cost
    s01 = s02 = s11 = s12 = s22 = 0.0
    g0 = g1 = g2 = 0.0
    n = 0.0
    if n_par == 3:
        for k in range(i0, i1 + 1):
            Ec, Es, zr, zi = _jl_basis_step(uniform, k, t, t0, zr, zi, qr, qi, delta, omega)
            r = e + (a * Ec + bb * Es) - x[b, k]
            cost += r * r
            n += 1.0
            g0 += r
            g1 += Ec * r
            g2 += Es * r
            s01 += Ec
            s02 += Es
            s11 += Ec * Ec
            s12 += Ec * Es
            s22 += Es * Es
        A[0, 0] = n
        A[0, 1] = A[1, 0] = s01
        A[0, 2] = A[2, 0] = s02
        A[1, 1] = s11
        A[1, 2] = A[2, 1] = s12
        A[2, 2] = s22
        g[0] = g0
        g[1] = g1
        g[2] = g2
        return cost
    s03 = s04 = s13 = s14 = s23 = s24 = s33 = s34 = s44 = 0.0
    g3 = g4 = 0.0
    for k in range(i0, i1 + 1):
        tau = t[k] - t0
        Ec, Es, zr, zi = _jl_basis_step(uniform, k, t, t0, zr, zi, qr, qi, delta, omega)
        osc = a * Ec + bb * Es
        r = e + osc - x[b, k]
        cost += r * r
        c3 = -tau * osc
        c4 = tau * (bb * Ec - a * Es)
        n += 1.0
        g0 += r
        g1 += Ec * r
        g2 += Es * r
        g3 += c3 * r
        g4 += c4 * r
        s01 += Ec
        s02 += Es
        s03 += c3
        s04 += c4
        s11 += Ec * Ec
        s12 += Ec * Es
        s13 += Ec * c3
        s14 += Ec * c4
        s22 += Es * Es
        s23 += Es * c3
        s24 += Es * c4
        s33 += c3 * c3
        s34 += c3 * c4
        s44 += c4 * c4
    A[0, 0] = n
    A[0, 1] = A[1, 0] = s01
    A[0, 2] = A[2, 0] = s02
    A[0, 3] = A[3, 0] = s03
    A[0, 4] = A[4, 0] = s04
    A[1, 1] = s11
    A[1, 2] = A[2, 1] = s12
    A[1, 3] = A[3, 1] = s13
    A[1, 4] = A[4, 1] = s14
    A[2, 2] = s22
    A[2, 3] = A[3, 2] = s23
    A[2, 4] = A[4, 2] = s24
    A[3, 3] = s33
    A[3, 4] = A[4, 3] = s34
    A[4, 4] = s44
    g[0] = g0
    g[1] = g1
    g[2] = g2
    g[3] = g3
    g[4] = g4
    return cost


@njit(cache=True, nogil=True)
def _jl_fit(t, x, first, last, p, cost_out, iters_out, uniform, max_iterations, rtol):
    """Fit every member; p (members, 5) holds (., ., ., delta, omega) on entry, the fit on exit."""
    A = np.zeros((5, 5))
    M = np.zeros((5, 5))
    g = np.zeros(5)
    v = np.zeros(5)
    pn = np.zeros(5)
    An = np.zeros((5, 5))
    gn = np.zeros(5)
    scale_floor = np.array([1e-12, 1e-12, 1e-12, 1e-6, 1e-6])
    for b in range(x.shape[0]):
        i0 = first[b]
        i1 = last[b]
        pb = p[b]
        # linear start: (e, a, b) for the given delta, omega
        _jl_pass(t, x, b, i0, i1, pb, uniform, A, g, 3)
        for i in range(3):
            v[i] = -g[i]
            for j in range(3):
                M[i, j] = A[i, j]
            M[i, i] += 1e-14 * (A[0, 0] + A[1, 1] + A[2, 2]) + 1e-300
        if _jl_solve_small(M, v, 3):
            for i in range(3):
                pb[i] += v[i]
        cost = _jl_pass(t, x, b, i0, i1, pb, uniform, A, g, 5)
        lam = 1e-6
        it = 0
        while it < max_iterations:
            it += 1
            for i in range(5):
                v[i] = -g[i]
                for j in range(5):
                    M[i, j] = A[i, j]
                M[i, i] += lam * A[i, i] + 1e-300
            if not _jl_solve_small(M, v, 5):
                break
            # converged when the step is below rtol of each parameter's scale: the
            # oscillation amplitude for e, a, b (any of them may be ~0), |delta| + |omega|/1000
            # for delta (which may be ~0), |omega| for omega
            amp = math.sqrt(pb[1] * pb[1] + pb[2] * pb[2])
            tiny = True
            for i in range(5):
                if i < 3:
                    scale = abs(pb[i]) + amp
                elif i == 3:
                    scale = abs(pb[3]) + 1e-3 * abs(pb[4])
                else:
                    scale = abs(pb[4])
                if abs(v[i]) > rtol * (scale + scale_floor[i]):
                    tiny = False
            if tiny:
                break
            for i in range(5):
                pn[i] = pb[i] + v[i]
            c_new = _jl_pass(t, x, b, i0, i1, pn, uniform, An, gn, 5)
            if c_new <= cost and math.isfinite(c_new):
                cost = c_new
                for i in range(5):
                    pb[i] = pn[i]
                    g[i] = gn[i]
                    for j in range(5):
                        A[i, j] = An[i, j]
                lam = max(lam / 10.0, 1e-12)
            else:
                lam *= 10.0
                if lam > 1e8:
                    break
        cost_out[b] = cost
        iters_out[b] = it


@njit(cache=True, nogil=True, error_model="numpy")
def _jl_logdec_member(t, x, mask, b, eq_given, eq_in, noise_floor, amplitude_floor, val, te, kind, res):
    """Log decrement of member b (see :func:`judderlab.bench.damping._log_decrement`).

    Writes res[0..8] = equilibrium, lam (mean ln ratio per period), f, first amplitude,
    cycles, n2 (period pairs), n_keep (kept turning points), n_raw (turning points), 0.
    The same operations, in the same order, as the vectorised numpy version.
    """
    n = x.shape[1]
    m = 0
    for i in range(1, n - 1):
        left = x[b, i] - x[b, i - 1]
        right = x[b, i + 1] - x[b, i]
        if left * right < 0 and mask[b, i - 1] and mask[b, i] and mask[b, i + 1]:
            y0 = x[b, i - 1]
            y1 = x[b, i]
            y2 = x[b, i + 1]
            den = y0 - 2.0 * y1 + y2
            p = 0.5 * (y0 - y2) / den
            val[m] = y1 - 0.25 * (y0 - y2) * p
            h = 0.5 * (t[i + 1] - t[i - 1])
            te[m] = t[i] + p * h
            kind[m] = 1.0 if left > 0 else -1.0
            m += 1
    if eq_given:
        eq = eq_in
    else:
        sw = 0.0
        swe = 0.0
        for k in range(m - 2):
            v0 = val[k]
            v1 = val[k + 1]
            v2 = val[k + 2]
            dd = v0 + v2 - 2.0 * v1
            e_k = (v0 * v2 - v1 * v1) / dd
            if math.isfinite(e_k):
                w_k = dd * dd
                sw += w_k
                swe += w_k * e_k
        eq = swe / sw if sw > 0 else math.nan
    amax = 0.0
    for k in range(m):
        a = abs(val[k] - eq)
        if math.isfinite(a) and a > amax:
            amax = a
    n_keep = 0
    first = math.nan
    for k in range(m):
        a = abs(val[k] - eq)
        keep = ((val[k] - eq) * kind[k] > 0) and (a >= noise_floor * amax) and (a > amplitude_floor)
        kind[k] = 2.0 * kind[k] if keep else kind[k]  # |kind| == 2 marks a kept turning point
        if keep:
            if n_keep == 0:
                first = a
            n_keep += 1
    n2 = 0
    s2 = 0.0
    n1 = 0
    s1 = 0.0
    for k in range(m - 1):
        if abs(kind[k]) == 2.0 and abs(kind[k + 1]) == 2.0:
            n1 += 1
            s1 += te[k + 1] - te[k]
            if k + 2 < m and abs(kind[k + 2]) == 2.0:
                n2 += 1
                s2 += math.log(abs(val[k] - eq) / abs(val[k + 2] - eq))
    res[0] = eq
    res[1] = s2 / n2 if n2 > 0 else math.nan
    res[2] = 1.0 / (2.0 * s1 / n1) if n1 > 0 else math.nan
    res[3] = first
    res[4] = max(n_keep - 1, 0) / 2.0
    res[5] = n2
    res[6] = n_keep
    res[7] = m


@njit(cache=True, parallel=True, error_model="numpy")
def _jl_logdec(t, x, mask, eq_given, eq_in, noise_floor, amplitude_floor, res):
    """Log decrement of every member (rows of x), in parallel; res (B, 8), see _jl_logdec_member."""
    B, n = x.shape
    chunk = 64
    for c in prange((B + chunk - 1) // chunk):
        val = np.empty(n)
        te = np.empty(n)
        kind = np.empty(n)
        r = np.empty(8)
        for b in range(c * chunk, min(B, (c + 1) * chunk)):
            _jl_logdec_member(t, x, mask, b, eq_given, eq_in[b], noise_floor, amplitude_floor, val, te, kind, r)
            for k in range(8):
                res[b, k] = r[k]


@njit(cache=True, nogil=True, error_model="numpy")
def _jl_logdec_serial(t, x, mask, eq_given, eq_in, noise_floor, amplitude_floor, res):
    """:func:`_jl_logdec` on the calling thread, the GIL released (the same member function,
    member by member): for a caller that runs batches on several threads itself."""
    B, n = x.shape
    val = np.empty(n)
    te = np.empty(n)
    kind = np.empty(n)
    r = np.empty(8)
    for b in range(B):
        _jl_logdec_member(t, x, mask, b, eq_given, eq_in[b], noise_floor, amplitude_floor, val, te, kind, r)
        for k in range(8):
            res[b, k] = r[k]
