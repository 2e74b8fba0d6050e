"""Batched fixed-step kernel (numba): one topology, a batch of parameter sets, lockstep.

Array-only and private; :func:`judderlab.drivetrain.simulate.simulate_batch` wraps it.

Axis convention: every float parameter and state array has the batch as its LAST
axis, shape (..., B), so that the inner loops run over contiguous batch members and
vectorise; integer arrays (topology) have no batch axis. Node endpoints index
*extended rows*: the ndof free clusters, then the nkin speed-prescribed clusters, then
one ground row (always zero), so element loops need no branch on the endpoint kind.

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
def _jl_signals(t, ops, bounds, par, val, der, stack, dstack, left, everything):
    """Evaluate every signal at time t: val, der (n_sig, B) <- value and time derivative.

    left = False gives the right-sided limits (value and slope just after t), as the
    reference integrator sees a segment that starts at t; left = True the left-sided
    ones (just before t), for the last RK4 stage of a step that ends at t.
    everything = False skips constant signals (their rows already hold the value).
    A signal of one primitive is written straight into its row; composites use the stack.
    """
    nb = par.shape[1]
    for s in range(bounds.shape[0]):
        first = bounds[s, 0]
        n_ops = bounds[s, 1]
        if n_ops == 1 and ops[first, 0] == _OP_CONST and not everything:
            continue
        direct = n_ops == 1
        tgt = val if direct else stack
        dtgt = der if direct else dstack
        sp = s if direct else 0
        for o in range(first, first + n_ops):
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
                    tgt[sp, b] = par[p, b]
                    dtgt[sp, b] = 0.0
                sp += 1
            elif code == _OP_STEP:
                for b in range(nb):
                    on = (t > par[p + 2, b]) if left else (t >= par[p + 2, b])
                    tgt[sp, b] = par[p + 1, b] + (par[p, b] if on else 0.0)
                    dtgt[sp, b] = 0.0
                sp += 1
            elif code == _OP_RAMP:
                for b in range(nb):
                    x = (t - par[p + 3, b]) / par[p + 1, b]
                    if x < 0.0 or (left and x == 0.0):
                        tgt[sp, b] = par[p + 2, b]
                        dtgt[sp, b] = 0.0
                    elif x < 1.0 or (left and x == 1.0):
                        tgt[sp, b] = par[p + 2, b] + par[p, b] * x
                        dtgt[sp, b] = par[p, b] / par[p + 1, b]
                    else:
                        tgt[sp, b] = par[p + 2, b] + par[p, b]
                        dtgt[sp, b] = 0.0
                sp += 1
            elif code == _OP_SINE:
                for b in range(nb):
                    if (t > par[p + 4, b]) if left else (t >= par[p + 4, b]):
                        om = 2.0 * math.pi * par[p + 1, b]
                        arg = om * (t - par[p + 4, b]) + par[p + 2, b]
                        tgt[sp, b] = par[p + 3, b] + par[p, b] * math.sin(arg)
                        dtgt[sp, b] = par[p, b] * om * math.cos(arg)
                    else:
                        tgt[sp, b] = par[p + 3, b]
                        dtgt[sp, b] = 0.0
                sp += 1
            else:  # table: n, t_0..t_{n-1}, y_0..y_{n-1}
                for b in range(nb):
                    n = int(par[p, b])
                    x0 = p + 1
                    y0 = p + 1 + n
                    if t < par[x0, b] or n == 1 or (left and t == par[x0, b]):
                        tgt[sp, b] = par[y0, b]
                        dtgt[sp, b] = 0.0
                    elif t > par[x0 + n - 1, b] or (not left and t == par[x0 + n - 1, b]):
                        tgt[sp, b] = par[y0 + n - 1, b]
                        dtgt[sp, b] = 0.0
                    else:
                        k = 0
                        while (t > par[x0 + k + 1, b]) if left else (t >= par[x0 + k + 1, b]):
                            k += 1
                        slope = (par[y0 + k + 1, b] - par[y0 + k, b]) / (par[x0 + k + 1, b] - par[x0 + k, b])
                        tgt[sp, b] = par[y0 + k, b] + slope * (t - par[x0 + k, b])
                        dtgt[sp, b] = slope
                sp += 1
        if not direct:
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
def _jl_constraint_matrix(cl_a, cl_b, cl_ra, cl_rb, Minv, idx, m, b, A):
    """A = G M^-1 G^T over the m stuck clutches idx[:m] of member b (rows of Minv: 0 if prescribed)."""
    for i in range(m):
        ci = idx[i]
        for j in range(m):
            cj = idx[j]
            acc = 0.0
            if cl_b[ci] == cl_b[cj]:
                acc += cl_rb[ci, b] * cl_rb[cj, b] * Minv[cl_b[ci], b]
            if cl_b[ci] == cl_a[cj]:
                acc -= cl_rb[ci, b] * cl_ra[cj, b] * Minv[cl_b[ci], b]
            if cl_a[ci] == cl_b[cj]:
                acc -= cl_ra[ci, b] * cl_rb[cj, b] * Minv[cl_a[ci], b]
            if cl_a[ci] == cl_a[cj]:
                acc += cl_ra[ci, b] * cl_ra[cj, b] * Minv[cl_a[ci], b]
            A[i, j] = acc


@njit(cache=True, nogil=True)
def _jl_eval(
    Q, W, AK, modes, sig, Minv, Mk, ndof, nkin,
    sp_a, sp_b, sp_ra, sp_rb, sp_k, sp_c, sp_phi0,
    tq_n, tq_r, tq_sig,
    cl_a, cl_b, cl_ra, cl_rb, cl_irm, cl_rm, cl_sig, cl_law, cl_lp,
    F, cl_dw, cl_tau, sp_tau, dE, scr_A, scr_x, scr_idx, status, n_stuck, energy,
):
    """Generalised forces F (accelerations are F * Minv), element torques and energy rates
    for frozen modes (all members).

    Q, W, AK, F, Minv: extended rows (ndof clusters, nkin prescribed clusters, ground),
    shape (ndof + nkin + 1, B). dE rows: per clutch dissipation rate, damper loss rate,
    source power [W]. Members with status != 0 are skipped in the constraint solve;
n_stuck: number of stuck clutches over the whole batch (0 skips the solve);
energy = False skips the energy rates (dE is left untouched).
    """
    nrow, nb = F.shape
    ncl = cl_a.shape[0]
    for r in range(nrow):
        for b in range(nb):
            F[r, b] = 0.0
    if energy:
        for r in range(dE.shape[0]):
            for b in range(nb):
                dE[r, b] = 0.0
    for e in range(sp_a.shape[0]):
        ia = sp_a[e]
        ib = sp_b[e]
        for b in range(nb):
            ra = sp_ra[e, b]
            rb = sp_rb[e, b]
            dv = rb * W[ib, b] - ra * W[ia, b]
            tau = -sp_k[e, b] * (rb * Q[ib, b] - ra * Q[ia, b] - sp_phi0[e, b]) - sp_c[e, b] * dv
            sp_tau[e, b] = tau
            if energy:
                dE[ncl, b] += sp_c[e, b] * dv * dv
            F[ib, b] += rb * tau
            F[ia, b] -= ra * tau
    for e in range(tq_n.shape[0]):
        i = tq_n[e]
        s = tq_sig[e]
        for b in range(nb):
            T = tq_r[e, b] * sig[s, b]
            F[i, b] += T
            if energy:
                dE[ncl + 1, b] += T * W[i, b]
    for c in range(ncl):
        ia = cl_a[c]
        ib = cl_b[c]
        s = cl_sig[c]
        law = cl_law[c]
        # the linear law (the thesis's) gets its own branch-free loop so that it vectorises
        # over the batch; the other laws go through _jl_mu, only for sliding members
        if law == _LAW_LINEAR:
            for b in range(nb):
                ra = cl_ra[c, b]
                rb = cl_rb[c, b]
                dv = rb * W[ib, b] - ra * W[ia, b]
                cl_dw[c, b] = dv
                m = modes[c, b]
                sgn = (1.0 if m == 1 else 0.0) - (1.0 if m == -1 else 0.0)
                mu = cl_lp[c, 0, b] + cl_lp[c, 1, b] * cl_rm[c, b] * abs(dv)
                tau = -sgn * cl_irm[c, b] * max(sig[s, b], 0.0) * mu
                cl_tau[c, b] = tau
                F[ib, b] += rb * tau
                F[ia, b] -= ra * tau
        else:
            for b in range(nb):
                ra = cl_ra[c, b]
                rb = cl_rb[c, b]
                dv = rb * W[ib, b] - ra * W[ia, b]
                cl_dw[c, b] = dv
                m = modes[c, b]
                tau = 0.0
                if m == 1 or m == -1:
                    tau = -m * cl_irm[c, b] * max(sig[s, b], 0.0) * _jl_mu(law, cl_lp, c, b, cl_rm[c, b] * abs(dv))
                cl_tau[c, b] = tau
                F[ib, b] += rb * tau
                F[ia, b] -= ra * tau
    if n_stuck > 0:
        for b in range(nb):
            m = 0
            for c in range(ncl):
                if modes[c, b] == 0:
                    scr_idx[m] = c
                    m += 1
            if m == 0 or status[b] != 0:
                continue
            _jl_constraint_matrix(cl_a, cl_b, cl_ra, cl_rb, Minv, scr_idx, m, b, scr_A)
            for i in range(m):
                c = scr_idx[i]
                ia = cl_a[c]
                ib = cl_b[c]
                acc_b = F[ib, b] * Minv[ib, b] + AK[ib, b]
                acc_a = F[ia, b] * Minv[ia, b] + AK[ia, b]
                scr_x[i] = -(cl_rb[c, b] * acc_b - cl_ra[c, b] * acc_a)
            if not _jl_solve(scr_A, scr_x, m):
                status[b] = _STATUS_TIEUP
                continue
            for i in range(m):
                c = scr_idx[i]
                lam = scr_x[i]
                cl_tau[c, b] = lam
                F[cl_b[c], b] += cl_rb[c, b] * lam
                F[cl_a[c], b] -= cl_ra[c, b] * lam
    if energy:
        for c in range(ncl):
            for b in range(nb):
                dE[c, b] = -cl_tau[c, b] * cl_dw[c, b]
        for k in range(ndof, ndof + nkin):
            for b in range(nb):
                # the speed source supplies the reaction of every element on its node and the
                # inertial torque of a driven inertia
                dE[ncl + 1, b] += (Mk[k - ndof, b] * AK[k, b] - F[k, b]) * W[k, b]


@njit(cache=True, nogil=True)
def _jl_project(b, W, modes, Minv, ndof, cl_a, cl_b, cl_ra, cl_rb, scr_A, scr_x, scr_r, scr_idx, E):
    """Project member b's speeds onto w_rel = 0 of its stuck clutches (an inelastic impulse).

    The impulses mu = A^-1 r (A = G M^-1 G^T, r the residual w_rel) dissipate
    r.mu / 2, booked per clutch (r_i mu_i / 2) in E; the rest of the kinetic energy the
    free clusters lose went to the speed sources through the impulses and is taken off
    their work (row ncl + 1). Returns False if the stuck set is over-constrained.
    """
    ncl = cl_a.shape[0]
    m = 0
    for c in range(ncl):
        if modes[c, b] == 0:
            scr_idx[m] = c
            m += 1
    if m == 0:
        return True
    _jl_constraint_matrix(cl_a, cl_b, cl_ra, cl_rb, Minv, scr_idx, m, b, scr_A)
    for i in range(m):
        c = scr_idx[i]
        scr_x[i] = cl_rb[c, b] * W[cl_b[c], b] - cl_ra[c, b] * W[cl_a[c], b]
        scr_r[i] = scr_x[i]
    if not _jl_solve(scr_A, scr_x, m):
        return False
    ke0 = 0.0
    for d in range(ndof):
        ke0 += 0.5 * W[d, b] * W[d, b] / Minv[d, b]
    for i in range(m):
        c = scr_idx[i]
        W[cl_b[c], b] -= cl_rb[c, b] * scr_x[i] * Minv[cl_b[c], b]
        W[cl_a[c], b] += cl_ra[c, b] * scr_x[i] * Minv[cl_a[c], b]
    ke1 = 0.0
    for d in range(ndof):
        ke1 += 0.5 * W[d, b] * W[d, b] / Minv[d, b]
    lost = 0.0
    for i in range(m):
        part = 0.5 * scr_r[i] * scr_x[i]
        E[scr_idx[i], b] += part
        lost += part
    E[ncl + 1, b] -= (ke0 - ke1) - lost
    return True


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
def _jl_kin_rows(W, AK, sig, dsig, kin_sig, kin_scale, ndof):
    for k in range(kin_sig.shape[0]):
        s = kin_sig[k]
        for b in range(W.shape[1]):
            W[ndof + k, b] = kin_scale[k, b] * sig[s, b]
            AK[ndof + k, b] = kin_scale[k, b] * dsig[s, b]


@njit(cache=True, nogil=True)
def _jl_run(
    n_steps, dt, n_sub, ndof, nkin,
    Q_io, W_io, E_io, modes, Minv, Mk, kin_sig, kin_scale,
    sp_a, sp_b, sp_ra, sp_rb, sp_k, sp_c, sp_phi0,
    tq_n, tq_r, tq_sig,
    cl_a, cl_b, cl_ra, cl_rb, cl_irm, cl_rm, cl_peak, cl_sig, cl_law, cl_lp,
    sig_ops, sig_bounds, sig_par, sig_depth,
    out, rec, ev_time, ev_comp, ev_kind, ev_mode, ev_count, status, t_fail, speed_limit, energy,
    kin_angles,
):
    """Integrate n_steps of dt for all members; write every n_sub-th state to out.

    State (modified in place): Q_io, W_io extended rows (ndof + nkin + 1, B) -- cluster,
    prescribed-cluster and ground angles and speeds; E_io (ncl + 2, B); modes (ncl, B).
    Minv: 1/M on cluster rows, 0 on prescribed and ground rows.
    out: (n_out, n_rec, B), the raw rows rec (in RawLayout order).
    energy = False skips the energy integrals (E stays as given); kin_angles = False skips
    integrating the prescribed clusters' angles (when no element or output reads them).
    """
    nrow, nb = Q_io.shape
    ncl = cl_a.shape[0]
    nsp = sp_a.shape[0]
    nsig = sig_bounds.shape[0]
    nE = ncl + 2
    nq = ndof + (nkin if kin_angles else 0)  # integrated angle rows
    depth = max(sig_depth, 1)
    stack = np.zeros((depth + 1, nb))
    dstack = np.zeros((depth + 1, nb))
    # double buffers, swapped rather than copied: signals at t / t + dt, state and RK4 sums
    sig0 = np.zeros((nsig, nb))
    dsig0 = np.zeros((nsig, nb))
    sig1 = np.zeros((nsig, nb))
    dsig1 = np.zeros((nsig, nb))
    sigh = np.zeros((nsig, nb))
    dsigh = np.zeros((nsig, nb))
    sigl = np.zeros((nsig, nb))
    dsigl = np.zeros((nsig, nb))
    Q = Q_io
    W = W_io
    E = E_io
    accQ = Q_io.copy()
    accW = W_io.copy()
    accE = E_io.copy()
    AK = np.zeros((nrow, nb))
    F = np.zeros((nrow, nb))
    dw0 = np.zeros((ncl, nb))  # w_rel at the step start (k1), kept for event times
    tau0 = np.zeros((ncl, nb))
    cl_dw = np.zeros((ncl, nb))
    cl_tau = np.zeros((ncl, nb))
    sp_tau = np.zeros((nsp, nb))
    dE = np.zeros((nE, nb))
    Qs = np.zeros((nrow, nb))
    Ws = np.zeros((nrow, nb))
    excess_prev = np.full((ncl, nb), -1.0)
    stuck_at = np.full((ncl, nb), -1, dtype=np.int64)  # step whose end stuck the clutch
    flag = np.zeros(nb, dtype=np.int64)
    sl = 2 * ndof + 2 * nkin  # first clutch row of out
    scr_A = np.zeros((max(ncl, 1), max(ncl, 1)))
    scr_x = np.zeros(max(ncl, 1))
    scr_r = np.zeros(max(ncl, 1))
    scr_idx = np.zeros(max(ncl, 1), dtype=np.int64)
    n_out = out.shape[0]
    n_stuck = 0
    for c in range(ncl):
        for b in range(nb):
            n_stuck += 1 if modes[c, b] == 0 else 0

    # every buffer gets the constant signals once; later calls skip them
    _jl_signals(0.0, sig_ops, sig_bounds, sig_par, sig0, dsig0, stack, dstack, False, True)
    _jl_signals(0.0, sig_ops, sig_bounds, sig_par, sigh, dsigh, stack, dstack, False, True)
    _jl_signals(0.0, sig_ops, sig_bounds, sig_par, sigl, dsigl, stack, dstack, False, True)
    _jl_signals(0.0, sig_ops, sig_bounds, sig_par, sig1, dsig1, stack, dstack, False, True)
    for n in range(n_steps + 1):
        t = n * dt
        sig0, sig1 = sig1, sig0
        dsig0, dsig1 = dsig1, dsig0
        if n == 0:  # later steps set them at the end of the previous step
            _jl_kin_rows(W, AK, sig0, dsig0, kin_sig, kin_scale, ndof)
        # --- start of step: open / close / breakaway, then k1 -------------------------
        for sweep in range(ncl + 1):
            _jl_eval(Q, W, AK, modes, sig0, Minv, Mk, ndof, nkin,
                     sp_a, sp_b, sp_ra, sp_rb, sp_k, sp_c, sp_phi0, tq_n, tq_r, tq_sig,
                     cl_a, cl_b, cl_ra, cl_rb, cl_irm, cl_rm, cl_sig, cl_law, cl_lp,
                     F, dw0, tau0, sp_tau, dE, scr_A, scr_x, scr_idx, status, n_stuck, energy)
            if ncl == 0:
                break
            # cheap branch-free pass: which members have a clutch to look at?
            n_flag = 0
            for c in range(ncl):
                s = cl_sig[c]
                for b in range(nb):
                    Fn = sig0[s, b]
                    closed = (Fn > 0.0) | ((Fn == 0.0) & (dsig0[s, b] > 0.0))
                    m = modes[c, b]
                    need = (m == 0) | ((m == 2) & closed) | ((m != 2) & (not closed))
                    if c == 0:
                        flag[b] = 1 if need else 0
                    else:
                        flag[b] |= 1 if need else 0
                    n_flag += 1 if need else 0
            changed = False
            if n_flag == 0:
                break
            for b in range(nb):
                if flag[b] == 0 or status[b] != 0:
                    continue
                worst = -1
                worst_ex = 0.0
                for c in range(ncl):
                    Fn = sig0[cl_sig[c], b]
                    closed = Fn > 0.0 or (Fn == 0.0 and dsig0[cl_sig[c], b] > 0.0)
                    m = modes[c, b]
                    if not closed:
                        if m != 2:
                            n_stuck -= 1 if m == 0 else 0
                            modes[c, b] = 2
                            _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, _EV_OPEN, 2)
                            changed = True
                    elif m == 2:
                        dv = dw0[c, b]
                        scale = 1.0 + abs(cl_rb[c, b] * W[cl_b[c], b]) + abs(cl_ra[c, b] * W[cl_a[c], b])
                        if abs(dv) > 1e-9 * scale:
                            modes[c, b] = 1 if dv > 0 else -1
                        else:
                            modes[c, b] = 0
                            n_stuck += 1
                            stuck_at[c, b] = -1
                            excess_prev[c, b] = -1.0
                        _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, _EV_CLOSE, modes[c, b])
                        changed = True
                    elif m == 0:
                        cap = cl_peak[c, b] * cl_irm[c, b] * Fn * _jl_mu(cl_law[c], cl_lp, c, b, 0.0)
                        ex = abs(tau0[c, b]) - cap
                        if ex > 1e-12 * cap and (worst < 0 or ex > worst_ex):
                            worst = c
                            worst_ex = ex
                        elif sweep == 0:
                            excess_prev[c, b] = ex
                if worst >= 0:
                    c = worst
                    newm = -1 if tau0[c, b] > 0 else 1
                    modes[c, b] = newm
                    n_stuck -= 1
                    if stuck_at[c, b] == n - 1:
                        kind = _EV_REVERSE
                        ev_count[b] -= 1  # replaces the stick logged at the end of the step
                        te = ev_time[b, ev_count[b]] if ev_count[b] < ev_time.shape[1] else t
                    else:
                        kind = _EV_BREAKAWAY
                        ep = excess_prev[c, b]
                        te = t - dt * worst_ex / (worst_ex - ep) if ep < 0.0 and n > 0 else t
                    _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, te, c, kind, newm)
                    stuck_at[c, b] = -1
                    changed = True
            if not changed:
                break
            for b in range(nb):
                if flag[b] != 0 and status[b] == 0:
                    if not _jl_project(b, W, modes, Minv, ndof, cl_a, cl_b, cl_ra, cl_rb, scr_A, scr_x, scr_r,
                                       scr_idx, E):
                        status[b] = _STATUS_TIEUP
                        t_fail[b] = t
        # --- output: each recorded raw row copied from where it lives ------------------
        if n % n_sub == 0 and n // n_sub < n_out:
            i = n // n_sub
            for j in range(rec.shape[0]):
                r = rec[j]
                if r < ndof:
                    src, k = Q, r
                elif r < 2 * ndof:
                    src, k = W, r - ndof
                elif r < 2 * ndof + nkin:
                    src, k = Q, r - ndof
                elif r < sl:
                    src, k = W, r - ndof - nkin
                elif r < sl + ncl:
                    src, k = dw0, r - sl
                elif r < sl + 2 * ncl:
                    src, k = tau0, r - sl - ncl
                elif r < sl + 3 * ncl:
                    c = r - sl - 2 * ncl
                    for b in range(nb):
                        out[i, j, b] = modes[c, b]
                    continue
                elif r < sl + 4 * ncl:
                    c = r - sl - 3 * ncl
                    s = cl_sig[c]
                    for b in range(nb):
                        out[i, j, b] = sig0[s, b]
                    continue
                elif r < sl + 4 * ncl + nsp:
                    src, k = sp_tau, r - sl - 4 * ncl
                else:
                    src, k = E, r - sl - 4 * ncl - nsp
                for b in range(nb):
                    out[i, j, b] = src[k, b]
        if n == n_steps:
            break
        # --- RK4 stages (modes frozen), sums accumulated in acc*: y_new = y + sum w_i k_i ----
        # k1 is the start-of-step evaluation (F, dE, W).
        _jl_signals(t + 0.5 * dt, sig_ops, sig_bounds, sig_par, sigh, dsigh, stack, dstack, False, False)
        _jl_signals(t + dt, sig_ops, sig_bounds, sig_par, sigl, dsigl, stack, dstack, True, False)
        for st in range(1, 5):
            wgt = dt / 6.0 if (st == 1 or st == 4) else dt / 3.0
            h = 0.5 * dt if st < 3 else dt  # offset of the next stage
            src_W = W if st == 1 else Ws
            for r in range(nq):
                for b in range(nb):
                    kval = src_W[r, b]
                    accQ[r, b] = (Q[r, b] if st == 1 else accQ[r, b]) + wgt * kval
                    Qs[r, b] = Q[r, b] + h * kval
            for d in range(ndof):
                for b in range(nb):
                    kval = F[d, b] * Minv[d, b]
                    accW[d, b] = (W[d, b] if st == 1 else accW[d, b]) + wgt * kval
                    Ws[d, b] = W[d, b] + h * kval
            if energy:
                for r in range(nE):
                    for b in range(nb):
                        accE[r, b] = (E[r, b] if st == 1 else accE[r, b]) + wgt * dE[r, b]
            if st == 4:
                break
            if st < 3:
                _jl_kin_rows(Ws, AK, sigh, dsigh, kin_sig, kin_scale, ndof)
                sig_st = sigh
            else:
                _jl_kin_rows(Ws, AK, sigl, dsigl, kin_sig, kin_scale, ndof)
                sig_st = sigl
            _jl_eval(Qs, Ws, AK, modes, sig_st, Minv, Mk, ndof, nkin,
                     sp_a, sp_b, sp_ra, sp_rb, sp_k, sp_c, sp_phi0, tq_n, tq_r, tq_sig,
                     cl_a, cl_b, cl_ra, cl_rb, cl_irm, cl_rm, cl_sig, cl_law, cl_lp,
                     F, cl_dw, cl_tau, sp_tau, dE, scr_A, scr_x, scr_idx, status, n_stuck, energy)
        Q, accQ = accQ, Q
        W, accW = accW, W
        if energy:
            E, accE = accE, E
        _jl_signals(t + dt, sig_ops, sig_bounds, sig_par, sig1, dsig1, stack, dstack, False, False)
        _jl_kin_rows(W, AK, sig1, dsig1, kin_sig, kin_scale, ndof)
        # --- end of step: divergence, sliding clutches reaching w_rel = 0 -----------------
        t1 = t + dt
        if ndof == 0:
            for b in range(nb):
                flag[b] = 0
        n_flag = 0
        for d in range(ndof):
            for b in range(nb):
                ok = (abs(W[d, b]) <= speed_limit) & (abs(Q[d, b]) < math.inf)
                if d == 0:
                    flag[b] = 0 if ok else 1
                else:
                    flag[b] |= 0 if ok else 1
                n_flag += 0 if ok else 1
        for c in range(ncl):
            ia = cl_a[c]
            ib = cl_b[c]
            for b in range(nb):
                m = modes[c, b]
                dv = cl_rb[c, b] * W[ib, b] - cl_ra[c, b] * W[ia, b]
                cross = ((m == 1) | (m == -1)) & (m * dv <= 0.0)
                flag[b] |= 2 if cross else 0
                n_flag += 1 if cross else 0
        for b in range(nb if n_flag > 0 else 0):
            if flag[b] == 0 or status[b] != 0:
                continue
            if flag[b] & 1:
                status[b] = _STATUS_DIVERGED
                t_fail[b] = t1
                for d in range(nq):
                    Q[d, b] = 0.0
                for d in range(ndof):
                    W[d, b] = 0.0
                continue
            stuck_now = -1
            for c in range(ncl):
                m = modes[c, b]
                if m == 1 or m == -1:
                    dv = cl_rb[c, b] * W[cl_b[c], b] - cl_ra[c, b] * W[cl_a[c], b]
                    if m * dv <= 0.0:
                        d0 = dw0[c, b]
                        te = t + dt * d0 / (d0 - dv) if d0 != dv else t1
                        modes[c, b] = 0
                        n_stuck += 1
                        stuck_at[c, b] = n
                        excess_prev[c, b] = -1.0
                        stuck_now = c
                        _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, te, c, _EV_STICK, 0)
            if stuck_now >= 0:
                if not _jl_project(b, W, modes, Minv, ndof, cl_a, cl_b, cl_ra, cl_rb, scr_A, scr_x, scr_r,
                                   scr_idx, E):
                    status[b] = _STATUS_TIEUP
                    t_fail[b] = t1
    # hand the final state back in the caller's arrays
    for r in range(nrow):
        for b in range(nb):
            Q_io[r, b] = Q[r, b]
            W_io[r, b] = W[r, b]
    for r in range(nE):
        for b in range(nb):
            E_io[r, b] = E[r, b]
