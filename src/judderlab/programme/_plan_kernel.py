"""One stage of the programme's time line, compiled (numba).

The engagement loop of :func:`judderlab.programme.schedule.plan_programme`: the
thermostat's warm-up slips and waits, each measured engagement's friction coefficient
(temperature map or after-cooling law, plus its scatter), its energy (Eq. (1) of
:mod:`judderlab.programme.schedule`) and the heating and cooling that follow. The same
operations in the same order as the Python loop it replaced (IEEE doubles, ``math.exp``
and ``math.log`` of the C library, no fast-math): the same bits;
``tests/unit/programme/test_plan_kernel.py`` compares it with the Python loop. The wind-up
term squares by multiplication (correctly rounded, as numpy's element-wise
:func:`judderlab.programme.schedule.engagement_energy`); the Python loop's ``x ** 2`` went
through the C library's ``pow``, 1 ulp off in about 1 of 30,000 energies.

The programme is serial in time (each engagement starts from the temperatures the
previous one left), so this runs on one core; 60,000 engagements take a few ms instead of
about 0.6 s of Python.
"""

from __future__ import annotations

import math

from numba import njit

import judderlab._numba_load  # noqa: F401  (cached kernels load without numba's compiler set-up)

__all__: list = []

#: statuses of :func:`_jl_plan_stage`
PLAN_OK, PLAN_NO_WARMUP, PLAN_BELOW_AMBIENT = 0, 1, 2


@njit(cache=True, nogil=True, inline="always")
def _jlp_bisect_right(a, x):
    """``bisect.bisect_right(a, x)`` on a sorted float array."""
    lo, hi = 0, a.size
    while lo < hi:
        mid = (lo + hi) // 2
        if x < a[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


@njit(cache=True, nogil=True, inline="always")
def _jlp_mu(plate, pk, X, cooled_below, mu_ac, ts, mu_map, state_map):
    """(mu, state) of the facing's mean law at plate temperature ``plate`` after the peak ``pk``."""
    lvl = _jlp_bisect_right(X, pk) - 1
    if lvl >= 0 and plate < cooled_below:
        return mu_ac[lvl], lvl
    if plate <= ts[0]:
        return mu_map[0], state_map
    if plate >= ts[ts.size - 1]:
        return mu_map[mu_map.size - 1], state_map
    q = _jlp_bisect_right(ts, plate) - 1
    wq = (plate - ts[q]) / (ts[q + 1] - ts[q])
    return (1.0 - wq) * mu_map[q] + wq * mu_map[q + 1], state_map


@njit(cache=True, nogil=True)
def _jl_plan_stage(state, lo, hi, target, Ta, cycle, qp, qf, tau_p, tau_f, share, Cp, Cf, i_surf, v_op,
                   impulse, torque_per_mu, two_k, X, cooled_below, ts, mu_map, mu_ac, state_map, d0, dg, speed,
                   max_warmups, r_speed, r_time, r_plate, r_fly, r_peak, r_mu, r_energy, r_state):
    """Advance one stage's engagements (d0.size of them) from ``state``.

    state : float64[6], in and out
        plate, flywheel, peak [degC], clock [s], warm-up slips, thermostat wait [s].
    r_* : the stage's slices of the schedule's arrays, written.

    Returns (status, k): PLAN_OK; PLAN_NO_WARMUP when engagement k's warm-up slip would not
    heat the plate (E <= 0) or more than ``max_warmups`` were needed; PLAN_BELOW_AMBIENT when
    the plate must cool to a target at or below the ambient.
    """
    plate, flywheel, peak, clock, warm, wait = state[0], state[1], state[2], state[3], state[4], state[5]
    status = PLAN_OK
    k_fail = -1
    for k in range(d0.size):
        while plate < lo:  # warm-up slip with the mean law
            mu, _ = _jlp_mu(plate, peak, X, cooled_below, mu_ac, ts, mu_map, state_map)
            E = i_surf * mu * v_op * impulse - (torque_per_mu * mu) * (torque_per_mu * mu) / two_k
            if not E > 0 or warm > max_warmups:
                status, k_fail = PLAN_NO_WARMUP, k
                break
            plate += share * E / Cp
            flywheel += (1.0 - share) * E / Cf
            peak = plate if plate > peak else peak  # max(peak, plate)
            plate = Ta + (plate - Ta) * qp
            flywheel = Ta + (flywheel - Ta) * qf
            clock += cycle
            warm += 1.0
        if status != PLAN_OK:
            break
        if plate > hi:
            if target <= Ta:
                status, k_fail = PLAN_BELOW_AMBIENT, k
                break
            w = 0.0 if plate <= target else tau_p * math.log((plate - Ta) / (target - Ta))  # cooling_time
            plate = target
            flywheel = Ta + (flywheel - Ta) * math.exp(-w / tau_f)
            clock += w
            wait += w
        pk = plate if plate > peak else peak  # max(peak, plate)
        mu, st = _jlp_mu(plate, pk, X, cooled_below, mu_ac, ts, mu_map, state_map)
        mu += d0[k] + dg[k] * v_op
        E = i_surf * mu * v_op * impulse - (torque_per_mu * mu) * (torque_per_mu * mu) / two_k  # Eq. (1)
        r_speed[k] = speed
        r_time[k] = clock
        r_plate[k] = plate
        r_fly[k] = flywheel
        peak = pk
        r_peak[k] = peak
        r_mu[k] = mu
        r_energy[k] = E
        r_state[k] = st
        plate += share * E / Cp
        flywheel += (1.0 - share) * E / Cf
        if plate > peak:
            peak = plate
        plate = Ta + (plate - Ta) * qp
        flywheel = Ta + (flywheel - Ta) * qf
        clock += cycle
    state[0], state[1], state[2], state[3], state[4], state[5] = plate, flywheel, peak, clock, warm, wait
    return status, k_fail
