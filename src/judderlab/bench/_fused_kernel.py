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

The kernel is five modules: this one (:func:`_jlb_chunk`, the integration of one lockstep
chunk with its mode switches, and the entry points that run the chunks),
:mod:`judderlab.bench._fused_steps` (one RK4 step of every member of a chunk),
:mod:`judderlab.bench._fused_events` (the stick and breakaway located inside a step),
:mod:`judderlab.bench._fused_force` (the normal-force table) and
:mod:`judderlab.bench._fused_growth` (the growth mode's sums of Eq. (1)).

What is fused: the four RK4 stages of a member are one pass over the batch (state in
registers, the normal force - the same table for every member - evaluated once per
stage time), the members run in lockstep in chunks (the inner loop over the chunk's
members vectorises), and the chunks run in parallel (``prange``). Nothing is recorded but
the bar angle on the output grid inside the two measurement windows, the first stick
before the opening, the run status and the failure time: what the damping estimators
and the escalation need. The results equal the engine's to round-off (about 1e-13 rad
on the angle), not bit for bit (:mod:`judderlab.bench._fused_steps`).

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
  step all the same (:func:`judderlab.bench._fused_events._jlb_stick`), so its stick
  time agrees with the engine's located one to the RK4 error. Breakaways after a stick (never measured) are switched
  at step starts.

A protocol or model where the clutch's switches matter beyond this (several clutches,
opening while stuck) runs on the engine's kernel (:func:`judderlab.drivetrain.simulate_batch`),
whose events are located inside the step.

The growth mode (:func:`_jlb_growth_fused`, the fast path of the judder maps,
:func:`judderlab.analysis.timedomain.simulate_growth`) measures stick-slip too: there
the breakaways are located inside the step as well
(:func:`judderlab.bench._fused_events._jlb_breakaway`), so a member that sticks and slips
again follows the engine's path to round-off, and nothing is recorded but the sums of
Eq. (1) per member (:mod:`judderlab.bench._fused_growth`). The normal force is a table
times a factor (the maps' held clamp load), which with J, K, i r_m, r_m and the peak
factor may differ from one lockstep chunk to the next.

Friction laws: any static law of the registry, by its code and kernel parameters
``lp`` (P, B) (:mod:`judderlab.bench._fused_steps`); a friction coefficient below zero is
clamped at zero and reported in ``mu_min``. This module is a template
(:func:`judderlab.friction.registry.kernel_module`): the copy that runs is generated with
the dispatch of the laws registered then (:func:`for_registered_laws`), and imports the
generated copies of the steps and events modules for the same laws.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

import judderlab._numba_load  # noqa: F401  (cached kernels load without numba's compiler set-up)

from judderlab.bench._fused_force import _jlb_force  # noqa: E402
from judderlab.bench._fused_growth import _jlb_growth_rates, _jlb_period_sums  # noqa: E402
from judderlab.friction.registry import kernel_module as _kernel_module  # noqa: E402

#: the modules whose kernels these call (their sources' digest is written into this
#: module's generated copy, so numba's cache of it follows theirs: judderlab._codegen.instantiate)
_CODEGEN_USES = ("judderlab.bench._fused_force", "judderlab.bench._fused_growth", "judderlab.bench._fused_steps",
                 "judderlab.bench._fused_events")

# the law-dependent parts: their generated copies for the laws registered now (as this
# module's own copy, see for_registered_laws)
_steps = _kernel_module("judderlab.bench._fused_steps")
_events = _kernel_module("judderlab.bench._fused_events")
_LAWS = _steps._LAWS
LAW_LINEAR = _steps.LAW_LINEAR
_jlb_mu = _steps._jlb_mu
_jlb_rk4_linear = _steps._jlb_rk4_linear
_jlb_rk4_sliding = _steps._jlb_rk4_sliding
_jlb_rk4_free = _steps._jlb_rk4_free
_jlb_same_way = _steps._jlb_same_way
_jlb_rk4_law = _steps._jlb_rk4_law
_jlb_stick = _events._jlb_stick
_jlb_breakaway = _events._jlb_breakaway
STATUS_OK, STATUS_DIVERGED = 0, 1


def for_registered_laws():
    """This module compiled for the friction laws registered now (a generated copy, see
    :func:`judderlab.friction.registry.kernel_module`); run the kernel from it."""
    from judderlab.friction.registry import kernel_module

    return kernel_module(__name__)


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
            # the clutch reached w_rel = 0 inside the step: it sticks there, located inside
            # the step (or, re-stepped, slides on or reverses there)
            stuck, te, qe = _jlb_stick(law, lp, n_lp, b, t, dt, Wm_[b], mode, theta, w, q0[b], dw0[b], Fp0, Fph, Fpl,
                                       K, C, irm, rm, invJ, peak, f_t, f_y, f_scale)
            if stuck == 0:
                continue
            if locate and stuck == 1:
                st_t[b] = te
                st_q[b] = qe
            if math.isnan(stick_time[b]):
                stick_time[b] = te
                stick_step[b] = n
            mode[b] = 0
            n_stuck += 1
            stuck_at[b] = n
            w[b] = Wm_[b]
    # --- the growth mode: Eq. (1) from the period sums ------------------------------------
    _jlb_growth_rates(g_P, g_dt, a_k, a_sy, a_sky, a_last, g_growth, g_amp)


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
