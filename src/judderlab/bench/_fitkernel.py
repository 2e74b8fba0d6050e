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
directly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from judderlab.drivetrain._kernel import _jl_solve as _jl_solve_small  # small dense solve, shared


@njit(cache=True, nogil=True)
def _jl_pass(t, x, b, i0, i1, p, uniform, A, g, n_par):
    """Cost at p and, if n_par > 0, J^T J (n_par x n_par) and J^T r of member b.

    n_par = 3: only the linear parameters (e, a, b) for fixed delta, omega.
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
    col = np.empty(5)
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
    for k in range(i0, i1 + 1):
        tau = t[k] - t0
        if uniform:
            Ec = zr
            Es = zi
            nr = zr * qr - zi * qi
            zi = zr * qi + zi * qr
            zr = nr
        else:
            E = math.exp(-delta * tau)
            Ec = E * math.cos(omega * tau)
            Es = E * math.sin(omega * tau)
        osc = a * Ec + bb * Es
        r = e + osc - x[b, k]
        cost += r * r
        if n_par > 0:
            col[0] = 1.0
            col[1] = Ec
            col[2] = Es
            if n_par > 3:
                col[3] = -tau * osc
                col[4] = tau * (bb * Ec - a * Es)
            for i in range(n_par):
                g[i] += col[i] * r
                for j in range(i, n_par):
                    A[i, j] += col[i] * col[j]
    for i in range(n_par):
        for j in range(i):
            A[i, j] = A[j, i]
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
