"""One lockstep RK4 step of the members of a chunk of the fused bench kernel (numba; a template).

:func:`judderlab.bench._fused_kernel._jlb_chunk` calls one of these per step, the clutch
mode of every member frozen over the step (the start-of-step switches and the stick are
the chunk's): the four RK4 stages of each member (state in registers, the normal force -
the same table for every member - given at the three stage times, ``max(F_n, 0)``), the
loop over the members vectorising. Each writes the state at the step end and per member
a flag (1 diverged: speed beyond the limit or non-finite; 2 w_rel reached zero, by the
engine's crossing offset) and returns the flags' sum, so the chunk looks at members only
when a step flagged one:

* :func:`_jlb_rk4_linear`: the linear law mu = mu0 + mu' v, any modes (branch-free);
* :func:`_jlb_rk4_sliding`: the same when every member slides the same way;
* :func:`_jlb_rk4_free`: the same when every clutch is open (the ring-down);
* :func:`_jlb_rk4_law`: any static law of the registry, any modes.

The three linear steps give the same values bit for bit (tests/unit/bench/test_fused_kernel.py).
The RK4 passes let the compiler fuse multiply-adds (``fastmath={"contract"}``, no
reassociation): the results equal the engine's to round-off (about 1e-13 rad on the
angle), not bit for bit.

mu clamping: as in the engine's kernel, a law's friction coefficient below zero is
clamped at zero (no torque rather than a torque driving the disc the wrong way);
``mu_min`` returns per member the lowest value the law gave at a stage-1 evaluation
while sliding (< 0: clamped), for the result's warning.

Friction-law codes and parameter layouts are the engine's, from the registry
(:mod:`judderlab.friction.registry`: each law's kernel parameters, e.g. linear (mu0,
gradient), polynomial (n, c_0..c_{n-1}), table (n, v_0..v_{n-1}, mu_0..mu_{n-1})); ``lp``
has shape (P, B). This module is a template, as :mod:`judderlab.bench._fused_kernel` is:
the copy that runs is generated with the dispatch of the laws registered then
(:func:`judderlab.friction.registry.kernel_module`), and the fused kernel's generated
copy imports that copy.
"""

from __future__ import annotations

import math

from numba import njit

import judderlab._numba_load  # noqa: F401  (cached kernels load without numba's compiler set-up)

from judderlab.friction.registry import law_dispatch as _law_dispatch  # noqa: E402

# friction laws: codes and dispatch generated from the registry (judderlab.friction.registry);
# run the kernel through judderlab.bench._fused_kernel.for_registered_laws()
_LAWS = _law_dispatch()
_law_mu = _LAWS.law_mu
LAW_LINEAR = _LAWS.CODES["linear"]
KNOWN_LAWS = tuple(code for code in _LAWS.CODES.values() if code not in _LAWS.DYNAMIC)


@njit(cache=True, nogil=True, inline="always")
def _jlb_mu(law, lp, n_lp, b, v):
    """Friction coefficient of member b at sliding speed v [m/s]: the registry's generated
    dispatch over the static laws (each law's kernel evaluation, inlined; n_lp unused)."""
    return _law_mu(law, lp[:, b], v)


@njit(cache=True, nogil=True, inline="always", fastmath={"contract"})
def _jlb_acc(law, lp, n_lp, b, theta, w, Wm, sgn, moving, Fp, K, C, irm, rm, invJ):
    """Disc acceleration for a frozen clutch mode (sgn: slip direction, moving: not stuck)."""
    mu = max(_jlb_mu(law, lp, n_lp, b, rm * abs(w - Wm)), 0.0)
    tau = -sgn * irm * Fp * mu
    return (tau - K * theta - C[b] * w) * invJ * moving


@njit(cache=True, nogil=True, fastmath={"contract"})
def _jlb_rk4_linear(dt, K, irm, rm, invJ, Wm_, C, lp, Fp0, Fph, Fpl, speed_limit, theta, w, mode, dw0, flag,
                    mu_min, q0):
    """One RK4 step of every member, linear law (branch-free: vectorises); returns the flags' sum.

    flag[b]: 1 diverged (speed beyond speed_limit or non-finite), 2 w_rel reached zero.
    mu (clamped at zero) and mu_min[b] the lowest stage-1 mu while sliding, as in the module doc.
    """
    c6 = dt / 6.0
    c3 = dt / 3.0
    hh = 0.5 * dt
    n_flag = 0
    for b in range(theta.shape[0]):
        m = mode[b]
        sgn = (1.0 if m == 1 else 0.0) - (1.0 if m == -1 else 0.0)
        moving = 0.0 if m == 0 else 1.0
        Wm = Wm_[b]
        mu0 = lp[0, b]
        gv = lp[1, b] * rm
        Cb = C[b]
        q = theta[b]
        v = w[b]
        dw0[b] = v - Wm
        mu1 = mu0 + gv * abs(v - Wm)
        mu_min[b] = min(mu_min[b], sgn * sgn * mu1)
        a1 = (-sgn * irm * Fp0 * max(mu1, 0.0) - K * q - Cb * v) * invJ * moving
        q0[b] = q
        q2 = q + hh * v
        v2 = v + hh * a1
        a2 = (-sgn * irm * Fph * max(mu0 + gv * abs(v2 - Wm), 0.0) - K * q2 - Cb * v2) * invJ * moving
        q3 = q + hh * v2
        v3 = v + hh * a2
        a3 = (-sgn * irm * Fph * max(mu0 + gv * abs(v3 - Wm), 0.0) - K * q3 - Cb * v3) * invJ * moving
        q4 = q + dt * v3
        v4 = v + dt * a3
        a4 = (-sgn * irm * Fpl * max(mu0 + gv * abs(v4 - Wm), 0.0) - K * q4 - Cb * v4) * invJ * moving
        qn = q + c6 * v + c3 * v2 + c3 * v3 + c6 * v4
        vn = v + c6 * a1 + c3 * a2 + c3 * a3 + c6 * a4
        theta[b] = qn
        w[b] = vn
        ok = (abs(vn) <= speed_limit) & (abs(qn) < math.inf)
        # w_rel past zero by the engine's crossing offset (1e-12 of the speed scale)
        cross = (sgn * (vn - Wm) + 1e-12 * (1.0 + abs(vn)) <= 0.0) & (sgn != 0.0)
        f = (0 if ok else 1) | (2 if cross else 0)
        flag[b] = f
        n_flag += f
    return n_flag


@njit(cache=True, nogil=True, fastmath={"contract"})
def _jlb_rk4_sliding(dt, K, irm, rm, invJ, Wm_, C, lp, Fp0, Fph, Fpl, speed_limit, theta, w, sgn, moving, dw0,
                     flag, mu_min, q0, A1, A2, A3, V2, V3, V4, GV):
    """:func:`_jlb_rk4_linear` when every member slides the same way (mode = sgn = +-1, moving =
    1, given): the same expressions on the same values (sgn and moving the same for every
    member instead of taken from mode[b]), so the same operations per member, the products
    of sgn, i r_m and the forces made once per step instead of per member.

    The four stages are four passes over the members (stage k of every member, then stage
    k + 1), each stage's expression as in one pass: the stages of one member depend on each
    other, the members do not, so a pass keeps the processor on independent members instead
    of waiting for one member's chain of stages (about 20 % faster here). A1..A3 (the stages'
    accelerations) and V2..V4 (the stages' speeds) (nb,) are scratch; GV (nb,) holds each
    member's lp[1, b] * r_m (the same product, made once per chunk instead of per stage).
    """
    c6 = dt / 6.0
    c3 = dt / 3.0
    hh = 0.5 * dt
    nb = theta.shape[0]
    for b in range(nb):
        Wm = Wm_[b]
        mu0 = lp[0, b]
        gv = GV[b]
        Cb = C[b]
        q = theta[b]
        v = w[b]
        dw0[b] = v - Wm
        mu1 = mu0 + gv * abs(v - Wm)
        mu_min[b] = min(mu_min[b], sgn * sgn * mu1)
        a1 = (-sgn * irm * Fp0 * max(mu1, 0.0) - K * q - Cb * v) * invJ * moving
        q0[b] = q
        A1[b] = a1
        V2[b] = v + hh * a1
    for b in range(nb):
        Wm = Wm_[b]
        mu0 = lp[0, b]
        gv = GV[b]
        Cb = C[b]
        q = theta[b]
        v = w[b]
        q2 = q + hh * v
        v2 = V2[b]
        a2 = (-sgn * irm * Fph * max(mu0 + gv * abs(v2 - Wm), 0.0) - K * q2 - Cb * v2) * invJ * moving
        A2[b] = a2
        V3[b] = v + hh * a2
    for b in range(nb):
        Wm = Wm_[b]
        mu0 = lp[0, b]
        gv = GV[b]
        Cb = C[b]
        q = theta[b]
        v = w[b]
        q3 = q + hh * V2[b]
        v3 = V3[b]
        a3 = (-sgn * irm * Fph * max(mu0 + gv * abs(v3 - Wm), 0.0) - K * q3 - Cb * v3) * invJ * moving
        A3[b] = a3
        V4[b] = v + dt * a3
    n_flag = 0
    for b in range(nb):
        Wm = Wm_[b]
        mu0 = lp[0, b]
        gv = GV[b]
        Cb = C[b]
        q = theta[b]
        v = w[b]
        v2 = V2[b]
        v3 = V3[b]
        q4 = q + dt * v3
        v4 = V4[b]
        a4 = (-sgn * irm * Fpl * max(mu0 + gv * abs(v4 - Wm), 0.0) - K * q4 - Cb * v4) * invJ * moving
        qn = q + c6 * v + c3 * v2 + c3 * v3 + c6 * v4
        vn = v + c6 * A1[b] + c3 * A2[b] + c3 * A3[b] + c6 * a4
        theta[b] = qn
        w[b] = vn
        ok = (abs(vn) <= speed_limit) & (abs(qn) < math.inf)
        # w_rel past zero by the engine's crossing offset (1e-12 of the speed scale)
        cross = (sgn * (vn - Wm) + 1e-12 * (1.0 + abs(vn)) <= 0.0) & (sgn != 0.0)
        f = (0 if ok else 1) | (2 if cross else 0)
        flag[b] = f
        n_flag += f
    return n_flag


@njit(cache=True, nogil=True, fastmath={"contract"})
def _jlb_rk4_free(dt, K, irm, rm, invJ, Wm_, C, lp, zero, speed_limit, theta, w, dw0, flag, mu_min, q0):
    """:func:`_jlb_rk4_linear` when every member's clutch is open (mode 2: sgn = 0, moving = 1),
    the bench's ring-down: the same values to the bit, without the friction coefficient of
    the stages 2-4.

    There the friction torque -sgn i r_m F_n max(mu, 0) is exactly -0.0 (-0.0 times
    non-negative finite factors), so each stage's (tau - K theta - C w) / J, whose first
    subtraction the compiler fuses with tau's last product (fma(tau's factors, -K theta),
    the product K theta rounded), is fma(-K, theta, zero) with ``zero`` = -0.0 given at run
    time (a literal -0.0 would let the compiler fold the subtraction into -(K theta) and
    fuse that product instead): the same rounded K theta, the same sum; the second
    subtraction is fma(-C, w, .) in both, and the factor moving = 1 is exact. mu1 (stage 1)
    is computed as there for mu_min; no member crosses w_rel = 0 (sgn = 0).
    """
    c6 = dt / 6.0
    c3 = dt / 3.0
    hh = 0.5 * dt
    n_flag = 0
    for b in range(theta.shape[0]):
        Wm = Wm_[b]
        mu0 = lp[0, b]
        gv = lp[1, b] * rm
        Cb = C[b]
        q = theta[b]
        v = w[b]
        dw0[b] = v - Wm
        mu1 = mu0 + gv * abs(v - Wm)
        mu_min[b] = min(mu_min[b], 0.0 * mu1)
        a1 = (zero - K * q - Cb * v) * invJ
        q0[b] = q
        q2 = q + hh * v
        v2 = v + hh * a1
        a2 = (zero - K * q2 - Cb * v2) * invJ
        q3 = q + hh * v2
        v3 = v + hh * a2
        a3 = (zero - K * q3 - Cb * v3) * invJ
        q4 = q + dt * v3
        v4 = v + dt * a3
        a4 = (zero - K * q4 - Cb * v4) * invJ
        qn = q + c6 * v + c3 * v2 + c3 * v3 + c6 * v4
        vn = v + c6 * a1 + c3 * a2 + c3 * a3 + c6 * a4
        theta[b] = qn
        w[b] = vn
        ok = (abs(vn) <= speed_limit) & (abs(qn) < math.inf)
        f = 0 if ok else 1
        flag[b] = f
        n_flag += f
    return n_flag


@njit(cache=True, nogil=True)
def _jlb_same_way(mode):
    """For modes of -1 and +1 only: +1 or -1 when every member's clutch slides that way, else 0.

    The answer is read from the sum of the modes, so it means "every member slides that way"
    only when no member is stuck (mode 0) or free (mode 2), as at its one call (every member
    running, ``n_free == 0 and n_stuck == 0``); with other modes the sum can reach +-n
    without it (the modes (2, 0) give 1).
    """
    s = 0
    for b in range(mode.shape[0]):
        s += mode[b]
    n = mode.shape[0]
    return 1 if s == n else (-1 if s == -n else 0)


@njit(cache=True, nogil=True, fastmath={"contract"})
def _jlb_rk4_law(dt, law, n_lp, K, irm, rm, invJ, Wm_, C, lp, Fp0, Fph, Fpl, speed_limit, theta, w, mode, dw0,
                 flag, mu_min, q0):
    """As :func:`_jlb_rk4_linear` for any law code (polynomial, Stribeck, table)."""
    c6 = dt / 6.0
    c3 = dt / 3.0
    hh = 0.5 * dt
    n_flag = 0
    for b in range(theta.shape[0]):
        m = mode[b]
        sgn = (1.0 if m == 1 else 0.0) - (1.0 if m == -1 else 0.0)
        moving = 0.0 if m == 0 else 1.0
        Wm = Wm_[b]
        q = theta[b]
        v = w[b]
        dw0[b] = v - Wm
        mu1 = _jlb_mu(law, lp, n_lp, b, rm * abs(v - Wm))
        mu_min[b] = min(mu_min[b], sgn * sgn * mu1)
        a1 = (-sgn * irm * Fp0 * max(mu1, 0.0) - K * q - C[b] * v) * invJ * moving
        q0[b] = q
        q0[b] = q
        q2 = q + hh * v
        v2 = v + hh * a1
        a2 = _jlb_acc(law, lp, n_lp, b, q2, v2, Wm, sgn, moving, Fph, K, C, irm, rm, invJ)
        q3 = q + hh * v2
        v3 = v + hh * a2
        a3 = _jlb_acc(law, lp, n_lp, b, q3, v3, Wm, sgn, moving, Fph, K, C, irm, rm, invJ)
        v4 = v + dt * a3
        a4 = _jlb_acc(law, lp, n_lp, b, q + dt * v3, v4, Wm, sgn, moving, Fpl, K, C, irm, rm, invJ)
        qn = q + c6 * v + c3 * v2 + c3 * v3 + c6 * v4
        vn = v + c6 * a1 + c3 * a2 + c3 * a3 + c6 * a4
        theta[b] = qn
        w[b] = vn
        ok = (abs(vn) <= speed_limit) & (abs(qn) < math.inf)
        # w_rel past zero by the engine's crossing offset (1e-12 of the speed scale)
        cross = (sgn * (vn - Wm) + 1e-12 * (1.0 + abs(vn)) <= 0.0) & (sgn != 0.0)
        f = (0 if ok else 1) | (2 if cross else 0)
        flag[b] = f
        n_flag += f
    return n_flag
