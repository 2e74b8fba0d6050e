"""Batched fixed-step kernel (numba): one topology, a batch of parameter sets, lockstep.

Array-only and private; :func:`judderlab.drivetrain.simulate.simulate_batch` wraps it.

Axis convention: every float parameter and state array has the batch as its LAST
axis, shape (..., B), so that the inner loops run over contiguous batch members and
vectorise; integer arrays (topology) have no batch axis.

Scheme: classical 4th-order Runge-Kutta with the clutch modes frozen over a step
(slipping torque sign from the mode, stuck clutches as constraints solved for their
torques at every stage, same equations as :mod:`judderlab.drivetrain.reference`).
Mode switches per batch member at step boundaries:

* end of step: a sliding clutch whose w_rel reached or crossed zero is stuck and the
  speeds are projected M-orthogonally onto w_rel = 0 (a perfectly inelastic impulse,
  the kinetic energy it removes is booked as clutch dissipation); the event time is
  the linear interpolation of the zero crossing inside the step;
* start of step: normal force <= 0 opens (free), a free clutch with force closes
  (slipping in the direction of w_rel, or stuck if w_rel is zero), and a stuck clutch
  whose required torque exceeds its static capacity breaks loose against it (a clutch
  stuck at the previous step end and released at once is logged as a reversal).

Event and switching times are therefore exact to within one step; the tests state the
resulting tolerances.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# signal op codes and friction law codes (must match signals.py and friction/laws.py)
_OP_CONST, _OP_STEP, _OP_RAMP, _OP_SINE, _OP_TABLE, _OP_ADD, _OP_MUL = 0, 1, 2, 3, 4, 5, 6
_LAW_LINEAR, _LAW_POLYNOMIAL, _LAW_STRIBECK, _LAW_TABLE = 0, 1, 2, 3
_EV_STICK, _EV_BREAKAWAY, _EV_REVERSE, _EV_OPEN, _EV_CLOSE = 1, 2, 3, 4, 5
_STATUS_OK, _STATUS_DIVERGED, _STATUS_TIEUP = 0, 1, 2


@njit(cache=True, nogil=True)
def _jl_signals(t, ops, bounds, par, val, der, stack, dstack):
    """Evaluate every signal at time t: val, der (n_sig, B) <- value and time derivative."""
    nb = par.shape[1]
    for s in range(bounds.shape[0]):
        first = bounds[s, 0]
        sp = 0
        for o in range(first, first + bounds[s, 1]):
            code = ops[o, 0]
            p = ops[o, 1]
            if code == _OP_ADD:
                for b in range(nb):
                    stack[sp - 2, b] += stack[sp - 1, b]
                    dstack[sp - 2, b] += dstack[sp - 1, b]
                sp -= 1
            elif code == _OP_MUL:
                for b in range(nb):
                    dstack[sp - 2, b] = dstack[sp - 2, b] * stack[sp - 1, b] + stack[sp - 2, b] * dstack[sp - 1, b]
                    stack[sp - 2, b] *= stack[sp - 1, b]
                sp -= 1
            elif code == _OP_CONST:
                for b in range(nb):
                    stack[sp, b] = par[p, b]
                    dstack[sp, b] = 0.0
                sp += 1
            elif code == _OP_STEP:
                for b in range(nb):
                    stack[sp, b] = par[p + 1, b] + (par[p, b] if t >= par[p + 2, b] else 0.0)
                    dstack[sp, b] = 0.0
                sp += 1
            elif code == _OP_RAMP:
                for b in range(nb):
                    x = (t - par[p + 3, b]) / par[p + 1, b]
                    if x < 0.0:
                        stack[sp, b] = par[p + 2, b]
                        dstack[sp, b] = 0.0
                    elif x < 1.0:
                        stack[sp, b] = par[p + 2, b] + par[p, b] * x
                        dstack[sp, b] = par[p, b] / par[p + 1, b]
                    else:
                        stack[sp, b] = par[p + 2, b] + par[p, b]
                        dstack[sp, b] = 0.0
                sp += 1
            elif code == _OP_SINE:
                for b in range(nb):
                    if t >= par[p + 4, b]:
                        om = 2.0 * math.pi * par[p + 1, b]
                        arg = om * (t - par[p + 4, b]) + par[p + 2, b]
                        stack[sp, b] = par[p + 3, b] + par[p, b] * math.sin(arg)
                        dstack[sp, b] = par[p, b] * om * math.cos(arg)
                    else:
                        stack[sp, b] = par[p + 3, b]
                        dstack[sp, b] = 0.0
                sp += 1
            else:  # table: n, t_0..t_{n-1}, y_0..y_{n-1}
                for b in range(nb):
                    n = int(par[p, b])
                    x0 = p + 1
                    y0 = p + 1 + n
                    if t < par[x0, b] or n == 1:
                        stack[sp, b] = par[y0, b]
                        dstack[sp, b] = 0.0
                    elif t >= par[x0 + n - 1, b]:
                        stack[sp, b] = par[y0 + n - 1, b]
                        dstack[sp, b] = 0.0
                    else:
                        k = 0
                        while t >= par[x0 + k + 1, b]:
                            k += 1
                        slope = (par[y0 + k + 1, b] - par[y0 + k, b]) / (par[x0 + k + 1, b] - par[x0 + k, b])
                        stack[sp, b] = par[y0 + k, b] + slope * (t - par[x0 + k, b])
                        dstack[sp, b] = slope
                sp += 1
        for b in range(nb):
            val[s, b] = stack[0, b]
            der[s, b] = dstack[0, b]


@njit(cache=True, nogil=True)
def _jl_mu(law, lp, c, b, v):
    """Friction coefficient of clutch c, member b, at sliding speed v [m/s]."""
    if law == _LAW_LINEAR:
        return lp[c, 0, b] + lp[c, 1, b] * v
    if law == _LAW_POLYNOMIAL:
        n = int(lp[c, 0, b])
        acc = 0.0
        for k in range(n, 0, -1):
            acc = acc * v + lp[c, k, b]
        return acc
    if law == _LAW_STRIBECK:
        mc = lp[c, 0, b]
        ms = lp[c, 1, b]
        x = v / lp[c, 2, b]
        return mc + (ms - mc) * math.exp(-(x ** lp[c, 3, b])) + lp[c, 4, b] * v
    n = int(lp[c, 0, b])
    if v <= lp[c, 1, b] or n == 1:
        return lp[c, 1 + n, b]
    if v >= lp[c, n, b]:
        return lp[c, 2 * n, b]
    k = 1
    while v >= lp[c, k + 1, b]:
        k += 1
    x0 = lp[c, k, b]
    y0 = lp[c, k + n, b]
    return y0 + (lp[c, k + n + 1, b] - y0) * (v - x0) / (lp[c, k + 1, b] - x0)


@njit(cache=True, nogil=True)
def _jl_end_speed(dof, kin, r, w, wk, b):
    if dof >= 0:
        return r * w[dof, b]
    if kin >= 0:
        return r * wk[kin, b]
    return 0.0


@njit(cache=True, nogil=True)
def _jl_end_angle(dof, kin, r, q, qk, b):
    if dof >= 0:
        return r * q[dof, b]
    if kin >= 0:
        return r * qk[kin, b]
    return 0.0


@njit(cache=True, nogil=True)
def _jl_solve(A, x, m):
    """Solve A x = x in place (m x m, Gaussian elimination, partial pivoting); False if singular."""
    for k in range(m):
        piv = k
        big = abs(A[k, k])
        for i in range(k + 1, m):
            if abs(A[i, k]) > big:
                big = abs(A[i, k])
                piv = i
        if big <= 1e-300:
            return False
        if piv != k:
            for j in range(m):
                tmp = A[k, j]
                A[k, j] = A[piv, j]
                A[piv, j] = tmp
            tmp = x[k]
            x[k] = x[piv]
            x[piv] = tmp
        for i in range(k + 1, m):
            fct = A[i, k] / A[k, k]
            for j in range(k, m):
                A[i, j] -= fct * A[k, j]
            x[i] -= fct * x[k]
    for k in range(m - 1, -1, -1):
        acc = x[k]
        for j in range(k + 1, m):
            acc -= A[k, j] * x[j]
        x[k] = acc / A[k, k]
    return True


@njit(cache=True, nogil=True)
def _jl_constraint_matrix(cl_a_dof, cl_b_dof, cl_ra, cl_rb, M, idx, m, b, A):
    """A = G M^-1 G^T over the m stuck clutches idx[:m] of member b."""
    for i in range(m):
        ci = idx[i]
        for j in range(m):
            cj = idx[j]
            acc = 0.0
            if cl_b_dof[ci] >= 0:
                if cl_b_dof[ci] == cl_b_dof[cj]:
                    acc += cl_rb[ci, b] * cl_rb[cj, b] / M[cl_b_dof[ci], b]
                if cl_b_dof[ci] == cl_a_dof[cj]:
                    acc -= cl_rb[ci, b] * cl_ra[cj, b] / M[cl_b_dof[ci], b]
            if cl_a_dof[ci] >= 0:
                if cl_a_dof[ci] == cl_b_dof[cj]:
                    acc -= cl_ra[ci, b] * cl_rb[cj, b] / M[cl_a_dof[ci], b]
                if cl_a_dof[ci] == cl_a_dof[cj]:
                    acc += cl_ra[ci, b] * cl_ra[cj, b] / M[cl_a_dof[ci], b]
            A[i, j] = acc


@njit(cache=True, nogil=True)
def _jl_eval(
    q, w, qk, wk, ak, modes, sig, M, Mk,
    sp_a_dof, sp_a_kin, sp_b_dof, sp_b_kin, sp_ra, sp_rb, sp_k, sp_c, sp_phi0,
    tq_dof, tq_kin, tq_r, tq_sig,
    cl_a_dof, cl_a_kin, cl_b_dof, cl_b_kin, cl_ra, cl_rb, cl_irm, cl_rm, cl_sig, cl_law, cl_lp,
    alpha, cl_dw, cl_tau, sp_tau, dE, scr_A, scr_x, scr_idx, status,
):
    """Accelerations, element torques and energy rates for frozen modes (all members).

    dE rows: per clutch dissipation rate, damper loss rate, source power [W].
    Members with status != 0 are skipped.
    """
    ndof, nb = M.shape
    ncl = cl_a_dof.shape[0]
    nkin = Mk.shape[0]
    for d in range(ndof):
        for b in range(nb):
            alpha[d, b] = 0.0  # used as the force accumulator until the final division
    for r in range(dE.shape[0]):
        for b in range(nb):
            dE[r, b] = 0.0
    for e in range(sp_a_dof.shape[0]):
        ad, ak_, bd, bk = sp_a_dof[e], sp_a_kin[e], sp_b_dof[e], sp_b_kin[e]
        for b in range(nb):
            pa = _jl_end_angle(ad, ak_, sp_ra[e, b], q, qk, b)
            pb = _jl_end_angle(bd, bk, sp_rb[e, b], q, qk, b)
            va = _jl_end_speed(ad, ak_, sp_ra[e, b], w, wk, b)
            vb = _jl_end_speed(bd, bk, sp_rb[e, b], w, wk, b)
            dv = vb - va
            tau = -sp_k[e, b] * (pb - pa - sp_phi0[e, b]) - sp_c[e, b] * dv
            sp_tau[e, b] = tau
            dE[ncl, b] += sp_c[e, b] * dv * dv
            if bd >= 0:
                alpha[bd, b] += sp_rb[e, b] * tau
            elif bk >= 0:
                dE[ncl + 1, b] -= tau * vb
            if ad >= 0:
                alpha[ad, b] -= sp_ra[e, b] * tau
            elif ak_ >= 0:
                dE[ncl + 1, b] += tau * va
    for e in range(tq_dof.shape[0]):
        d, k, s = tq_dof[e], tq_kin[e], tq_sig[e]
        for b in range(nb):
            T = sig[s, b]
            v = _jl_end_speed(d, k, tq_r[e, b], w, wk, b)
            if d >= 0:
                alpha[d, b] += tq_r[e, b] * T
            dE[ncl + 1, b] += T * v
            if d < 0 and k >= 0:
                dE[ncl + 1, b] -= T * v
    for c in range(ncl):
        ad, ak_, bd, bk, law, s = cl_a_dof[c], cl_a_kin[c], cl_b_dof[c], cl_b_kin[c], cl_law[c], cl_sig[c]
        for b in range(nb):
            va = _jl_end_speed(ad, ak_, cl_ra[c, b], w, wk, b)
            vb = _jl_end_speed(bd, bk, cl_rb[c, b], w, wk, b)
            dv = vb - va
            cl_dw[c, b] = dv
            m = modes[c, b]
            tau = 0.0
            if m == 1 or m == -1:
                F = sig[s, b]
                if F > 0.0:
                    tau = -m * cl_irm[c, b] * F * _jl_mu(law, cl_lp, c, b, cl_rm[c, b] * abs(dv))
            cl_tau[c, b] = tau
            if tau != 0.0:
                if bd >= 0:
                    alpha[bd, b] += cl_rb[c, b] * tau
                elif bk >= 0:
                    dE[ncl + 1, b] -= tau * vb
                if ad >= 0:
                    alpha[ad, b] -= cl_ra[c, b] * tau
                elif ak_ >= 0:
                    dE[ncl + 1, b] += tau * va
    if ncl > 0:
        for b in range(nb):
            if status[b] != 0:
                continue
            m = 0
            for c in range(ncl):
                if modes[c, b] == 0:
                    scr_idx[m] = c
                    m += 1
            if m == 0:
                continue
            _jl_constraint_matrix(cl_a_dof, cl_b_dof, cl_ra, cl_rb, M, scr_idx, m, b, scr_A)
            for i in range(m):
                c = scr_idx[i]
                acc = 0.0
                if cl_b_dof[c] >= 0:
                    acc -= cl_rb[c, b] * alpha[cl_b_dof[c], b] / M[cl_b_dof[c], b]
                elif cl_b_kin[c] >= 0:
                    acc -= cl_rb[c, b] * ak[cl_b_kin[c], b]
                if cl_a_dof[c] >= 0:
                    acc += cl_ra[c, b] * alpha[cl_a_dof[c], b] / M[cl_a_dof[c], b]
                elif cl_a_kin[c] >= 0:
                    acc += cl_ra[c, b] * ak[cl_a_kin[c], b]
                scr_x[i] = acc
            if not _jl_solve(scr_A, scr_x, m):
                status[b] = _STATUS_TIEUP
                continue
            for i in range(m):
                c = scr_idx[i]
                lam = scr_x[i]
                cl_tau[c, b] = lam
                if cl_b_dof[c] >= 0:
                    alpha[cl_b_dof[c], b] += cl_rb[c, b] * lam
                elif cl_b_kin[c] >= 0:
                    dE[ncl + 1, b] -= lam * cl_rb[c, b] * wk[cl_b_kin[c], b]
                if cl_a_dof[c] >= 0:
                    alpha[cl_a_dof[c], b] -= cl_ra[c, b] * lam
                elif cl_a_kin[c] >= 0:
                    dE[ncl + 1, b] += lam * cl_ra[c, b] * wk[cl_a_kin[c], b]
    for c in range(ncl):
        for b in range(nb):
            dE[c, b] = -cl_tau[c, b] * cl_dw[c, b]
    for k in range(nkin):
        for b in range(nb):
            dE[ncl + 1, b] += Mk[k, b] * ak[k, b] * wk[k, b]
    for d in range(ndof):
        for b in range(nb):
            alpha[d, b] /= M[d, b]


@njit(cache=True, nogil=True)
def _jl_project(b, w, wk, modes, M, cl_a_dof, cl_a_kin, cl_b_dof, cl_b_kin, cl_ra, cl_rb,
                scr_A, scr_x, scr_idx):
    """Project member b's speeds onto w_rel = 0 of its stuck clutches; return the energy removed [J]."""
    ncl = cl_a_dof.shape[0]
    m = 0
    for c in range(ncl):
        if modes[c, b] == 0:
            scr_idx[m] = c
            m += 1
    if m == 0:
        return 0.0
    _jl_constraint_matrix(cl_a_dof, cl_b_dof, cl_ra, cl_rb, M, scr_idx, m, b, scr_A)
    for i in range(m):
        c = scr_idx[i]
        scr_x[i] = (_jl_end_speed(cl_b_dof[c], cl_b_kin[c], cl_rb[c, b], w, wk, b)
                    - _jl_end_speed(cl_a_dof[c], cl_a_kin[c], cl_ra[c, b], w, wk, b))
    if not _jl_solve(scr_A, scr_x, m):
        return -1.0
    ke0 = 0.0
    for d in range(M.shape[0]):
        ke0 += 0.5 * M[d, b] * w[d, b] * w[d, b]
    for i in range(m):
        c = scr_idx[i]
        if cl_b_dof[c] >= 0:
            w[cl_b_dof[c], b] -= cl_rb[c, b] * scr_x[i] / M[cl_b_dof[c], b]
        if cl_a_dof[c] >= 0:
            w[cl_a_dof[c], b] += cl_ra[c, b] * scr_x[i] / M[cl_a_dof[c], b]
    ke1 = 0.0
    for d in range(M.shape[0]):
        ke1 += 0.5 * M[d, b] * w[d, b] * w[d, b]
    return ke0 - ke1


@njit(cache=True, nogil=True)
def _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, kind, mode):
    n = ev_count[b]
    if n < ev_time.shape[1]:
        ev_time[b, n] = t
        ev_comp[b, n] = c
        ev_kind[b, n] = kind
        ev_mode[b, n] = mode
    ev_count[b] = n + 1


@njit(cache=True, nogil=True)
def _jl_run(
    n_steps, dt, n_sub,
    q, w, qk, E, modes, M, Mk, kin_sig, kin_scale,
    sp_a_dof, sp_a_kin, sp_b_dof, sp_b_kin, sp_ra, sp_rb, sp_k, sp_c, sp_phi0,
    tq_dof, tq_kin, tq_r, tq_sig,
    cl_a_dof, cl_a_kin, cl_b_dof, cl_b_kin, cl_ra, cl_rb, cl_irm, cl_rm, cl_peak, cl_sig, cl_law, cl_lp,
    sig_ops, sig_bounds, sig_par, sig_depth,
    out, ev_time, ev_comp, ev_kind, ev_mode, ev_count, status, t_fail, speed_limit,
):
    """Integrate n_steps of dt for all members; write every n_sub-th state to out.

    State (modified in place): q, w (ndof, B), qk (nkin, B), E (ncl + 2, B), modes (ncl, B).
    out: (n_out, n_var, B) in RawLayout order.
    """
    ndof, nb = M.shape
    nkin = Mk.shape[0]
    ncl = cl_a_dof.shape[0]
    nsp = sp_a_dof.shape[0]
    nsig = sig_bounds.shape[0]
    nE = ncl + 2
    depth = max(sig_depth, 1)
    stack = np.zeros((depth + 1, nb))
    dstack = np.zeros((depth + 1, nb))
    sig0 = np.zeros((nsig, nb))
    dsig0 = np.zeros((nsig, nb))
    sigh = np.zeros((nsig, nb))
    dsigh = np.zeros((nsig, nb))
    sig1 = np.zeros((nsig, nb))
    dsig1 = np.zeros((nsig, nb))
    wk = np.zeros((nkin, nb))
    ak = np.zeros((nkin, nb))
    alpha = np.zeros((ndof, nb))
    cl_dw = np.zeros((ncl, nb))
    cl_tau = np.zeros((ncl, nb))
    sp_tau = np.zeros((nsp, nb))
    dE = np.zeros((nE, nb))
    kq = np.zeros((4, ndof, nb))
    kw = np.zeros((4, ndof, nb))
    kqk = np.zeros((4, nkin, nb))
    kE = np.zeros((4, nE, nb))
    qs = np.zeros((ndof, nb))
    ws = np.zeros((ndof, nb))
    qks = np.zeros((nkin, nb))
    dw_start = np.zeros((ncl, nb))
    excess_prev = np.full((ncl, nb), -1.0)
    just_stuck = np.zeros((ncl, nb), dtype=np.int64)
    scr_A = np.zeros((max(ncl, 1), max(ncl, 1)))
    scr_x = np.zeros(max(ncl, 1))
    scr_idx = np.zeros(max(ncl, 1), dtype=np.int64)
    n_out = out.shape[0]
    sl = 2 * ndof + 2 * nkin  # start of the clutch rows in out

    _jl_signals(0.0, sig_ops, sig_bounds, sig_par, sig1, dsig1, stack, dstack)
    for n in range(n_steps + 1):
        t = n * dt
        # signals at t were computed at the end of the previous step
        for s in range(nsig):
            for b in range(nb):
                sig0[s, b] = sig1[s, b]
                dsig0[s, b] = dsig1[s, b]
        for k in range(nkin):
            for b in range(nb):
                wk[k, b] = kin_scale[k, b] * sig0[kin_sig[k], b]
                ak[k, b] = kin_scale[k, b] * dsig0[kin_sig[k], b]
        # --- start of step: open / close / breakaway -----------------------------------
        for sweep in range(ncl + 1):
            _jl_eval(q, w, qk, wk, ak, modes, sig0, M, Mk,
                     sp_a_dof, sp_a_kin, sp_b_dof, sp_b_kin, sp_ra, sp_rb, sp_k, sp_c, sp_phi0,
                     tq_dof, tq_kin, tq_r, tq_sig,
                     cl_a_dof, cl_a_kin, cl_b_dof, cl_b_kin, cl_ra, cl_rb, cl_irm, cl_rm, cl_sig, cl_law, cl_lp,
                     alpha, cl_dw, cl_tau, sp_tau, dE, scr_A, scr_x, scr_idx, status)
            changed = False
            for b in range(nb):
                if status[b] != 0:
                    continue
                worst = -1
                worst_ex = 0.0
                for c in range(ncl):
                    F = sig0[cl_sig[c], b]
                    closed = F > 0.0 or (F == 0.0 and dsig0[cl_sig[c], b] > 0.0)
                    m = modes[c, b]
                    if not closed:
                        if m != 2:
                            modes[c, b] = 2
                            _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, _EV_OPEN, 2)
                            changed = True
                    elif m == 2:
                        dv = cl_dw[c, b]
                        if abs(dv) > 1e-9 * (1.0 + abs(w[0, b]) if ndof > 0 else 1.0):
                            modes[c, b] = 1 if dv > 0 else -1
                            _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, _EV_CLOSE, modes[c, b])
                        else:
                            modes[c, b] = 0
                            _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, _EV_CLOSE, 0)
                            just_stuck[c, b] = 2
                        changed = True
                    elif m == 0:
                        cap = cl_peak[c, b] * cl_irm[c, b] * F * _jl_mu(cl_law[c], cl_lp, c, b, 0.0)
                        ex = abs(cl_tau[c, b]) - cap
                        if ex > 1e-12 * cap and (worst < 0 or ex > worst_ex):
                            worst = c
                            worst_ex = ex
                if worst >= 0:
                    c = worst
                    newm = -1 if cl_tau[c, b] > 0 else 1
                    modes[c, b] = newm
                    if just_stuck[c, b] == 1:
                        kind = _EV_REVERSE
                        ev_count[b] -= 1  # replaces the stick logged at the end of the step
                        te = ev_time[b, ev_count[b]] if ev_count[b] < ev_time.shape[1] else t
                    else:
                        kind = _EV_BREAKAWAY
                        ep = excess_prev[c, b]
                        te = t - dt * worst_ex / (worst_ex - ep) if ep < 0.0 and n > 0 else t
                    _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, te, c, kind, newm)
                    just_stuck[c, b] = 0
                    changed = True
            if not changed:
                break
            for b in range(nb):
                if status[b] == 0:
                    _jl_project(b, w, wk, modes, M, cl_a_dof, cl_a_kin, cl_b_dof, cl_b_kin, cl_ra, cl_rb,
                                scr_A, scr_x, scr_idx)
        for c in range(ncl):
            for b in range(nb):
                just_stuck[c, b] = 0
                if modes[c, b] == 0:
                    F = sig0[cl_sig[c], b]
                    cap = cl_peak[c, b] * cl_irm[c, b] * F * _jl_mu(cl_law[c], cl_lp, c, b, 0.0)
                    excess_prev[c, b] = abs(cl_tau[c, b]) - cap
                else:
                    excess_prev[c, b] = -1.0
                dw_start[c, b] = cl_dw[c, b]
        # --- output --------------------------------------------------------------------
        if n % n_sub == 0:
            i = n // n_sub
            if i < n_out:
                for b in range(nb):
                    if status[b] != 0:
                        continue
                    for d in range(ndof):
                        out[i, d, b] = q[d, b]
                        out[i, ndof + d, b] = w[d, b]
                    for k in range(nkin):
                        out[i, 2 * ndof + k, b] = qk[k, b]
                        out[i, 2 * ndof + nkin + k, b] = wk[k, b]
                    for c in range(ncl):
                        out[i, sl + c, b] = cl_dw[c, b]
                        out[i, sl + ncl + c, b] = cl_tau[c, b]
                        out[i, sl + 2 * ncl + c, b] = modes[c, b]
                        out[i, sl + 3 * ncl + c, b] = sig0[cl_sig[c], b]
                    for e in range(nsp):
                        out[i, sl + 4 * ncl + e, b] = sp_tau[e, b]
                    for r in range(nE):
                        out[i, sl + 4 * ncl + nsp + r, b] = E[r, b]
        if n == n_steps:
            break
        # --- RK4 stages ------------------------------------------------------------------
        for d in range(ndof):
            for b in range(nb):
                kq[0, d, b] = w[d, b]
                kw[0, d, b] = alpha[d, b]
        for k in range(nkin):
            for b in range(nb):
                kqk[0, k, b] = wk[k, b]
        for r in range(nE):
            for b in range(nb):
                kE[0, r, b] = dE[r, b]
        _jl_signals(t + 0.5 * dt, sig_ops, sig_bounds, sig_par, sigh, dsigh, stack, dstack)
        _jl_signals(t + dt, sig_ops, sig_bounds, sig_par, sig1, dsig1, stack, dstack)
        for st in range(1, 4):
            h = 0.5 * dt if st < 3 else dt
            for d in range(ndof):
                for b in range(nb):
                    qs[d, b] = q[d, b] + h * kq[st - 1, d, b]
                    ws[d, b] = w[d, b] + h * kw[st - 1, d, b]
            for k in range(nkin):
                for b in range(nb):
                    qks[k, b] = qk[k, b] + h * kqk[st - 1, k, b]
                    if st < 3:
                        wk[k, b] = kin_scale[k, b] * sigh[kin_sig[k], b]
                        ak[k, b] = kin_scale[k, b] * dsigh[kin_sig[k], b]
                    else:
                        wk[k, b] = kin_scale[k, b] * sig1[kin_sig[k], b]
                        ak[k, b] = kin_scale[k, b] * dsig1[kin_sig[k], b]
            sig_st = sigh if st < 3 else sig1
            _jl_eval(qs, ws, qks, wk, ak, modes, sig_st, M, Mk,
                     sp_a_dof, sp_a_kin, sp_b_dof, sp_b_kin, sp_ra, sp_rb, sp_k, sp_c, sp_phi0,
                     tq_dof, tq_kin, tq_r, tq_sig,
                     cl_a_dof, cl_a_kin, cl_b_dof, cl_b_kin, cl_ra, cl_rb, cl_irm, cl_rm, cl_sig, cl_law, cl_lp,
                     alpha, cl_dw, cl_tau, sp_tau, dE, scr_A, scr_x, scr_idx, status)
            for d in range(ndof):
                for b in range(nb):
                    kq[st, d, b] = ws[d, b]
                    kw[st, d, b] = alpha[d, b]
            for k in range(nkin):
                for b in range(nb):
                    kqk[st, k, b] = wk[k, b]
            for r in range(nE):
                for b in range(nb):
                    kE[st, r, b] = dE[r, b]
        h6 = dt / 6.0
        for d in range(ndof):
            for b in range(nb):
                q[d, b] += h6 * (kq[0, d, b] + 2.0 * kq[1, d, b] + 2.0 * kq[2, d, b] + kq[3, d, b])
                w[d, b] += h6 * (kw[0, d, b] + 2.0 * kw[1, d, b] + 2.0 * kw[2, d, b] + kw[3, d, b])
        for k in range(nkin):
            for b in range(nb):
                qk[k, b] += h6 * (kqk[0, k, b] + 2.0 * kqk[1, k, b] + 2.0 * kqk[2, k, b] + kqk[3, k, b])
                wk[k, b] = kin_scale[k, b] * sig1[kin_sig[k], b]
        for r in range(nE):
            for b in range(nb):
                E[r, b] += h6 * (kE[0, r, b] + 2.0 * kE[1, r, b] + 2.0 * kE[2, r, b] + kE[3, r, b])
        # --- end of step: divergence, sliding clutches reaching w_rel = 0 -----------------
        t1 = t + dt
        for b in range(nb):
            if status[b] != 0:
                continue
            bad = False
            for d in range(ndof):
                if not (abs(w[d, b]) <= speed_limit) or not math.isfinite(q[d, b]):
                    bad = True
            if bad:
                status[b] = _STATUS_DIVERGED
                t_fail[b] = t1
                for d in range(ndof):
                    q[d, b] = 0.0
                    w[d, b] = 0.0
                continue
            stuck_now = -1
            for c in range(ncl):
                m = modes[c, b]
                if m == 1 or m == -1:
                    dv = (_jl_end_speed(cl_b_dof[c], cl_b_kin[c], cl_rb[c, b], w, wk, b)
                          - _jl_end_speed(cl_a_dof[c], cl_a_kin[c], cl_ra[c, b], w, wk, b))
                    if m * dv <= 0.0:
                        d0 = dw_start[c, b]
                        te = t + dt * d0 / (d0 - dv) if d0 != dv else t1
                        modes[c, b] = 0
                        just_stuck[c, b] = 1
                        stuck_now = c
                        _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, te, c, _EV_STICK, 0)
            if stuck_now >= 0:
                lost = _jl_project(b, w, wk, modes, M, cl_a_dof, cl_a_kin, cl_b_dof, cl_b_kin, cl_ra, cl_rb,
                                   scr_A, scr_x, scr_idx)
                if lost < 0.0:
                    status[b] = _STATUS_TIEUP
                    t_fail[b] = t1
                else:
                    E[stuck_now, b] += lost
