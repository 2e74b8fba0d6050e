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
Mode switches are located inside the step, per batch member:

* after each lockstep step, the event functions of every member are looked at (sliding:
  m w_rel; stuck: the torque needed to stay stuck against the static capacity; every
  clutch: the normal force). A member where one changed sign over the step is
  re-stepped alone from the step start: the crossing time is found by the Illinois
  method (safeguarded regula falsi) on the event function of the member re-stepped by
  one RK4 step of the trial length, to 1e-10 dt; the member is stepped to that time,
  its modes are resolved there as the reference integrator's (Modelica's Clutch: open,
  close, stick with an M-orthogonal projection onto w_rel = 0 whose dissipated energy
  is booked, breakaway of the clutch most over its capacity, a stick released at once
  is a reversal) and it is stepped on to the step end with the new modes, repeating for
  later events in the same step (:func:`_jl_locate`);
* switches due exactly on a step point (a signal stepping on the grid, the first
  instant) are resolved there (:func:`_jl_resolve`);
* signals are evaluated right-sided at a step's start and midpoint and left-sided at
  its end, so a ramp corner or step on the step grid is integrated exactly.

Event times then agree with the reference integrator's to the root bracket and the
integrator's error (about 1e-10 s at dt = 1 ms on the examples), and integrals across
an event (slip energy, stick time) keep RK4's order (docs/engine.md). The common path
(no event in a step) costs one branch-free pass over the event functions per step.

Dynamic friction laws (LuGre, Dahl) carry their state Z (ncl, B); over each RK4 stage
it takes the exact solution of its state equation for the stage's sliding velocity held
(:func:`_jl_zstep`, an exponential update that stays stable however stiff the bristle
relaxation is), so only the bristle spring's mechanical mode (i F_n r_m^2 sigma0 / J)
limits the step; :func:`judderlab.drivetrain.simulate.simulate_batch` chooses the
default step from it. Such clutches have no stick mode (only open and close).

Friction coefficients of static laws are clamped at zero (``negf`` records how negative
a law went, for the result's warning); the law codes are the registry's, so every code a
compiled network holds is one the kernel knows (``simulate_batch`` refuses law objects
that are not registered before the kernel runs).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

import judderlab._numba_load  # noqa: F401  (cached kernels load without numba's compiler set-up)

from judderlab.friction.registry import law_dispatch as _law_dispatch

# signal op codes (must match signals.py)
_OP_CONST, _OP_STEP, _OP_RAMP, _OP_SINE, _OP_TABLE, _OP_ADD, _OP_MUL = 0, 1, 2, 3, 4, 5, 6
# friction laws: codes and dispatch generated from the registry (judderlab.friction.registry);
# run the kernel through for_registered_laws(), which compiles this module for the laws
# registered at that time
_LAWS = _law_dispatch()
_law_mu = _LAWS.law_mu
_LAW_LINEAR, _LAW_LUGRE, _LAW_DAHL = _LAWS.CODES["linear"], _LAWS.CODES["lugre"], _LAWS.CODES["dahl"]
KNOWN_LAWS = dict(_LAWS.CODES)
_EV_STICK, _EV_BREAKAWAY, _EV_REVERSE, _EV_OPEN, _EV_CLOSE = (np.int64(k) for k in (1, 2, 3, 4, 5))
_STATUS_OK, _STATUS_DIVERGED, _STATUS_TIEUP = 0, 1, 2
# constant arguments of the kernels' calls to each other. numba compiles a callee once per
# distinct argument types, and a Python literal (0, 1, False) or a variable it holds for
# part of the type inference is a type of its own (Literal[int](0)): each such call
# compiled its callee, and everything the callee calls, again (seven copies of _jl_rk4;
# the first compile of a launch took about twice as long). numpy scalars are plain int64 /
# bool. One literal stays, on purpose: a whole-batch call's first member b0 = 0, with which
# the members' loops run about 25 % faster (one more copy beside the single-member calls';
# tests/unit/drivetrain/test_kernel_literals.py checks the rest).
_ZERO, _ONE, _NONE = np.int64(0), np.int64(1), np.int64(-1)  # _NONE: no clutch
_NO, _YES = np.bool_(False), np.bool_(True)
_MODE_STUCK, _MODE_OPEN = np.int64(0), np.int64(2)
# thresholds shared with the reference integrator (reference.py): a stuck clutch holds
# |tau| <= capacity (1 + _CAPACITY_RTOL) + _TORQUE_ATOL [N*m]; a sliding clutch's crossing
# is w_rel reaching _CROSSING_WTOL (1 + max |w|) [rad/s] past zero
_CAPACITY_RTOL, _TORQUE_ATOL, _CROSSING_WTOL = 1e-12, 1e-12, 1e-12
# a clutch is closed while F_n > _FORCE_ATOL [N], or within it and rising (a force that
# ends at 0 N a rounding error above zero is open); the force events cross it
_FORCE_ATOL = 1e-6
# relative tolerance [-] within which a signal breakpoint (step, ramp corner, sine start,
# table point) counts as at the time a signal is evaluated: the grid time n dt, t + dt and
# a breakpoint given as a decimal agree to a few ulps (~1e-16 relative); 1e-12 leaves a
# factor 1e3 over that and moves a breakpoint by 1e-12 s per second of run time, nothing
# next to a step of 1e-6 .. 1e-3 s
_TIME_RTOL = 1e-12


@njit(cache=True, nogil=True)
def _jl_on(t, ts, left):
    """Whether time t [s] is past a signal breakpoint ts [s]: right-sided (t >= ts) or,
    with ``left``, left-sided (t > ts), a breakpoint within ``_TIME_RTOL`` |ts| of t
    taken as at t (the step grid n dt and a breakpoint read from a decimal differ by
    rounding: 700 * 0.001 is 0.7000000000000001, and a step at 0.7 s must not act in
    the last stage of the step that ends there)."""
    tol = _TIME_RTOL * abs(ts)
    return t > ts + tol if left else t >= ts - tol


@njit(cache=True, nogil=True)
def _jl_signals(t, ops, bounds, par, val, der, stack, dstack, left, everything, b0, b1):
    """Evaluate every signal at time t: val, der (n_sig, B) <- value and time derivative.

    left = False gives the right-sided limits (value and slope just after t), as the
    reference integrator sees a segment that starts at t; left = True the left-sided
    ones (just before t), for the last RK4 stage of a step that ends at t.
    everything = False skips constant signals (their rows already hold the value).
    A signal of one primitive is written straight into its row; composites use the stack.
    Only members b0 <= b < b1 are evaluated (the whole batch, or one member re-stepped to
    an event).
    """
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
                for b in range(b0, b1):
                    stack[sp - 2, b] += stack[sp - 1, b]
                    dstack[sp - 2, b] += dstack[sp - 1, b]
                sp -= 1
            elif code == _OP_MUL:
                for b in range(b0, b1):
                    dstack[sp - 2, b] = dstack[sp - 2, b] * stack[sp - 1, b] + stack[sp - 2, b] * dstack[sp - 1, b]
                    stack[sp - 2, b] *= stack[sp - 1, b]
                sp -= 1
            elif code == _OP_CONST:
                for b in range(b0, b1):
                    tgt[sp, b] = par[p, b]
                    dtgt[sp, b] = 0.0
                sp += 1
            elif code == _OP_STEP:
                for b in range(b0, b1):
                    on = _jl_on(t, par[p + 2, b], left)
                    tgt[sp, b] = par[p + 1, b] + (par[p, b] if on else 0.0)
                    dtgt[sp, b] = 0.0
                sp += 1
            elif code == _OP_RAMP:
                for b in range(b0, b1):
                    # corners at start and start + duration, as the reference's breakpoints
                    if not _jl_on(t, par[p + 3, b], left):
                        tgt[sp, b] = par[p + 2, b]
                        dtgt[sp, b] = 0.0
                    elif not _jl_on(t, par[p + 3, b] + par[p + 1, b], left):
                        x = min(max((t - par[p + 3, b]) / par[p + 1, b], 0.0), 1.0)
                        tgt[sp, b] = par[p + 2, b] + par[p, b] * x
                        dtgt[sp, b] = par[p, b] / par[p + 1, b]
                    else:
                        tgt[sp, b] = par[p + 2, b] + par[p, b]
                        dtgt[sp, b] = 0.0
                sp += 1
            elif code == _OP_SINE:
                for b in range(b0, b1):
                    if _jl_on(t, par[p + 4, b], left):
                        om = 2.0 * math.pi * par[p + 1, b]
                        arg = om * (t - par[p + 4, b]) + par[p + 2, b]
                        tgt[sp, b] = par[p + 3, b] + par[p, b] * math.sin(arg)
                        dtgt[sp, b] = par[p, b] * om * math.cos(arg)
                    else:
                        tgt[sp, b] = par[p + 3, b]
                        dtgt[sp, b] = 0.0
                sp += 1
            else:  # table: n, t_0..t_{n-1}, y_0..y_{n-1}
                for b in range(b0, b1):
                    n = int(par[p, b])
                    x0 = p + 1
                    y0 = p + 1 + n
                    if n == 1 or not _jl_on(t, par[x0, b], left):
                        tgt[sp, b] = par[y0, b]
                        dtgt[sp, b] = 0.0
                    elif _jl_on(t, par[x0 + n - 1, b], left):
                        tgt[sp, b] = par[y0 + n - 1, b]
                        dtgt[sp, b] = 0.0
                    else:
                        k = 0
                        while _jl_on(t, par[x0 + k + 1, b], left):
                            k += 1
                        slope = (par[y0 + k + 1, b] - par[y0 + k, b]) / (par[x0 + k + 1, b] - par[x0 + k, b])
                        tgt[sp, b] = par[y0 + k, b] + slope * (t - par[x0 + k, b])
                        dtgt[sp, b] = slope
                sp += 1
        if not direct:
            for b in range(b0, b1):
                val[s, b] = stack[0, b]
                der[s, b] = dstack[0, b]


@njit(cache=True, nogil=True)
def _jl_mu(law, lp, c, b, v):
    """Friction coefficient of clutch c, member b, at sliding speed v [m/s], as the law gives it.

    The registry's generated dispatch (each static law's own kernel evaluation, inlined).
    Callers clamp it at zero (a law that would go negative gives no torque rather than
    a torque driving the clutch the wrong way). A dynamic law's code gives NaN (those
    are evaluated by :func:`_jl_dyn_mu`).
    """
    return _law_mu(law, lp[c, :, b], v)


def for_registered_laws():
    """This module compiled for the friction laws registered now (a generated copy, see
    :func:`judderlab.friction.registry.kernel_module`); run the kernel from it."""
    from judderlab.friction.registry import kernel_module

    return kernel_module(__name__)


@njit(cache=True, nogil=True)
def _jl_dyn_mu(law, lp, c, b, z, v):
    """Friction coefficient [-] of a dynamic law at state z and signed sliding velocity v [m/s].

    LuGre (thesis Eq. 3.11, friction-coefficient form): mu = sigma0 z + sigma1 dz/dt + sigma2 v,
    dz/dt = v - sigma0 |v| z / g(v), g(v) = mu_C + (mu_S - mu_C) exp(-(v/v_s)^2); parameters
    (sigma0 [1/m], sigma1 [s/m], sigma2 [s/m], mu_C, mu_S [-], v_s [m/s]).
    Dahl (thesis Eq. 3.9): the state is mu itself; parameters (sigma [1/m], mu_C [-], alpha [-]).
    """
    if law == _LAW_LUGRE:
        s0 = lp[c, 0, b]
        mc = lp[c, 3, b]
        x = v / lp[c, 5, b]
        g = mc + (lp[c, 4, b] - mc) * math.exp(-x * x)
        return s0 * z + lp[c, 1, b] * (v - s0 * abs(v) * z / g) + lp[c, 2, b] * v
    return z


@njit(cache=True, nogil=True)
def _jl_zstep(law, lp, c, b, z0, v, h):
    """The friction state after h [s] from z0 with the sliding velocity v [m/s] held.

    The exact solution of the state equation for constant v (an exponential update),
    stable for any relaxation rate: LuGre dz/dt = v - a z with a = sigma0 |v| / g(v)
    gives z0 + h phi1(-a h) (v - a z0), phi1(x) = (e^x - 1)/x; Dahl with
    u = 1 - mu sgn(v) / mu_C has du/dt = -k |u|^alpha sgn(u), k = sigma |v| / mu_C, so
    u = u0 exp(-k h) (alpha = 1) or |u| = (|u0|^(1-alpha) + (alpha - 1) k h)^(1/(1-alpha)).
    """
    if law == _LAW_LUGRE:
        mc = lp[c, 3, b]
        x = v / lp[c, 5, b]
        g = mc + (lp[c, 4, b] - mc) * math.exp(-x * x)
        a = lp[c, 0, b] * abs(v) / g
        y = a * h
        phi = (1.0 - math.exp(-y)) / y if y > 1e-8 else 1.0 - 0.5 * y
        return z0 + h * phi * (v - a * z0)
    if v == 0.0:
        return z0
    mc = lp[c, 1, b]
    al = lp[c, 2, b]
    s = 1.0 if v > 0.0 else -1.0
    u0 = 1.0 - z0 * s / mc
    k = lp[c, 0, b] * abs(v) / mc
    if al == 1.0:
        u = u0 * math.exp(-k * h)
    elif u0 == 0.0:
        u = 0.0
    else:
        au = (abs(u0) ** (1.0 - al) + (al - 1.0) * k * h) ** (1.0 / (1.0 - al))
        u = au if u0 > 0.0 else -au
    return s * mc * (1.0 - u)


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
    Q, W, AK, Z, modes, sig, Minv, Mk, ndof, nkin,
    sp_a, sp_b, sp_ra, sp_rb, sp_k, sp_c, sp_phi0,
    tq_n, tq_r, tq_sig,
    cl_a, cl_b, cl_ra, cl_rb, cl_irm, cl_rm, cl_sig, cl_law, cl_lp,
    F, cl_dw, cl_tau, sp_tau, dE, scr_A, scr_x, scr_idx, status, n_stuck, energy, negf, b0, b1,
):
    """Generalised forces F (accelerations are F * Minv), element torques and energy rates
    for frozen modes, members b0 <= b < b1.

    Q, W, AK, F, Minv: extended rows (ndof clusters, nkin prescribed clusters, ground),
    shape (ndof + nkin + 1, B). Z (ncl, B): the friction state of clutches with a dynamic
    law (unused for the others). dE rows: per clutch dissipation rate, damper loss rate,
    source power [W]. Members with status != 0 are skipped in the constraint solve;
    n_stuck: number of stuck clutches over the members (0 skips the solve);
    energy = False skips the energy rates (dE is left untouched). negf (ncl, B) keeps the
    lowest friction coefficient a static law gave while sliding (it is clamped at zero);
    for the linear law :func:`_jl_run` tracks it at every step's stage 1 instead (keeping
    this loop lean).
    """
    nrow = F.shape[0]
    ncl = cl_a.shape[0]
    for r in range(nrow):
        for b in range(b0, b1):
            F[r, b] = 0.0
    if energy:
        for r in range(dE.shape[0]):
            for b in range(b0, b1):
                dE[r, b] = 0.0
    for e in range(sp_a.shape[0]):
        ia = sp_a[e]
        ib = sp_b[e]
        for b in range(b0, b1):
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
        for b in range(b0, b1):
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
            for b in range(b0, b1):
                ra = cl_ra[c, b]
                rb = cl_rb[c, b]
                dv = rb * W[ib, b] - ra * W[ia, b]
                cl_dw[c, b] = dv
                m = modes[c, b]
                sgn = (1.0 if m == 1 else 0.0) - (1.0 if m == -1 else 0.0)
                # clamped at zero; negf for the linear law is tracked in _jl_run's event pass
                mu = max(cl_lp[c, 0, b] + cl_lp[c, 1, b] * cl_rm[c, b] * abs(dv), 0.0)
                tau = -sgn * cl_irm[c, b] * max(sig[s, b], 0.0) * mu
                cl_tau[c, b] = tau
                F[ib, b] += rb * tau
                F[ia, b] -= ra * tau
        elif law == _LAW_LUGRE or law == _LAW_DAHL:
            for b in range(b0, b1):
                ra = cl_ra[c, b]
                rb = cl_rb[c, b]
                dv = rb * W[ib, b] - ra * W[ia, b]
                cl_dw[c, b] = dv
                tau = 0.0
                if modes[c, b] != 2:
                    mu = _jl_dyn_mu(law, cl_lp, c, b, Z[c, b], cl_rm[c, b] * dv)
                    tau = -cl_irm[c, b] * max(sig[s, b], 0.0) * mu
                cl_tau[c, b] = tau
                F[ib, b] += rb * tau
                F[ia, b] -= ra * tau
        else:
            for b in range(b0, b1):
                ra = cl_ra[c, b]
                rb = cl_rb[c, b]
                dv = rb * W[ib, b] - ra * W[ia, b]
                cl_dw[c, b] = dv
                m = modes[c, b]
                tau = 0.0
                if m == 1 or m == -1:
                    mu = _jl_mu(law, cl_lp, c, b, cl_rm[c, b] * abs(dv))
                    if mu < 0.0:  # clamped at zero (NaN, an unknown law code, passes: diverged)
                        negf[c, b] = min(negf[c, b], mu)
                        mu = 0.0
                    tau = -m * cl_irm[c, b] * max(sig[s, b], 0.0) * mu
                cl_tau[c, b] = tau
                F[ib, b] += rb * tau
                F[ia, b] -= ra * tau
    if n_stuck > 0:
        for b in range(b0, b1):
            m = _ZERO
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
            for b in range(b0, b1):
                dE[c, b] = -cl_tau[c, b] * cl_dw[c, b]
        for k in range(ndof, ndof + nkin):
            for b in range(b0, b1):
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
    m = _ZERO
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
def _jl_kin_rows(W, AK, sig, dsig, kin_sig, kin_scale, ndof, b0, b1):
    """Speeds and accelerations of the prescribed clusters (rows ndof..) from the signals."""
    for k in range(kin_sig.shape[0]):
        s = kin_sig[k]
        for b in range(b0, b1):
            W[ndof + k, b] = kin_scale[k, b] * sig[s, b]
            AK[ndof + k, b] = kin_scale[k, b] * dsig[s, b]



# --- the model and scratch arrays travel as tuples (static indices, see _jl_run) -------------
# mdl: 0 Minv, 1 Mk, 2 ndof, 3 nkin, 4 sp_a, 5 sp_b, 6 sp_ra, 7 sp_rb, 8 sp_k, 9 sp_c, 10 sp_phi0,
# 11 tq_n, 12 tq_r, 13 tq_sig, 14 cl_a, 15 cl_b, 16 cl_ra, 17 cl_rb, 18 cl_irm, 19 cl_rm,
# 20 cl_peak, 21 cl_sig, 22 cl_law, 23 cl_lp, 24 kin_sig, 25 kin_scale, 26 sig_ops,
# 27 sig_bounds, 28 sig_par
# scr: scr_A, scr_x, scr_r, scr_idx (the small dense solves)
# wk: AK, F, dE, sp_tau, Qs, Ws, Zs, dvs, cl_dw, cl_tau, stack, dstack (stage work arrays)
# ms: ms0, mds0, msh, mdsh, msl, mdsl (signals of members re-stepped to an event)


@njit(cache=True, nogil=True)
def _jl_ev(mdl, scr, Q, W, AK, Z, modes, sig, F, cl_dw, cl_tau, sp_tau, dE, status, n_stuck, energy, negf,
           b0, b1):
    """:func:`_jl_eval` with the model tuple."""
    _jl_eval(Q, W, AK, Z, modes, sig, mdl[0], mdl[1], mdl[2], mdl[3],
             mdl[4], mdl[5], mdl[6], mdl[7], mdl[8], mdl[9], mdl[10], mdl[11], mdl[12], mdl[13],
             mdl[14], mdl[15], mdl[16], mdl[17], mdl[18], mdl[19], mdl[21], mdl[22], mdl[23],
             F, cl_dw, cl_tau, sp_tau, dE, scr[0], scr[1], scr[3], status, n_stuck, energy, negf, b0, b1)


@njit(cache=True, nogil=True)
def _jl_sig(mdl, t, val, der, stack, dstack, left, b0, b1):
    _jl_signals(t, mdl[26], mdl[27], mdl[28], val, der, stack, dstack, left, _NO, b0, b1)


@njit(cache=True, nogil=True)
def _jl_kin(mdl, W, AK, sig, dsig, b0, b1):
    _jl_kin_rows(W, AK, sig, dsig, mdl[24], mdl[25], mdl[2], b0, b1)


@njit(cache=True, nogil=True)
def _jl_rk4(mdl, scr, wk, b0, b1, t0, h, Q, W, E, Z, oQ, oW, oE, oZ, dw1, sigh, dsigh, sigl, dsigl, modes,
            nq, status, n_stuck, energy, has_dyn, negf):
    """One classical RK4 step of length h [s] from t0 for members b0 <= b < b1, modes frozen.

    On entry wk's F and dE hold the evaluation at (t0, Q, W, Z) (stage 1) and dw1 its
    w_rel; the new state is written to oQ, oW, oE (if energy) and oZ (if has_dyn).
    Friction states of dynamic laws take the exponential update of :func:`_jl_zstep`
    with the stage velocity in place of the RK4 increments (stage 2 and 3: h/2 with the
    previous stage's v, stage 4: h with stage 3's, the step: h with the RK4 mean of v).
    """
    AK, F, dE, sp_tau, Qs, Ws, Zs, dvs, cl_dw, cl_tau, stack, dstack = wk
    Minv = mdl[0]
    ndof = mdl[2]
    cl_rm = mdl[19]
    cl_law = mdl[22]
    cl_lp = mdl[23]
    ncl = cl_law.shape[0]
    nE = dE.shape[0]
    _jl_sig(mdl, t0 + 0.5 * h, sigh, dsigh, stack, dstack, _NO, b0, b1)
    _jl_sig(mdl, t0 + h, sigl, dsigl, stack, dstack, _YES, b0, b1)
    for st in range(1, 5):
        wgt = h / 6.0 if (st == 1 or st == 4) else h / 3.0
        hs = 0.5 * h if st < 3 else h  # offset of the next stage
        src_W = W if st == 1 else Ws
        for r in range(nq):
            for b in range(b0, b1):
                kval = src_W[r, b]
                oQ[r, b] = (Q[r, b] if st == 1 else oQ[r, b]) + wgt * kval
                Qs[r, b] = Q[r, b] + hs * kval
        for d in range(ndof):
            for b in range(b0, b1):
                kval = F[d, b] * Minv[d, b]
                oW[d, b] = (W[d, b] if st == 1 else oW[d, b]) + wgt * kval
                Ws[d, b] = W[d, b] + hs * kval
        if energy:
            for r in range(nE):
                for b in range(b0, b1):
                    oE[r, b] = (E[r, b] if st == 1 else oE[r, b]) + wgt * dE[r, b]
        if has_dyn:
            for c in range(ncl):
                law = cl_law[c]
                if law != _LAW_LUGRE and law != _LAW_DAHL:
                    continue
                for b in range(b0, b1):
                    dvst = dw1[c, b] if st == 1 else cl_dw[c, b]
                    dvs[c, b] = (dvs[c, b] if st > 1 else 0.0) + (wgt / h) * dvst
                    if st < 4:
                        Zs[c, b] = _jl_zstep(law, cl_lp, c, b, Z[c, b], cl_rm[c, b] * dvst, hs)
        if st == 4:
            break
        if st < 3:
            _jl_kin(mdl, Ws, AK, sigh, dsigh, b0, b1)
            _jl_ev(mdl, scr, Qs, Ws, AK, Zs, modes, sigh, F, cl_dw, cl_tau, sp_tau, dE, status, n_stuck, energy,
                   negf, b0, b1)
        else:
            _jl_kin(mdl, Ws, AK, sigl, dsigl, b0, b1)
            _jl_ev(mdl, scr, Qs, Ws, AK, Zs, modes, sigl, F, cl_dw, cl_tau, sp_tau, dE, status, n_stuck, energy,
                   negf, b0, b1)
    if has_dyn:
        for c in range(ncl):
            law = cl_law[c]
            dyn = law == _LAW_LUGRE or law == _LAW_DAHL
            for b in range(b0, b1):
                oZ[c, b] = _jl_zstep(law, cl_lp, c, b, Z[c, b], cl_rm[c, b] * dvs[c, b], h) if dyn else Z[c, b]


@njit(cache=True, nogil=True)
def _jl_sub(mdl, scr, wk, ms, b, t0, h, Qa, Wa, Ea, Za, Qo, Wo, Eo, Zo, mdw, mtau, modes, nq, status, energy,
            has_dyn, negf):
    """Member b re-stepped: one RK4 step of length h from (t0, state a) into state o.

    The prescribed speeds of o are set left-sided at t0 + h (ms's msl holds the
    left-sided signals at t0 + h on return).
    """
    ms0, mds0, msh, mdsh, msl, mdsl = ms
    AK, F, dE, sp_tau = wk[0], wk[1], wk[2], wk[3]
    stack, dstack = wk[10], wk[11]
    _jl_sig(mdl, t0, ms0, mds0, stack, dstack, _NO, b, b + 1)
    _jl_kin(mdl, Wa, AK, ms0, mds0, b, b + 1)
    _jl_ev(mdl, scr, Qa, Wa, AK, Za, modes, ms0, F, mdw, mtau, sp_tau, dE, status, _ONE, energy, negf, b, b + 1)
    _jl_rk4(mdl, scr, wk, b, b + 1, t0, h, Qa, Wa, Ea, Za, Qo, Wo, Eo, Zo, mdw, msh, mdsh, msl, mdsl, modes, nq,
            status, _ONE, energy, has_dyn, negf)
    _jl_kin(mdl, Wo, AK, msl, mdsl, b, b + 1)


@njit(cache=True, nogil=True)
def _jl_capacity(mdl, c, b, Fn):
    """Static capacity peak i F_n r_m mu(0) of clutch c, member b [N*m] (mu(0) clamped at zero)."""
    return mdl[20][c, b] * mdl[18][c, b] * max(Fn, 0.0) * max(_jl_mu(mdl[22][c], mdl[23], c, b, 0.0), 0.0)


@njit(cache=True, nogil=True)
def _jl_excess(mdl, c, b, Fn, tau):
    """How far a stuck clutch's torque tau [N*m] is beyond what it holds (> 0: it cannot). [N*m]"""
    return abs(tau) - _jl_capacity(mdl, c, b, Fn) * (1.0 + _CAPACITY_RTOL) - _TORQUE_ATOL


@njit(cache=True, nogil=True)
def _jl_gval(k, b, modes, sig, mdw, mtau, mdl, wscale):
    """Event function k of member b (> 0 before the event, <= 0 once it happened).

    k = 2c: clutch c's mode function: m w_rel + _CROSSING_WTOL wscale while sliding
    (w_rel past zero: stick; the offset keeps a clutch that has just started sliding from
    w_rel = 0 from firing on rounding), minus :func:`_jl_excess` while stuck (breakaway);
    k = 2c + 1: F_n - _FORCE_ATOL while closed (opening), _FORCE_ATOL - F_n while free
    (closing; the reference integrator's threshold).
    """
    c = k // 2
    m = modes[c, b]
    law = mdl[22][c]
    Fn = sig[mdl[21][c], b]
    if k % 2 == 1:
        return _FORCE_ATOL - Fn if m == 2 else Fn - _FORCE_ATOL
    if law == _LAW_LUGRE or law == _LAW_DAHL:
        return 1.0
    if m == 1 or m == -1:
        return m * mdw[c, b] + _CROSSING_WTOL * wscale
    if m == 0:
        return -_jl_excess(mdl, c, b, Fn, mtau[c, b])
    return 1.0


@njit(cache=True, nogil=True)
def _jl_copy(src, dst, b):
    for r in range(src.shape[0]):
        dst[r, b] = src[r, b]


@njit(cache=True, nogil=True)
def _jl_resolve(mdl, scr, wk, b, t, Q, W, E, Z, sig, dsig, modes, crossing, breakaway, mdw, mtau, cand, status,
                negf, ev_time, ev_comp, ev_kind, ev_mode, ev_count):
    """Modelica's mode resolution of member b at time t [s], as the reference integrator's.

    State: columns b of Q, W, E, Z (the prescribed speeds of W set from ``sig``, the
    right-sided signals at t). crossing: a clutch whose w_rel zero was just located
    (stuck even if a rounding error remains); breakaway: a stuck clutch whose torque was
    just located at its capacity (released at a ratio above 1 - 1e-9). Opens, closes and
    sticks first, then releases the stuck clutch most over its capacity until none is
    (a stick released at once is a reversal, a closing at zero slip released at once a
    closing in the slip direction). Returns True if a mode changed.
    """
    Minv = mdl[0]
    ndof = mdl[2]
    cl_a, cl_b, cl_ra, cl_rb = mdl[14], mdl[15], mdl[16], mdl[17]
    cl_sig, cl_law = mdl[21], mdl[22]
    ncl = cl_law.shape[0]
    AK, F, dE, sp_tau = wk[0], wk[1], wk[2], wk[3]
    _jl_ev(mdl, scr, Q, W, AK, Z, modes, sig, F, mdw, mtau, sp_tau, dE, status, _ONE, _NO, negf, b, b + 1)
    wscale = 1.0
    for d in range(ndof):
        wscale = max(wscale, 1.0 + abs(W[d, b]))
    changed = False
    for c in range(ncl):
        cand[c] = 0
        cand[ncl + c] = modes[c, b]  # the mode on entry
        Fn = sig[cl_sig[c], b]
        closed = Fn > _FORCE_ATOL or (abs(Fn) <= _FORCE_ATOL and dsig[cl_sig[c], b] > 0.0)
        m = modes[c, b]
        dv = mdw[c, b]
        law = cl_law[c]
        if law == _LAW_LUGRE or law == _LAW_DAHL:  # no stick mode: open and close only
            if not closed and m != 2:
                modes[c, b] = 2
                Z[c, b] = 0.0  # unloaded bristles
                _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, _EV_OPEN, _MODE_OPEN)
                changed = True
            elif closed and m == 2:
                modes[c, b] = 1 if dv >= 0.0 else -1
                _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, _EV_CLOSE, modes[c, b])
                changed = True
            continue
        if not closed:
            if m != 2:
                modes[c, b] = 2
                _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, _EV_OPEN, _MODE_OPEN)
                changed = True
        elif m == 2:
            if abs(dv) > 1e-9 * wscale:
                modes[c, b] = 1 if dv > 0.0 else -1
                _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, _EV_CLOSE, modes[c, b])
            else:
                modes[c, b] = 0
                cand[c] = 2
            changed = True
        elif (m == 1 or m == -1) and (c == crossing or m * dv <= 1e-9 * wscale):
            modes[c, b] = 0
            cand[c] = 1
            changed = True
    for sweep in range(ncl + 1):
        n_st = 0
        for c in range(ncl):
            n_st += 1 if modes[c, b] == 0 else 0
        if n_st == 0:
            break
        if not _jl_project(b, W, modes, Minv, ndof, cl_a, cl_b, cl_ra, cl_rb, scr[0], scr[1], scr[2], scr[3], E):
            status[b] = _STATUS_TIEUP
            return True
        _jl_ev(mdl, scr, Q, W, AK, Z, modes, sig, F, mdw, mtau, sp_tau, dE, status, _ONE, _NO, negf, b, b + 1)
        if status[b] != 0:
            return True
        worst = _NONE
        worst_ex = 0.0
        for c in range(ncl):
            if modes[c, b] != 0:
                continue
            Fn = sig[cl_sig[c], b]
            ex = _jl_excess(mdl, c, b, Fn, mtau[c, b])
            # a located breakaway releases down to 1e-9 of the capacity below the threshold
            # (the root finder's rounding in the torque), anything else only beyond it
            limit = -1e-9 * _jl_capacity(mdl, c, b, Fn) - _TORQUE_ATOL if c == breakaway else 0.0
            if ex > limit and (worst < 0 or ex > worst_ex):
                worst = c
                worst_ex = ex
        if worst < 0:
            break
        c = worst
        modes[c, b] = -1 if mtau[c, b] > 0.0 else 1
        why = cand[c]
        cand[c] = 0
        changed = True
        if why == 1 and modes[c, b] == cand[ncl + c]:
            continue  # w_rel within rounding of zero and slipping on the same way: no switch
        kind = _EV_REVERSE if why == 1 else (_EV_CLOSE if why == 2 else _EV_BREAKAWAY)
        _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, kind, modes[c, b])
    for c in range(ncl):
        if cand[c] != 0:
            _jl_log(ev_time, ev_comp, ev_kind, ev_mode, ev_count, b, t, c, _EV_STICK if cand[c] == 1 else _EV_CLOSE,
                    _MODE_STUCK)
    return changed


@njit(cache=True, nogil=True)
def _jl_locate(mdl, scr, wk, ms, b, ta, tb, tol, Qa, Wa, Ea, Za, Qe, We, Ee, Ze, Q, W, E, Z, mdw, mtau, ga, gb,
               cand, modes, nq, status, energy, has_dyn, negf, ev_time, ev_comp, ev_kind, ev_mode, ev_count):
    """Locate member b's events inside (ta, tb], switch there and re-step to tb.

    On entry columns b of (Qa, Wa, Ea, Za) hold the state at ta (overwritten) and of
    (Q, W, E, Z) the state at tb reached with the current modes. Every event function
    (:func:`_jl_gval`) that is > 0 at ta and <= 0 at tb has its root found by the
    Illinois method on the member re-stepped from ta (one RK4 step of the trial length,
    so the function is as accurate as the integrator), to a bracket of ``tol`` [s]; the
    member is stepped to the earliest root (its upper bracket end, where the event has
    happened), resolved there (:func:`_jl_resolve`) and stepped on to tb with the new
    modes; repeated for events later in the step. Returns True if a switch was made.
    A bracket that did not halve in an Illinois step is bisected next (a force step
    makes the closing function jump).
    """
    ms0, mds0, msl, mdsl = ms[0], ms[1], ms[4], ms[5]
    AK, F, dE, sp_tau = wk[0], wk[1], wk[2], wk[3]
    stack, dstack = wk[10], wk[11]
    ncl = mdl[22].shape[0]
    nk = 2 * ncl
    located = False
    ndof = mdl[2]
    for it in range(2 * ncl + 4):
        wscale = 1.0
        for d in range(ndof):
            wscale = max(wscale, 1.0 + abs(Wa[d, b]))
        _jl_sig(mdl, ta, ms0, mds0, stack, dstack, _NO, b, b + 1)
        _jl_kin(mdl, Wa, AK, ms0, mds0, b, b + 1)
        _jl_ev(mdl, scr, Qa, Wa, AK, Za, modes, ms0, F, mdw, mtau, sp_tau, dE, status, _ONE, _NO, negf, b, b + 1)
        for k in range(nk):
            ga[k] = _jl_gval(k, b, modes, ms0, mdw, mtau, mdl, wscale)
        _jl_sig(mdl, tb, msl, mdsl, stack, dstack, _YES, b, b + 1)
        _jl_kin(mdl, W, AK, msl, mdsl, b, b + 1)
        _jl_ev(mdl, scr, Q, W, AK, Z, modes, msl, F, mdw, mtau, sp_tau, dE, status, _ONE, _NO, negf, b, b + 1)
        for k in range(nk):
            gb[k] = _jl_gval(k, b, modes, msl, mdw, mtau, mdl, wscale)
        te = math.inf
        kmin = -1
        for k in range(nk):
            if not (ga[k] > 0.0 and gb[k] <= 0.0):
                continue
            lo, hi, glo, ghi = ta, tb, ga[k], gb[k]
            side = 0
            bisect = False
            for _ in range(200):
                width = hi - lo
                if width <= tol or lo >= te:  # found, or later than an earlier event
                    break
                tm = 0.5 * (lo + hi) if bisect else (lo * ghi - hi * glo) / (ghi - glo)
                if not (lo < tm < hi):
                    tm = 0.5 * (lo + hi)
                _jl_sub(mdl, scr, wk, ms, b, ta, tm - ta, Qa, Wa, Ea, Za, Qe, We, Ee, Ze, mdw, mtau, modes, nq,
                        status, _NO, has_dyn, negf)
                _jl_ev(mdl, scr, Qe, We, AK, Ze, modes, msl, F, mdw, mtau, sp_tau, dE, status, _ONE, _NO, negf,
                       b, b + 1)
                gm = _jl_gval(k, b, modes, msl, mdw, mtau, mdl, wscale)
                if gm <= 0.0:
                    hi, ghi = tm, gm
                    if side == -1:
                        glo *= 0.5
                    side = -1
                else:
                    lo, glo = tm, gm
                    if side == 1:
                        ghi *= 0.5
                    side = 1
                # a jump (a force step) or a flat function: bisect when the bracket did not halve
                bisect = hi - lo > 0.5 * width
            if hi < te:
                te = hi
                kmin = k
        if kmin < 0:
            break
        located = True
        c = kmin // 2
        m = modes[c, b]
        crossing = c if (kmin % 2 == 0 and (m == 1 or m == -1)) else -1
        breakaway = c if (kmin % 2 == 0 and m == 0) else -1
        if te < tb:
            _jl_sub(mdl, scr, wk, ms, b, ta, te - ta, Qa, Wa, Ea, Za, Qe, We, Ee, Ze, mdw, mtau, modes, nq,
                    status, energy, has_dyn, negf)
        else:
            _jl_copy(Q, Qe, b)
            _jl_copy(W, We, b)
            _jl_copy(E, Ee, b)
            _jl_copy(Z, Ze, b)
        _jl_sig(mdl, te, ms0, mds0, stack, dstack, _NO, b, b + 1)
        _jl_kin(mdl, We, AK, ms0, mds0, b, b + 1)
        _jl_resolve(mdl, scr, wk, b, te, Qe, We, Ee, Ze, ms0, mds0, modes, crossing, breakaway, mdw, mtau, cand,
                    status, negf, ev_time, ev_comp, ev_kind, ev_mode, ev_count)
        _jl_copy(Qe, Qa, b)
        _jl_copy(We, Wa, b)
        _jl_copy(Ee, Ea, b)
        _jl_copy(Ze, Za, b)
        ta = te
        if status[b] != 0:
            break
        if tb - ta > tol:
            _jl_sub(mdl, scr, wk, ms, b, ta, tb - ta, Qa, Wa, Ea, Za, Q, W, E, Z, mdw, mtau, modes, nq,
                    status, energy, has_dyn, negf)
        else:
            _jl_copy(Qa, Q, b)
            _jl_copy(Wa, W, b)
            _jl_copy(Ea, E, b)
            _jl_copy(Za, Z, b)
            break
    return located


@njit(cache=True, nogil=True)
def _jl_run(
    n_steps, dt, n_sub, ndof, nkin,
    Q_io, W_io, E_io, Z_io, modes, Minv, Mk, kin_sig, kin_scale,
    sp_a, sp_b, sp_ra, sp_rb, sp_k, sp_c, sp_phi0,
    tq_n, tq_r, tq_sig,
    cl_a, cl_b, cl_ra, cl_rb, cl_irm, cl_rm, cl_peak, cl_sig, cl_law, cl_lp,
    sig_ops, sig_bounds, sig_par, sig_depth,
    out, rec, ev_time, ev_comp, ev_kind, ev_mode, ev_count, status, t_fail, speed_limit, energy,
    kin_angles, negf,
):
    """Integrate n_steps of dt for all members; write every n_sub-th state to out.

    State (modified in place): Q_io, W_io extended rows (ndof + nkin + 1, B) -- cluster,
    prescribed-cluster and ground angles and speeds; E_io (ncl + 2, B); Z_io (ncl, B) the
    friction states of dynamic-law clutches; modes (ncl, B).
    Minv: 1/M on cluster rows, 0 on prescribed and ground rows.
    out: (n_out, n_rec, B), the raw rows rec (in RawLayout order, then one row per
    clutch for Z). energy = False skips the energy integrals (E stays as given);
    kin_angles = False skips integrating the prescribed clusters' angles (when no element
    or output reads them). negf (ncl, B) receives the lowest friction coefficient a static
    law gave while sliding (< 0: it was clamped at zero).

    Each step: the stage-1 evaluation at t (all members); members whose event functions
    changed sign over the previous step are re-stepped to the located event, switched
    there and stepped on to t (:func:`_jl_locate`); switches due exactly at t (a signal
    stepping on the grid, the first instant) are resolved at t; output; one lockstep RK4
    step of all members.
    """
    nrow, nb = Q_io.shape
    ncl = cl_a.shape[0]
    nsp = sp_a.shape[0]
    nsig = sig_bounds.shape[0]
    nE = ncl + 2
    nq = ndof + (nkin if kin_angles else 0)  # integrated angle rows
    depth = max(sig_depth, 1)
    has_dyn = _NO
    for c in range(ncl):
        if cl_law[c] == _LAW_LUGRE or cl_law[c] == _LAW_DAHL:
            has_dyn = _YES
    mdl = (Minv, Mk, ndof, nkin, sp_a, sp_b, sp_ra, sp_rb, sp_k, sp_c, sp_phi0, tq_n, tq_r, tq_sig,
           cl_a, cl_b, cl_ra, cl_rb, cl_irm, cl_rm, cl_peak, cl_sig, cl_law, cl_lp, kin_sig, kin_scale,
           sig_ops, sig_bounds, sig_par)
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
    ms = (np.zeros((nsig, nb)), np.zeros((nsig, nb)), np.zeros((nsig, nb)), np.zeros((nsig, nb)),
          np.zeros((nsig, nb)), np.zeros((nsig, nb)))
    Q = Q_io
    W = W_io
    E = E_io
    Z = Z_io
    accQ = Q_io.copy()
    accW = W_io.copy()
    accE = E_io.copy()
    accZ = Z_io.copy()
    Qe = Q_io.copy()  # a member's state at a trial or event time
    We = W_io.copy()
    Ee = E_io.copy()
    Ze = Z_io.copy()
    AK = np.zeros((nrow, nb))
    F = np.zeros((nrow, nb))
    dw0 = np.zeros((ncl, nb))  # w_rel and clutch torques at the step start (stage 1)
    tau0 = np.zeros((ncl, nb))
    mdw = np.zeros((ncl, nb))  # the same for a member re-stepped to an event
    mtau = np.zeros((ncl, nb))
    sp_tau = np.zeros((nsp, nb))
    dE = np.zeros((nE, nb))
    wk = (AK, F, dE, sp_tau, np.zeros((nrow, nb)), np.zeros((nrow, nb)), np.zeros((ncl, nb)),
          np.zeros((ncl, nb)), np.zeros((ncl, nb)), np.zeros((ncl, nb)), stack, dstack)
    flag = np.zeros(nb, dtype=np.int64)
    sl = 2 * ndof + 2 * nkin  # first clutch row of out
    nlay = sl + 5 * ncl + nsp + 2  # rows of the raw layout; Z rows follow
    scr = (np.zeros((max(ncl, 1), max(ncl, 1))), np.zeros(max(ncl, 1)), np.zeros(max(ncl, 1)),
           np.zeros(max(ncl, 1), dtype=np.int64))
    ga = np.zeros(max(2 * ncl, 1))
    gb = np.zeros(max(2 * ncl, 1))
    cand = np.zeros(2 * max(ncl, 1), dtype=np.int64)  # per clutch: why stuck, mode on entry
    tol = 1e-10 * dt  # event-time bracket [s]
    n_out = out.shape[0]
    n_stuck = _ZERO
    for c in range(ncl):
        for b in range(nb):
            n_stuck += 1 if modes[c, b] == 0 else 0

    # every buffer gets the constant signals once; later calls skip them
    _jl_signals(0.0, sig_ops, sig_bounds, sig_par, sig0, dsig0, stack, dstack, _NO, _YES, 0, nb)
    _jl_signals(0.0, sig_ops, sig_bounds, sig_par, sig1, dsig1, stack, dstack, _NO, _YES, 0, nb)
    _jl_signals(0.0, sig_ops, sig_bounds, sig_par, sigh, dsigh, stack, dstack, _NO, _YES, 0, nb)
    _jl_signals(0.0, sig_ops, sig_bounds, sig_par, sigl, dsigl, stack, dstack, _NO, _YES, 0, nb)
    for i in range(3):
        _jl_signals(0.0, sig_ops, sig_bounds, sig_par, ms[2 * i], ms[2 * i + 1], stack, dstack, _NO, _YES, 0, nb)
    for n in range(n_steps + 1):
        t = n * dt
        sig0, sig1 = sig1, sig0
        dsig0, dsig1 = dsig1, dsig0
        if n == 0:  # later steps set them at the end of the previous step
            _jl_kin_rows(W, AK, sig0, dsig0, kin_sig, kin_scale, ndof, 0, nb)
        _jl_ev(mdl, scr, Q, W, AK, Z, modes, sig0, F, dw0, tau0, sp_tau, dE, status, n_stuck, energy, negf, 0, nb)
        if has_dyn:  # a closed dynamic-law clutch reports the sign of w_rel as its mode
            for c in range(ncl):
                if cl_law[c] == _LAW_LUGRE or cl_law[c] == _LAW_DAHL:
                    for b in range(nb):
                        if modes[c, b] != 2:
                            modes[c, b] = 1 if dw0[c, b] >= 0.0 else -1
        # --- switches: inside the last step (located) and at t -------------------------
        # one pass over every clutch of every member (branch-free for the linear law): a
        # member is looked at only if an event function changed sign or a switch is due
        n_flag = 0
        for c in range(ncl):
            s = cl_sig[c]
            law = cl_law[c]
            dyn = law == _LAW_LUGRE or law == _LAW_DAHL
            for b in range(nb):
                Fn = sig0[s, b]
                closed = (Fn > _FORCE_ATOL) | ((abs(Fn) <= _FORCE_ATOL) & (dsig0[s, b] > 0.0))
                Fl = sigl[s, b]  # left-sided at t (from the last step)
                m = modes[c, b]
                if law == _LAW_LINEAR:
                    mu_s = cl_lp[c, 0, b]
                    # the lowest mu the law gave while sliding, at the step's stage 1
                    sl2 = 1.0 if (m == 1) | (m == -1) else 0.0
                    negf[c, b] = min(negf[c, b], sl2 * (mu_s + cl_lp[c, 1, b] * cl_rm[c, b] * abs(dw0[c, b])))
                else:
                    mu_s = _jl_mu(law, cl_lp, c, b, 0.0) if m == 0 else 0.0
                cap = cl_peak[c, b] * cl_irm[c, b] * max(Fn, 0.0) * max(mu_s, 0.0)
                # stuck and no longer held (the breakaway function, _jl_excess)
                slips = (m == 0) & (abs(tau0[c, b]) - cap * (1.0 + _CAPACITY_RTOL) - _TORQUE_ATOL > 0.0)
                inside = (n > 0) & ((((m == 1) | (m == -1)) & (not dyn) & (m * dw0[c, b] <= 0.0))
                                    | ((m == 2) & (Fl > _FORCE_ATOL)) | ((m != 2) & (Fl <= _FORCE_ATOL)))
                need = slips | ((m == 2) & closed) | ((m != 2) & (not closed)) | inside
                if c == 0:
                    flag[b] = 1 if need else 0
                else:
                    flag[b] |= 1 if need else 0
                n_flag += 1 if need else 0
        changed = False
        for b in range(nb if n_flag > 0 else 0):
            if flag[b] == 0 or status[b] != 0:
                continue
            for sweep in range(2):  # 0: events inside the last step, 1: at t
                hit = False
                for c in range(ncl):
                    law = cl_law[c]
                    Fn = sig0[cl_sig[c], b]
                    closed = Fn > _FORCE_ATOL or (abs(Fn) <= _FORCE_ATOL and dsig0[cl_sig[c], b] > 0.0)
                    m = modes[c, b]
                    if sweep == 0:
                        Fl = sigl[cl_sig[c], b]
                        if (m == 2 and Fl > _FORCE_ATOL) or (m != 2 and Fl <= _FORCE_ATOL):
                            hit = True
                        elif (m == 1 or m == -1) and law != _LAW_LUGRE and law != _LAW_DAHL:
                            hit = hit or m * dw0[c, b] <= 0.0
                    elif (m == 2) == closed:
                        hit = True
                    if m == 0:
                        hit = hit or _jl_excess(mdl, c, b, Fn, tau0[c, b]) > 0.0
                if not hit or (sweep == 0 and n == 0):
                    continue
                if sweep == 0:
                    Ea = accE if energy else Ee
                    done = _jl_locate(mdl, scr, wk, ms, b, t - dt, t, tol, accQ, accW, Ea,
                                      accZ, Qe, We, Ee, Ze, Q, W, E, Z, mdw, mtau, ga, gb, cand, modes, nq, status,
                                      energy, has_dyn, negf, ev_time, ev_comp, ev_kind, ev_mode, ev_count)
                else:
                    done = _jl_resolve(mdl, scr, wk, b, t, Q, W, E, Z, sig0, dsig0, modes, _NONE, _NONE, mdw, mtau,
                                       cand, status, negf, ev_time, ev_comp, ev_kind, ev_mode, ev_count)
                # stage 1 of the coming step again, for this member
                _jl_kin_rows(W, AK, sig0, dsig0, kin_sig, kin_scale, ndof, b, b + 1)
                _jl_ev(mdl, scr, Q, W, AK, Z, modes, sig0, F, dw0, tau0, sp_tau, dE, status, _ONE, energy, negf,
                       b, b + 1)
                changed = changed or done
                if status[b] != 0:
                    t_fail[b] = t
                    break
        if changed:
            n_stuck = _ZERO
            for c in range(ncl):
                for b in range(nb):
                    n_stuck += 1 if modes[c, b] == 0 else 0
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
                elif r < nlay:
                    src, k = E, r - sl - 4 * ncl - nsp
                else:
                    src, k = Z, r - nlay
                for b in range(nb):
                    out[i, j, b] = src[k, b]
        if n == n_steps:
            break
        # --- one RK4 step of every member (modes frozen); stage 1 is the evaluation above ---
        _jl_rk4(mdl, scr, wk, 0, nb, t, dt, Q, W, E, Z, accQ, accW, accE, accZ, dw0, sigh, dsigh, sigl, dsigl,
                modes, nq, status, n_stuck, energy, has_dyn, negf)
        Q, accQ = accQ, Q
        W, accW = accW, W
        if energy:
            E, accE = accE, E
        if has_dyn:
            Z, accZ = accZ, Z
        _jl_signals(t + dt, sig_ops, sig_bounds, sig_par, sig1, dsig1, stack, dstack, _NO, _NO, 0, nb)
        _jl_kin_rows(W, AK, sig1, dsig1, kin_sig, kin_scale, ndof, 0, nb)
        # --- end of step: divergence ---------------------------------------------------
        t1 = t + dt
        n_flag = 0
        for d in range(ndof):
            for b in range(nb):
                ok = (abs(W[d, b]) <= speed_limit) & (abs(Q[d, b]) < math.inf)
                if d == 0:
                    flag[b] = 0 if ok else 1
                else:
                    flag[b] |= 0 if ok else 1
                n_flag += 0 if ok else 1
        for b in range(nb if n_flag > 0 else 0):
            if flag[b] == 0 or status[b] != 0:
                continue
            status[b] = _STATUS_DIVERGED
            t_fail[b] = t1
            for d in range(nq):
                Q[d, b] = 0.0
            for d in range(ndof):
                W[d, b] = 0.0
    # hand the final state back in the caller's arrays
    for r in range(nrow):
        for b in range(nb):
            Q_io[r, b] = Q[r, b]
            W_io[r, b] = W[r, b]
    for r in range(nE):
        for b in range(nb):
            E_io[r, b] = E[r, b]
    for r in range(ncl):
        for b in range(nb):
            Z_io[r, b] = Z[r, b]
