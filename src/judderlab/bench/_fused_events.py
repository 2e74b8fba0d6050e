"""The clutch's stick and breakaway located inside a step of the fused bench kernel (numba; a template).

The lockstep steps (:mod:`judderlab.bench._fused_steps`) keep the clutch mode over a
step; where a member's mode changes inside it, :func:`judderlab.bench._fused_kernel._jlb_chunk`
re-steps that member alone with these (cheaply: one clutch, one re-step):

* the stick (:func:`_jlb_stick`: a sliding clutch whose w_rel = w - W_m reached or
  crossed zero): the member is re-stepped from the step start with the slip law
  continued past w_rel = 0 (:func:`_jlb_acc_smooth`, :func:`_jlb_step_smooth`: the
  lockstep step used |w_rel|, whose kink spoils the end values), the crossing is the
  root of the cubic Hermite interpolant of w_rel (:func:`_jlb_crossing`, error O(dt^4)), and the member is stepped
  to it and, if the clutch holds there, carried stuck to the step end (else it reverses
  there and is re-stepped sliding the other way), so its stick time agrees with the
  engine's located one to the RK4 error;
* the breakaway (growth mode only, :func:`_jlb_breakaway`): while stuck the disc turns
  with the motor, so the torque holding it is known in closed form over the step and its
  crossing of the capacity is found by the engine's Illinois iteration; the member is
  released there and re-stepped sliding to the step end, so a member that sticks and
  slips again follows the engine's path to round-off. (In the bench's own mode,
  breakaways come after the measurement and are switched at step starts.)

A template, as :mod:`judderlab.bench._fused_kernel` is (its functions evaluate the
friction law): the copy that runs is generated for the laws registered then and imports
the generated copy of :mod:`judderlab.bench._fused_steps`.
"""

from __future__ import annotations

import math

from numba import njit

import judderlab._numba_load  # noqa: F401  (cached kernels load without numba's compiler set-up)

from judderlab.bench._fused_force import _jlb_force  # noqa: E402
from judderlab.friction.registry import kernel_module as _kernel_module  # noqa: E402

#: the modules whose kernels these call (see judderlab._codegen.instantiate)
_CODEGEN_USES = ("judderlab.bench._fused_force", "judderlab.bench._fused_steps")

# the friction coefficient from the generated copy of the steps, for the laws registered now
_jlb_mu = _kernel_module("judderlab.bench._fused_steps")._jlb_mu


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


@njit(cache=True, nogil=True)
def _jlb_stick(law, lp, n_lp, b, t, dt, Wm, mode, theta, w, qa, d0, Fp0, Fph, Fpl, K, C, irm, rm, invJ, peak, f_t,
               f_y, f_scale):
    """Member b, sliding (mode[b] = +-1), whose w_rel = w - W_m reached zero in the lockstep
    step from t to t + dt [s]: its stick located inside the step.

    The member is re-stepped from the step start (angle qa [rad], w_rel d0 [rad/s]; the
    step's forces Fp0, Fph, Fpl = max(F_n, 0) [N] at t, t + dt/2, t + dt) with the slip law
    continued smoothly past w_rel = 0 (the lockstep step used |w_rel|, whose kink spoils
    the end values), the crossing is the root of the cubic Hermite interpolant of w_rel
    through both ends with their slopes (error O(dt^4)), and the member is stepped to it by
    RK4 and carried stuck (w = W_m, theta' = W_m) to the step end, if the clutch holds it
    there (the engine's thresholds); else the stick is a reversal: the disc slides on the
    other way from the crossing, re-stepped to the step end.

    Returns (stuck, te, qe): 1, the stick time te [s] and the angle qe [rad] there
    (theta[b] <- the angle carried stuck to the step end; the caller makes the member
    stuck); 2, t + dt and NaN where the re-step is not finite (stuck at the step end, not
    located); 0 where it does not stick - continued smoothly it keeps sliding (the kink of
    |w_rel| made the lockstep stages cross), or it reverses (mode[b] <- the new direction)
    - with theta[b], w[b] <- the state at the step end.
    """
    t1 = t + dt
    sgn = 1.0 if mode[b] == 1 else -1.0
    wa = d0 + Wm
    q1, w1 = _jlb_step_smooth(law, lp, n_lp, b, qa, wa, Wm, sgn, dt, Fp0, Fph, Fpl, K, C, irm, rm, invJ)
    a0 = _jlb_acc_smooth(law, lp, n_lp, b, qa, wa, Wm, sgn, Fp0, K, C, irm, rm, invJ)
    a1 = _jlb_acc_smooth(law, lp, n_lp, b, q1, w1, Wm, sgn, Fpl, K, C, irm, rm, invJ)
    d1 = w1 - Wm
    if sgn * d1 + 1e-12 * (1.0 + abs(w1)) > 0.0 and math.isfinite(d1):
        theta[b] = q1  # continued smoothly it does not reach zero in this step: it keeps sliding
        w[b] = w1
        return 0, math.nan, math.nan
    if not (math.isfinite(d1) and math.isfinite(a0) and math.isfinite(a1)):
        return 2, t1, math.nan
    te = _jlb_crossing(t, dt, d0, d1, a0, a1)
    h = te - t
    Fe, _ = _jlb_force(te, f_t, f_y, True, f_scale)
    Fm, _ = _jlb_force(t + 0.5 * h, f_t, f_y, False, f_scale)
    qe, _ = _jlb_step_smooth(law, lp, n_lp, b, qa, wa, Wm, sgn, h, Fp0, max(Fm, 0.0), max(Fe, 0.0), K, C, irm, rm,
                             invJ)
    Fr, _ = _jlb_force(te, f_t, f_y, False, f_scale)
    tau_hold = K * qe + C[b] * Wm
    cap = peak * irm * max(Fr, 0.0) * max(_jlb_mu(law, lp, n_lp, b, 0.0), 0.0)
    newm = -1 if tau_hold > 0 else 1
    if abs(tau_hold) - cap * (1.0 + 1e-12) - 1e-12 > 0.0 and newm != mode[b]:
        mode[b] = newm
        Fq, _ = _jlb_force(te + 0.5 * (t1 - te), f_t, f_y, False, f_scale)
        theta[b], w[b] = _jlb_step_smooth(law, lp, n_lp, b, qe, Wm, Wm, float(newm), t1 - te, max(Fr, 0.0),
                                          max(Fq, 0.0), Fpl, K, C, irm, rm, invJ)
        return 0, math.nan, math.nan
    theta[b] = qe + Wm * (t1 - te)
    return 1, te, qe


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
