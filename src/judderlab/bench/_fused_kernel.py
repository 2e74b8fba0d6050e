"""Fused, allocation-free RK4 kernel of the judder bench engagement (numba; arrays only).

Private; :func:`judderlab.bench.run.run_bench` calls it through
:mod:`judderlab.bench.fast`. It integrates the one topology of the bench
(:func:`judderlab.bench.preset.bench_network`)::

    motor (speed source, constant W_m) --clutch--> disc J --bar K--> ground
                                                        \\--brake C--> ground

with exactly the scheme and the stick/slip semantics of the engine's batched kernel
(:mod:`judderlab.drivetrain._kernel`, itself checked against the event-located reference
integrator): classical RK4 with the clutch mode frozen over a step; at the start of a
step the clutch opens when F_n <= 0, closes (slipping in the direction of w_rel, or stuck
if w_rel = 0) when it gets a force, and a stuck clutch breaks loose when the torque
holding the disc, K theta + C w, exceeds peak i r_m F_n mu(0); at the end of a step a
sliding clutch whose w_rel = w - W_m reached or crossed zero sticks at the crossing
located inside the step (see below); a stick undone at the very next step start is a reversal, not a stick. The
equations of one member (clutch a = motor, b = disc, so w_rel = w - W_m):

    theta' = w
    J w'   = -K theta - C w - m i r_m max(F_n, 0) mu(r_m |w - W_m|)   (m = +-1 sliding, 0 free)
    w'     = 0                                                      (stuck: w = W_m)

What is fused: the four RK4 stages of a member are one pass over the batch (state in
registers, the normal force - the same table for every member - evaluated once per
stage time), the members run in lockstep in chunks (the inner loop over the chunk's
members vectorises), and the chunks run in parallel (``prange``). Nothing is recorded but
the bar angle on the output grid inside the two measurement windows, the first stick
before the opening, the run status and the failure time: what the damping estimators
and the escalation need. The RK4 passes let the compiler fuse multiply-adds
(``fastmath={"contract"}``, no reassociation): the results equal the engine's to
round-off (about 1e-13 rad on the angle), not bit for bit.

Why no event localisation inside the step (the engine's kernel has it). Every switch
this single clutch makes either falls on a step point or cannot change what is
recorded:

* closing: the normal-force table starts at (0 s, 0 N) rising, so the clutch closes
  right-sided at t = 0, a step point, slipping (the disc is at rest, the motor turns);
* opening: F_n falls linearly to zero at the table's last point; while it falls the
  clutch slides (|w_rel| is about the motor speed), so its torque -m i r_m max(F_n, 0)
  mu is continuous and reaches zero at that point whether the mode switches there or
  at the next step start - the motion is the same (the default protocol's point, 2.31
  s, is also a step point at dt = 1 ms and 2 ms);
* stick (the disc catching the motor) ends the measurement: the coupled window closes
  one output interval before the first stick and the engagement counts as diverged for
  the damping escalation (:mod:`judderlab.bench.escalation`), so nothing after it -
  later breakaways and reversals - enters R. The stick itself is located inside the
  step all the same (cheaply: one clutch, one re-step; see the stick block of
  :func:`_jlb_chunk`): the member is re-stepped from the step start with the slip law
  continued past w_rel = 0, the crossing is the root of the cubic Hermite interpolant
  of w_rel (error O(dt^4)), and the member is stepped to it and, if the clutch holds
  there, carried stuck to the step end (else it reverses there and is re-stepped
  sliding the other way), so its stick time agrees with the engine's located one to
  the RK4 error. Breakaways after a stick (never measured) are switched at step starts.

A protocol or model where the clutch's switches matter beyond this (several clutches,
opening while stuck) runs on the engine's kernel (:func:`judderlab.drivetrain.simulate_batch`),
whose events are located inside the step.

The growth mode (:func:`_jlb_growth_fused`, the fast path of the judder maps,
:func:`judderlab.analysis.timedomain.simulate_growth`) measures stick-slip too: there
the breakaways are located inside the step as well (:func:`_jlb_breakaway`: while stuck
the disc turns with the motor, so the torque holding it is known in closed form over
the step and its crossing of the capacity is found by the engine's Illinois iteration),
the member is released there and re-stepped sliding to the step end, so a member that
sticks and slips again follows the engine's path to round-off. Nothing is recorded:
per member the kernel keeps the running sums of Eq. (1) of
:mod:`judderlab.analysis.timedomain` over whole periods of the bar angle inside the
window (:func:`_jlb_period_sums`), the stuck flag and the status, and returns the
growth rate and amplitude - O(B) memory whatever the window. The normal force is a
table times a factor (the maps' held clamp load, ``Product(Constant(F_n), Table)`` in
the engine, evaluated in the same order), which with J, K, i r_m, r_m and the peak
factor may differ from one lockstep chunk to the next.

mu clamping: as in the engine's kernel, a law's friction coefficient below zero is
clamped at zero (no torque rather than a torque driving the disc the wrong way);
``mu_min`` returns per member the lowest value the law gave at a stage-1 evaluation
while sliding (< 0: clamped), for the result's warning.

Friction-law codes and parameter layouts are the engine's, from the registry
(:mod:`judderlab.friction.registry`: each law's kernel parameters, e.g. linear (mu0,
gradient), polynomial (n, c_0..c_{n-1}), table (n, v_0..v_{n-1}, mu_0..mu_{n-1})); ``lp``
has shape (P, B).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

import judderlab._numba_load  # noqa: F401  (cached kernels load without numba's compiler set-up)

from judderlab.friction.registry import law_dispatch as _law_dispatch  # noqa: E402

# friction laws: codes and dispatch generated from the registry (judderlab.friction.registry);
# run the kernel through for_registered_laws(), compiled for the laws registered then
_LAWS = _law_dispatch()
_law_mu = _LAWS.law_mu
LAW_LINEAR = _LAWS.CODES["linear"]
KNOWN_LAWS = tuple(code for code in _LAWS.CODES.values() if code not in _LAWS.DYNAMIC)
STATUS_OK, STATUS_DIVERGED = 0, 1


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


@njit(cache=True, nogil=True)
def _jlb_acc_smooth(law, lp, n_lp, b, theta, w, Wm, sgn, Fp, K, C, irm, rm, invJ):
    """Disc acceleration sliding in direction sgn with mu(r_m sgn w_rel) continued past w_rel = 0."""
    mu = max(_jlb_mu(law, lp, n_lp, b, rm * sgn * (w - Wm)), 0.0)
    return (-sgn * irm * Fp * mu - K * theta - C[b] * w) * invJ


@njit(cache=True, nogil=True)
def _jlb_step_smooth(law, lp, n_lp, b, q, v, Wm, sgn, h, Fp0, Fph, Fpl, K, C, irm, rm, invJ):
    """One RK4 step of length h of a sliding member with :func:`_jlb_acc_smooth`."""
    a1 = _jlb_acc_smooth(law, lp, n_lp, b, q, v, Wm, sgn, Fp0, K, C, irm, rm, invJ)
    v2 = v + 0.5 * h * a1
    a2 = _jlb_acc_smooth(law, lp, n_lp, b, q + 0.5 * h * v, v2, Wm, sgn, Fph, K, C, irm, rm, invJ)
    v3 = v + 0.5 * h * a2
    a3 = _jlb_acc_smooth(law, lp, n_lp, b, q + 0.5 * h * v2, v3, Wm, sgn, Fph, K, C, irm, rm, invJ)
    v4 = v + h * a3
    a4 = _jlb_acc_smooth(law, lp, n_lp, b, q + h * v3, v4, Wm, sgn, Fpl, K, C, irm, rm, invJ)
    return q + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4), v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)


@njit(cache=True, nogil=True)
def _jlb_crossing(t, dt, d0, d1, a0, a1):
    """Time [s] in (t, t + dt] where w_rel crosses zero: the root of the cubic Hermite
    interpolant of w_rel [rad/s] from its values d0, d1 and slopes a0, a1 [rad/s^2] at
    both ends of the step (error O(dt^4), as the RK4 step's), by Newton's method from
    the linear interpolation, kept inside the step."""
    x = d0 / (d0 - d1) if d0 != d1 else 1.0
    m0 = a0 * dt
    m1 = a1 * dt
    for _ in range(12):
        x2 = x * x
        x3 = x2 * x
        p = (2 * x3 - 3 * x2 + 1) * d0 + (x3 - 2 * x2 + x) * m0 + (-2 * x3 + 3 * x2) * d1 + (x3 - x2) * m1
        dp = (6 * x2 - 6 * x) * d0 + (3 * x2 - 4 * x + 1) * m0 + (-6 * x2 + 6 * x) * d1 + (3 * x2 - 2 * x) * m1
        if dp == 0.0:
            break
        step = p / dp
        x = min(max(x - step, 0.0), 1.0)
        if abs(step) < 1e-13:
            break
    return t + dt * x


@njit(cache=True, nogil=True, inline="always")
def _jlb_mu(law, lp, n_lp, b, v):
    """Friction coefficient of member b at sliding speed v [m/s]: the registry's generated
    dispatch over the static laws (each law's kernel evaluation, inlined; n_lp unused)."""
    return _law_mu(law, lp[:, b], v)


def for_registered_laws():
    """This module compiled for the friction laws registered now (a generated copy, see
    :func:`judderlab.friction.registry.kernel_module`); run the kernel from it."""
    from judderlab.friction.registry import kernel_module

    return kernel_module(__name__)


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


@njit(cache=True, nogil=True)
def _jlb_chunk(n_steps, dt, n_sub, law, n_lp, J, K, irm, rm, peak, Wm_, C, lp, f_t, f_y,
               c_lo, c_hi, f_lo, f_hi, speed_limit, out_c, out_f, stick_time, status, t_fail, mu_min,
               f_scale, locate, g_i0, g_i1, g_dt, g_P, g_growth, g_amp, g_stuck):
    """Integrate the members of one chunk (all arrays are the chunk's views).

    f_scale: factor on the normal-force table [-]. locate: breakaways located inside the
    step as the engine's kernel does (:func:`_jlb_breakaway`; else switched at step
    starts). g_P (nb,) given (else empty): the growth mode (:func:`_jlb_growth_fused`): per
    member the period sums of the bar angle over output samples g_i0 .. g_i1 - 1 in
    periods of g_P[b] samples, g_growth, g_amp (Eq. (1) of :mod:`judderlab.analysis.timedomain`,
    output spacing g_dt [s]) and g_stuck (stuck at an output sample from g_i0 on).
    """
    nb = Wm_.shape[0]
    grow = g_P.shape[0] > 0  # periods given: the growth mode
    ng = nb if grow else 0
    a_j = np.zeros(ng, dtype=np.int64)  # samples of the current period so far
    a_k = np.zeros(ng, dtype=np.int64)  # whole periods so far
    a_ref = np.zeros(ng)  # the period's first sample (the sums are taken about it)
    a_s1 = np.zeros(ng)
    a_s2 = np.zeros(ng)
    a_y0 = np.zeros(ng)  # ln RMS of the first period (the regression sums are taken about it)
    a_sy = np.zeros(ng)
    a_sky = np.zeros(ng)
    a_last = np.zeros(ng)
    for b in range(ng):
        g_stuck[b] = 0
    st_t = np.full(nb if locate else 0, -math.inf)  # time [s] and angle [rad] the member last stuck at
    st_q = np.zeros(nb if locate else 0)
    invJ = 1.0 / J
    theta = np.zeros(nb)
    w = np.zeros(nb)
    mode = np.full(nb, 2, dtype=np.int64)  # 2 free, +-1 sliding, 0 stuck
    stuck_at = np.full(nb, -1, dtype=np.int64)
    stick_step = np.full(nb, -1, dtype=np.int64)
    flag = np.zeros(nb, dtype=np.int64)
    dw0 = np.zeros(nb)  # w_rel at the start of the current step (for the stick)
    q0 = np.zeros(nb)  # the bar angle at the step start (re-stepping a member to its stick)
    # _jlb_rk4_sliding's scratch and (linear law) each member's gradient times r_m
    stages = (np.empty(nb), np.empty(nb), np.empty(nb), np.empty(nb), np.empty(nb), np.empty(nb),
              np.empty(nb if law == LAW_LINEAR else 0))
    if law == LAW_LINEAR:
        for b in range(nb):
            stages[6][b] = lp[1, b] * rm
    for b in range(nb):
        stick_time[b] = math.nan
        status[b] = STATUS_OK
        t_fail[b] = math.inf
        mu_min[b] = 0.0
    n_ok = nb  # members still running (status ok), and how many of them are stuck / free
    n_stuck = 0
    n_free = nb
    way = 2  # _jlb_same_way(mode) of the current modes (2: to be found again, after a mode may have changed)
    # the normal force at the start of step 0 (right-sided), later at t_prev + dt as the engine
    Fn0, dFn0 = _jlb_force(0.0, f_t, f_y, False, f_scale)
    for n in range(n_steps + 1):
        t = n * dt
        closed = Fn0 > 0.0 or (Fn0 == 0.0 and dFn0 > 0.0)
        # --- start of step: open / close / breakaway (scalar code, rarely taken) --------
        # a member needs it if stuck, or free while the force is on, or not free while off
        need = n_stuck > 0 or (n_free > 0 if closed else n_free < n_ok)
        if need:
            way = 2  # the modes may change here: _jlb_same_way again
        for b in range(nb if need else 0):
            m = mode[b]
            if status[b] != 0 or not (m == 0 or (m == 2) == closed):
                continue
            m_old = m
            Wm = Wm_[b]
            for sweep in range(2):
                changed = False
                if not closed:
                    if m != 2:
                        m = 2
                        changed = True
                elif m == 2:
                    dv = w[b] - Wm
                    if abs(dv) > 1e-9 * (1.0 + abs(w[b]) + abs(Wm)):
                        m = 1 if dv > 0 else -1
                    else:
                        m = 0
                        stuck_at[b] = -1
                        if locate:
                            st_t[b] = t
                            st_q[b] = theta[b]
                    changed = True
                elif m == 0:
                    tau0 = K * theta[b] + C[b] * w[b]  # the torque holding the disc on the motor
                    cap = peak * irm * Fn0 * max(_jlb_mu(law, lp, n_lp, b, 0.0), 0.0)
                    ex = abs(tau0) - cap
                    if locate:  # the engine's threshold (_jl_excess)
                        ex = abs(tau0) - cap * (1.0 + 1e-12) - 1e-12
                    if ex > (0.0 if locate else 1e-12 * cap):
                        m = -1 if tau0 > 0 else 1
                        if locate and n > 0:
                            ta = t - dt if st_t[b] <= t - dt else st_t[b]
                            qa = q0[b] if st_t[b] <= t - dt else st_q[b]
                            m = _jlb_breakaway(law, lp, n_lp, b, ta, qa, t, dt, m, theta, w, Wm, K, C, irm, rm,
                                               invJ, peak, f_t, f_y, f_scale)
                        if stuck_at[b] == n - 1 and stick_step[b] == n - 1:
                            stick_time[b] = math.nan  # a reversal replaces the stick just logged
                            stick_step[b] = -1
                        stuck_at[b] = -1
                        changed = True
                if not changed:
                    break
                mode[b] = m
                if m == 0:
                    w[b] = Wm  # inelastic projection onto w_rel = 0
            m = mode[b]
            n_stuck += (1 if m == 0 else 0) - (1 if m_old == 0 else 0)
            n_free += (1 if m == 2 else 0) - (1 if m_old == 2 else 0)
        # --- output: the bar angle inside the windows ---------------------------------
        if n % n_sub == 0:
            i = n // n_sub
            if c_lo <= i <= c_hi:
                for b in range(nb):
                    out_c[b, i - c_lo] = theta[b]
            if f_lo <= i <= f_hi:
                for b in range(nb):
                    out_f[b, i - f_lo] = theta[b]
            if grow and i >= g_i0:
                _jlb_period_sums(i < g_i1, theta, mode, status, g_P, g_stuck, a_j, a_k, a_ref, a_s1, a_s2, a_y0,
                                 a_sy, a_sky, a_last)
        if n == n_steps:
            break
        Fh, _ = _jlb_force(t + 0.5 * dt, f_t, f_y, False, f_scale)
        Fl, _ = _jlb_force(t + dt, f_t, f_y, True, f_scale)
        Fp0 = max(Fn0, 0.0)
        Fph = max(Fh, 0.0)
        Fpl = max(Fl, 0.0)
        # --- the four RK4 stages and the end-of-step checks, one pass ----------------
        if law == LAW_LINEAR and n_free == nb:  # every member running, every clutch open
            n_flag = _jlb_rk4_free(dt, K, irm, rm, invJ, Wm_, C, lp, -0.0 * irm * Fp0, speed_limit, theta, w, dw0,
                                   flag, mu_min, q0)
        elif law == LAW_LINEAR and n_free == 0 and n_stuck == 0 and n_ok == nb and (
                (way := _jlb_same_way(mode) if way == 2 else way) != 0):
            n_flag = _jlb_rk4_sliding(dt, K, irm, rm, invJ, Wm_, C, lp, Fp0, Fph, Fpl, speed_limit, theta, w,
                                      float(way), 1.0, dw0, flag, mu_min, q0, *stages)
        elif law == LAW_LINEAR:
            n_flag = _jlb_rk4_linear(dt, K, irm, rm, invJ, Wm_, C, lp, Fp0, Fph, Fpl, speed_limit,
                                     theta, w, mode, dw0, flag, mu_min, q0)
        else:
            n_flag = _jlb_rk4_law(dt, law, n_lp, K, irm, rm, invJ, Wm_, C, lp, Fp0, Fph, Fpl, speed_limit,
                                  theta, w, mode, dw0, flag, mu_min, q0)
        Fn0, dFn0 = _jlb_force(t + dt, f_t, f_y, False, f_scale)
        if n_flag == 0:
            continue
        way = 2  # the members flagged below may change mode
        t1 = t + dt
        for b in range(nb):
            if flag[b] == 0 or status[b] != 0:
                continue
            if flag[b] & 1:
                status[b] = STATUS_DIVERGED
                n_ok -= 1
                n_stuck -= 1 if mode[b] == 0 else 0
                n_free -= 1 if mode[b] == 2 else 0
                t_fail[b] = t1
                theta[b] = 0.0
                w[b] = 0.0
                continue
            # the clutch reached w_rel = 0 inside the step: it sticks there. The member is
            # re-stepped from the step start with the slip law continued smoothly past
            # w_rel = 0 (the lockstep step used |w_rel|, whose kink spoils the end values),
            # the crossing is the root of the cubic Hermite interpolant of w_rel through
            # both ends with their slopes (error O(dt^4)), and the member is stepped to it
            # by RK4 and carried stuck (w = W_m, theta' = W_m) to the step end.
            Wm = Wm_[b]
            d0 = dw0[b]  # w_rel at the step start
            sgn = 1.0 if mode[b] == 1 else -1.0
            qa, wa = q0[b], d0 + Wm
            q1, w1 = _jlb_step_smooth(law, lp, n_lp, b, qa, wa, Wm, sgn, dt, Fp0, Fph, Fpl, K, C, irm, rm, invJ)
            a0 = _jlb_acc_smooth(law, lp, n_lp, b, qa, wa, Wm, sgn, Fp0, K, C, irm, rm, invJ)
            a1 = _jlb_acc_smooth(law, lp, n_lp, b, q1, w1, Wm, sgn, Fpl, K, C, irm, rm, invJ)
            d1 = w1 - Wm
            te = t1
            if sgn * d1 + 1e-12 * (1.0 + abs(w1)) > 0.0 and math.isfinite(d1):
                # continued smoothly the clutch does not reach zero in this step (the kink
                # of |w_rel| made the lockstep stages cross): it keeps sliding
                theta[b] = q1
                w[b] = w1
                continue
            if math.isfinite(d1) and math.isfinite(a0) and math.isfinite(a1):
                te = _jlb_crossing(t, dt, d0, d1, a0, a1)
                h = te - t
                Fe, _ = _jlb_force(te, f_t, f_y, True, f_scale)
                Fm, _ = _jlb_force(t + 0.5 * h, f_t, f_y, False, f_scale)
                qe, _ = _jlb_step_smooth(law, lp, n_lp, b, qa, wa, Wm, sgn, h, Fp0, max(Fm, 0.0), max(Fe, 0.0), K, C,
                                         irm, rm, invJ)
                # held at te? (the engine's thresholds) If not, the stick is a reversal: the
                # disc slides on the other way from te, re-stepped to the step end
                Fr, _ = _jlb_force(te, f_t, f_y, False, f_scale)
                tau_hold = K * qe + C[b] * Wm
                cap = peak * irm * max(Fr, 0.0) * max(_jlb_mu(law, lp, n_lp, b, 0.0), 0.0)
                newm = -1 if tau_hold > 0 else 1
                if abs(tau_hold) - cap * (1.0 + 1e-12) - 1e-12 > 0.0 and newm != mode[b]:
                    mode[b] = newm
                    Fq, _ = _jlb_force(te + 0.5 * (t1 - te), f_t, f_y, False, f_scale)
                    theta[b], w[b] = _jlb_step_smooth(law, lp, n_lp, b, qe, Wm, Wm, float(newm), t1 - te, max(Fr, 0.0),
                                                      max(Fq, 0.0), Fpl, K, C, irm, rm, invJ)
                    continue
                theta[b] = qe + Wm * (t1 - te)
                if locate:
                    st_t[b] = te
                    st_q[b] = qe
            if math.isnan(stick_time[b]):
                stick_time[b] = te
                stick_step[b] = n
            mode[b] = 0
            n_stuck += 1
            stuck_at[b] = n
            w[b] = Wm
    # --- the growth mode: Eq. (1) from the period sums ------------------------------------
    for b in range(ng):
        k = a_k[b]
        if k < 2:
            g_growth[b] = math.inf
            g_amp[b] = math.inf
            continue
        # least-squares slope of ln RMS over the period centres t_k = t_0 + (k + 1/2) P dt:
        # sum_k (k - (n-1)/2) y_k / (P dt n (n^2 - 1) / 12), with y_k taken about y_0
        span = g_P[b] * g_dt
        g_growth[b] = (a_sky[b] - 0.5 * (k - 1) * a_sy[b]) / (span * (k * (k * k - 1) / 12.0))
        g_amp[b] = math.sqrt(2.0) * a_last[b]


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
def _jlb_breakaway(law, lp, n_lp, b, ta, qa, t, dt, m, theta, w, Wm, K, C, irm, rm, invJ, peak, f_t, f_y, f_scale):
    """A stuck member found over its capacity at the step start t: its breakaway located
    inside (ta, t] as the engine's kernel locates it (:func:`judderlab.drivetrain._kernel._jl_locate`).

    Stuck from the angle qa [rad] at ta [s] (the step start, or the stick inside the
    step) the disc turns with the motor, theta = qa + W_m (t - ta), so the event function
    g = -(|K theta + C W_m| - peak i r_m F_n mu(0) (1 + 1e-12) - 1e-12) (the engine's
    thresholds, F_n left-sided) is followed by the Illinois method to a bracket of
    1e-10 dt; the member is carried stuck to the root, released there in the direction
    the holding torque gives and stepped sliding to t (:func:`_jlb_step_smooth`).
    theta[b], w[b] <- the state at t. Returns the new mode (m, the step-start switch's,
    when the capacity was already exceeded at ta: then it switches at t as before)."""
    mu_s = max(_jlb_mu(law, lp, n_lp, b, 0.0), 0.0)
    hold = C[b] * Wm
    Fa, _ = _jlb_force(ta, f_t, f_y, False, f_scale)
    Fb, _ = _jlb_force(t, f_t, f_y, True, f_scale)
    ga = -(abs(K * qa + hold) - peak * irm * max(Fa, 0.0) * mu_s * (1.0 + 1e-12) - 1e-12)
    gb = -(abs(K * theta[b] + hold) - peak * irm * max(Fb, 0.0) * mu_s * (1.0 + 1e-12) - 1e-12)
    if not (ga > 0.0 and gb <= 0.0):
        return m
    lo, hi, glo, ghi = ta, t, ga, gb
    tol = 1e-10 * dt
    side = 0
    bisect = False
    for _ in range(200):
        width = hi - lo
        if width <= tol:
            break
        tm = 0.5 * (lo + hi) if bisect else (lo * ghi - hi * glo) / (ghi - glo)
        if not (lo < tm < hi):
            tm = 0.5 * (lo + hi)
        h = tm - ta
        Fm, _ = _jlb_force(tm, f_t, f_y, True, f_scale)
        qm = qa + h / 6.0 * (Wm + 2.0 * Wm + 2.0 * Wm + Wm)
        gm = -(abs(K * qm + hold) - peak * irm * max(Fm, 0.0) * mu_s * (1.0 + 1e-12) - 1e-12)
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
        bisect = hi - lo > 0.5 * width
    te = hi
    qe = qa + (te - ta) / 6.0 * (Wm + 2.0 * Wm + 2.0 * Wm + Wm)
    sgn = -1.0 if K * qe + hold > 0.0 else 1.0
    if t - te > tol:
        Fr, _ = _jlb_force(te, f_t, f_y, False, f_scale)
        Fh, _ = _jlb_force(te + 0.5 * (t - te), f_t, f_y, False, f_scale)
        theta[b], w[b] = _jlb_step_smooth(law, lp, n_lp, b, qe, Wm, Wm, sgn, t - te, max(Fr, 0.0), max(Fh, 0.0),
                                          max(Fb, 0.0), K, C, irm, rm, invJ)
    else:
        theta[b] = qe
        w[b] = Wm
    return -1 if sgn < 0.0 else 1


@njit(cache=True, nogil=True)
def _jlb_bench_part(s, e, n_steps, dt, n_sub, law, n_lp, J, K, irm, rm, peak, Wm, C, lp, f_t, f_y, c_lo, c_hi, f_lo,
                    f_hi, speed_limit, out_c, out_f, stick_time, status, t_fail, mu_min):
    """Members s <= b < e of :func:`_jl_bench_fused` as one lockstep chunk (:func:`_jlb_chunk`
    on contiguous copies of their parameters: unit-stride loads that vectorise)."""
    _jlb_chunk(n_steps, dt, n_sub, law, n_lp, J, K, irm, rm, peak, Wm[s:e].copy(), C[s:e].copy(),
               np.ascontiguousarray(lp[:, s:e]), f_t, f_y,
               c_lo, c_hi, f_lo, f_hi, speed_limit, out_c[s:e], out_f[s:e], stick_time[s:e], status[s:e],
               t_fail[s:e], mu_min[s:e], 1.0, False, 0, 0, 1.0, np.zeros(0, dtype=np.int64), np.zeros(0),
               np.zeros(0), np.zeros(0, dtype=np.int64))  # no growth mode


@njit(cache=True, parallel=True)
def _jl_bench_fused(n_steps, dt, n_sub, law, n_lp, J, K, irm, rm, peak, Wm, C, lp, f_t, f_y,
                    c_lo, c_hi, f_lo, f_hi, speed_limit, out_c, out_f, stick_time, status, t_fail, mu_min, chunk):
    """Run every member of the batch: chunks of ``chunk`` members in parallel (see module doc).

    Wm, C (B,): motor speed [rad/s], machine damping [N*m*s/rad]; lp (P, B) law
    parameters; f_t, f_y: the normal-force table [s], [N]; c_lo..c_hi, f_lo..f_hi: output
    sample indices of the coupled and free windows; out_c (B, c_hi - c_lo + 1) and
    out_f (B, f_hi - f_lo + 1) receive the bar angle [rad] there; stick_time (B,) the
    time of the first stick that was not undone at once (NaN if none) [s]; status (B,)
    0 ok, 1 diverged (speeds beyond speed_limit or non-finite at t_fail [s]); mu_min (B,)
    the lowest friction coefficient the law gave while sliding (< 0: clamped at zero) [-].
    """
    B = Wm.shape[0]
    n_chunks = (B + chunk - 1) // chunk
    for k in prange(n_chunks):
        s = k * chunk
        e = min(s + chunk, B)
        _jlb_bench_part(s, e, n_steps, dt, n_sub, law, n_lp, J, K, irm, rm, peak, Wm, C, lp, f_t, f_y, c_lo, c_hi,
                        f_lo, f_hi, speed_limit, out_c, out_f, stick_time, status, t_fail, mu_min)


@njit(cache=True, nogil=True)
def _jlb_bench_serial(n_steps, dt, n_sub, law, n_lp, J, K, irm, rm, peak, Wm, C, lp, f_t, f_y,
                      c_lo, c_hi, f_lo, f_hi, speed_limit, out_c, out_f, stick_time, status, t_fail, mu_min, chunk):
    """:func:`_jl_bench_fused` on the calling thread, the GIL released: its chunks one after
    another, each the same :func:`_jlb_chunk` call (the same arithmetic per member), so that
    several Python threads can each run a part of a batch while others evaluate theirs
    (:func:`judderlab.bench.fast.simulate_evaluate`)."""
    B = Wm.shape[0]
    n_chunks = (B + chunk - 1) // chunk
    for k in range(n_chunks):
        s = k * chunk
        e = min(s + chunk, B)
        _jlb_bench_part(s, e, n_steps, dt, n_sub, law, n_lp, J, K, irm, rm, peak, Wm, C, lp, f_t, f_y, c_lo, c_hi,
                        f_lo, f_hi, speed_limit, out_c, out_f, stick_time, status, t_fail, mu_min)


@njit(cache=True, parallel=True)
def _jlb_growth_fused(n_steps, dt, n_sub, law, n_lp, J, K, irm, rm, peak, f_scale, c_s, c_e, Wm, C, lp, f_t, f_y,
                      speed_limit, i0, i1, out_dt, P, growth, amplitude, stuck, status, t_fail):
    """The growth mode of the map (:func:`judderlab.analysis.timedomain.simulate_growth`):
    every member integrated as :func:`_jl_bench_fused` with breakaways located inside the
    step, nothing recorded but per member the sums of Eq. (1) of
    :mod:`judderlab.analysis.timedomain` over whole periods of P[b] output samples inside
    output samples i0 .. i1 - 1 (spacing out_dt [s]).

    Chunk k is members c_s[k] .. c_e[k] - 1, run in lockstep in parallel with the other
    chunks, with its own J[k], K[k], irm[k], rm[k], peak[k] and normal-force factor
    f_scale[k] (so a batch over those runs in one launch: the caller sorts its members
    into chunks of equal values). f_t, f_y: the normal-force table [s], [-]; growth (B,)
    the slope of ln RMS [1/s] and amplitude (B,) sqrt(2) RMS of the last whole period
    [rad], +inf with fewer than two whole valid periods; stuck (B,) 1 where the clutch was
    stuck at an output sample from i0 on; status, t_fail as :func:`_jl_bench_fused`.
    """
    for k in prange(c_s.shape[0]):
        s = c_s[k]
        e = c_e[k]
        nb = e - s
        _jlb_chunk(n_steps, dt, n_sub, law, n_lp, J[k], K[k], irm[k], rm[k], peak[k], Wm[s:e].copy(), C[s:e].copy(),
                   np.ascontiguousarray(lp[:, s:e]), f_t, f_y, 1, 0, 1, 0, speed_limit, np.zeros((nb, 0)),
                   np.zeros((nb, 0)), np.zeros(nb), status[s:e], t_fail[s:e], np.zeros(nb),
                   f_scale[k], True, i0, i1, out_dt, P[s:e].copy(), growth[s:e], amplitude[s:e], stuck[s:e])
