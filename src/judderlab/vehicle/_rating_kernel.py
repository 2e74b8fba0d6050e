"""The launch rating of a batch in one compiled pass: the rating window, the judder band-pass
and the largest cycle's peak-to-peak of every member (``launch-mc``'s ratings).

The arithmetic of :func:`judderlab.vehicle.judder_metrics.rated_judder_metrics` with the
band centred on a given mode (``mode_hz``), member by member, over a block of acceleration
traces (members, samples) on the engine's common time grid:

* the rating window (:func:`~judderlab.vehicle.judder_metrics.rating_window`: take-up,
  the take-up level as the median before it, the car's motion start, lock-up less the
  margin) and :func:`~judderlab.vehicle.judder_metrics.judder_metrics`' checks, window
  clipping, filter segment and sample rate (the median step): the same comparisons and
  operations, so the same windows to the bit;
* the band-pass: the Butterworth design of ``scipy.signal.butter`` (order 2, prewarped
  bilinear transform, the same poles and zeros; sections paired as ``zpk2sos`` pairs them)
  written out, the steady-state initial conditions of ``sosfilt_zi`` in closed form, and
  ``sosfiltfilt``'s odd extension and forward-backward pass (direct form II transposed, as
  ``sosfilt``), after the least-squares line removed in closed form (``np.polyfit``
  solves the same problem by an SVD). These change the rounding, not the arithmetic's
  meaning: the amplitudes agree with the per-launch path to about 1e-13 relative (tested
  to 1e-10 in tests/unit/vehicle/test_launch_ratings.py).

Return codes of the window rule (``rule``): 0 the rating window (motion start to
lock-up - margin), 1 motion start to the end of the trace (no lock-up), 2 from take-up (the
acceleration never left its take-up level) to lock-up - margin, 3 the same to the end of
the trace, -1 not measurable (the metrics refused the window: too few samples, a
non-finite trace, a band outside the Nyquist range).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

import judderlab._numba_load  # noqa: F401  (cached kernels load without numba's compiler set-up)

_HALF_OCTAVE = math.sqrt(2.0)


@njit(cache=True, nogil=True)
def _median(values, count):
    """np.median of values[:count] (the middle order statistic, or the mean of the two)."""
    return np.median(values[:count])


@njit(cache=True, nogil=True)
def _butter_bandpass_sos(lo, hi, fs, sos):
    """Second-order sections of scipy.signal.butter(2, [lo, hi], 'bandpass', fs=fs)."""
    # normalised and prewarped as iirfilter does (fs -> 2, warped = 2 fs tan(pi Wn / fs))
    w1 = 4.0 * math.tan(math.pi * (2.0 * lo / fs) / 2.0)
    w2 = 4.0 * math.tan(math.pi * (2.0 * hi / fs) / 2.0)
    bw = w2 - w1
    wo = math.sqrt(w1 * w2)
    # buttap(2): -exp(j pi m / 4), m = -1, 1; lp2bp_zpk; bilinear_zpk (fs2 = 4)
    poles = np.empty(4, dtype=np.complex128)
    for i, m in enumerate((-1.0, 1.0)):
        p = -np.exp(1j * math.pi * m / 4.0)
        p_lp = p * bw / 2.0
        root = np.sqrt(p_lp * p_lp - wo * wo)
        poles[i] = p_lp + root
        poles[i + 2] = p_lp - root
    prod = 1.0 + 0.0j
    zp = np.empty(4, dtype=np.complex128)
    for i in range(4):
        zp[i] = (4.0 + poles[i]) / (4.0 - poles[i])
        prod = prod * (4.0 - poles[i])
    k = bw * bw * (16.0 / prod).real
    # one pole of each conjugate pair; the one nearest the unit circle goes last with the
    # zeros at z = +1 (both poles lie nearer +1 than -1), the other first with z = -1 and the gain
    up = np.empty(2, dtype=np.complex128)
    n = 0
    for i in range(4):
        if zp[i].imag > 0 and n < 2:
            up[n] = zp[i]
            n += 1
    if abs(up[0]) > abs(up[1]):
        near, far = up[0], up[1]
    else:
        near, far = up[1], up[0]
    sos[0, 0], sos[0, 1], sos[0, 2] = k, 2.0 * k, k
    sos[0, 3], sos[0, 4], sos[0, 5] = 1.0, -2.0 * far.real, far.real * far.real + far.imag * far.imag
    sos[1, 0], sos[1, 1], sos[1, 2] = 1.0, -2.0, 1.0
    sos[1, 3], sos[1, 4], sos[1, 5] = 1.0, -2.0 * near.real, near.real * near.real + near.imag * near.imag


@njit(cache=True, nogil=True)
def _sosfilt_zi(sos, zi):
    """scipy.signal.sosfilt_zi for two sections, the 2 x 2 solve in closed form."""
    scale = 1.0
    for s in range(sos.shape[0]):
        b0, b1, b2 = sos[s, 0], sos[s, 1], sos[s, 2]
        a1, a2 = sos[s, 4], sos[s, 5]
        r0, r1 = b1 - a1 * b0, b2 - a2 * b0
        det = 1.0 + a1 + a2
        zi[s, 0] = scale * ((r0 + r1) / det)
        zi[s, 1] = scale * (((1.0 + a1) * r1 - a2 * r0) / det)
        scale *= (b0 + b1 + b2) / (1.0 + a1 + a2)


@njit(cache=True, nogil=True)
def _sosfilt_inplace(sos, x, zi0, first):
    """Direct form II transposed over x (in place), state zi0 * first (as sosfilt), for the
    two sections of :func:`_butter_bandpass_sos`; coefficients and states held in locals
    (the same operations in the same order as a loop over the sections)."""
    b00, b01, b02, a01, a02 = sos[0, 0], sos[0, 1], sos[0, 2], sos[0, 4], sos[0, 5]
    b10, b11, b12, a11, a12 = sos[1, 0], sos[1, 1], sos[1, 2], sos[1, 4], sos[1, 5]
    z00 = zi0[0, 0] * first
    z01 = zi0[0, 1] * first
    z10 = zi0[1, 0] * first
    z11 = zi0[1, 1] * first
    for i in range(x.size):
        cur = x[i]
        new = b00 * cur + z00
        z00 = b01 * cur - a01 * new + z01
        z01 = b02 * cur - a02 * new
        cur = new
        new = b10 * cur + z10
        z10 = b11 * cur - a11 * new + z11
        z11 = b12 * cur - a12 * new
        x[i] = new


_MAX_STEPS = 64  # distinct sample steps of a time grid counted (np.arange * interval: about 10-20)


@njit(cache=True, nogil=True)
def _step_counts(t, max_steps=_MAX_STEPS):
    """(the distinct steps t[i+1] - t[i] of the grid, sorted; counts[k, j] how many of the
    first j steps equal the k-th), or an empty set when the grid has a non-finite step or
    more than ``max_steps`` distinct ones: the order statistics of any run of steps from the
    counts (:func:`_counted_median`)."""
    n = max(t.size - 1, 0)
    d = np.empty(n)
    for i in range(n):
        d[i] = t[i + 1] - t[i]
        if not math.isfinite(d[i]):
            return np.empty(0), np.zeros((0, n + 1), dtype=np.int64)
    vals = np.unique(d)
    if vals.size > max_steps:
        return np.empty(0), np.zeros((0, n + 1), dtype=np.int64)
    counts = np.zeros((vals.size, n + 1), dtype=np.int64)
    for i in range(n):
        k = np.searchsorted(vals, d[i])
        for j in range(vals.size):
            counts[j, i + 1] = counts[j, i]
        counts[k, i + 1] += 1
    return vals, counts


@njit(cache=True, nogil=True)
def _order_statistic(vals, counts, j0, j1, k):
    """The k-th smallest (from 0) of the steps j0 .. j1 - 1 (:func:`_step_counts`)."""
    seen = 0
    for v in range(vals.size):
        seen += counts[v, j1] - counts[v, j0]
        if seen > k:
            return vals[v]
    return np.nan


@njit(cache=True, nogil=True)
def _counted_median(vals, counts, j0, j1):
    """np.median of the steps j0 .. j1 - 1 (numba's: the middle order statistic, or the two
    middle ones' (a + b) / 2), from their counts."""
    n = j1 - j0
    if n <= 0:
        return np.nan
    half = n >> 1
    if n & 1 == 0:
        a = _order_statistic(vals, counts, j0, j1, half - 1)
        b = _order_statistic(vals, counts, j0, j1, half)
        return (a + b) / 2
    return _order_statistic(vals, counts, j0, j1, half)


@njit(cache=True, nogil=True)
def _band_pass(x, fs, lo, hi):
    """judder_metrics.band_pass(x, fs, (lo, hi), order=2) (detrended, zero phase)."""
    n = x.size
    y = x.copy()
    if n >= 2:  # least-squares line over the sample index
        sx = 0.0
        sy = 0.0
        for i in range(n):
            sx += i
            sy += y[i]
        mx = sx / n
        my = sy / n
        sxx = 0.0
        sxy = 0.0
        for i in range(n):
            sxx += (i - mx) * (i - mx)
            sxy += (i - mx) * (y[i] - my)
        slope = sxy / sxx
        intercept = my - slope * mx
        for i in range(n):
            y[i] = y[i] - (slope * i + intercept)
    sos = np.empty((2, 6))
    _butter_bandpass_sos(lo, hi, fs, sos)
    zi = np.empty((2, 2))
    _sosfilt_zi(sos, zi)
    edge = min(n - 1, 3 * int(math.ceil(fs / lo)))
    edge = max(edge, 0)
    ext = np.empty(n + 2 * edge)
    for i in range(edge):  # odd extension: 2 x[0] - x[edge - i], ..., 2 x[-1] - x[-2 - i]
        ext[i] = 2.0 * y[0] - y[edge - i]
        ext[n + edge + i] = 2.0 * y[n - 1] - y[n - 2 - i]
    for i in range(n):
        ext[edge + i] = y[i]
    _sosfilt_inplace(sos, ext, zi, ext[0])
    rev = ext[::-1].copy()
    _sosfilt_inplace(sos, rev, zi, rev[0])
    out = np.empty(n)
    for i in range(n):
        out[i] = rev[rev.size - 1 - edge - i]
    return out


@njit(cache=True, nogil=True)
def rate_rows(t, accel, gearbox, n_valid, eligible, lockup, mode_hz, rest_speed, rest_s, motion_accel,
              lockup_margin, pad_s, edge_periods, amplitude, start, end, rule, counted=True):
    """Rate every eligible member (see the module docstring); outputs filled in place:
    ``amplitude`` (NaN: not rated), ``start``/``end`` the window (NaN: none), ``rule``.
    ``counted``: the filter segment's median step and its uniformity check from the
    grid's step counts (:func:`_step_counts`, made once for the batch: the same order
    statistics as the selection over the segment's steps, False, which it replaces) where
    the grid has no more distinct steps than the batch has members (the counts, steps x
    samples, then no larger than the block of accelerations: a batch of one launch over 10^7
    samples would count 28 steps, 2.2 GB; and selecting is then as quick)."""
    buf = np.empty(t.size)
    vals, counts = (_step_counts(t, min(_MAX_STEPS, accel.shape[0])) if counted
                    else (np.empty(0), np.zeros((0, 1), dtype=np.int64)))
    by_counts = vals.size > 0
    for b in range(accel.shape[0]):
        amplitude[b] = np.nan
        start[b] = np.nan
        end[b] = np.nan
        rule[b] = -1
        if not eligible[b]:
            continue
        n = n_valid[b]
        a = accel[b]
        # take-up: the last sample at rest before the gearbox first turns (else the first sample)
        take = t[0]
        for i in range(n):
            if gearbox[b, i] > rest_speed:
                take = t[max(i - 1, 0)]
                break
        locked = not math.isnan(lockup[b])
        stop = lockup[b] - lockup_margin if locked else t[n - 1]
        # the take-up level
        cnt = np.int64(0)  # (a numpy int: a literal 0 would compile _median twice)
        for i in range(n):
            if t[i] >= take - rest_s and t[i] <= take and math.isfinite(a[i]):
                buf[cnt] = a[i]
                cnt += 1
        if cnt > 0:
            rest = _median(buf, cnt)
        else:
            best = 0
            for i in range(n):
                if abs(t[i] - take) < abs(t[best] - take):
                    best = i
            rest = a[best]
        w0 = take
        moved = False
        for i in range(n):
            if t[i] >= take and t[i] <= stop and abs(a[i] - rest) > motion_accel:
                w0 = t[i]
                moved = True
                break
        code = (0 if locked else 1) if moved else (2 if locked else 3)
        # judder_metrics over t <= stop
        m = 0
        while m < n and t[m] <= stop:
            m += 1
        if m < 8:
            continue
        finite = True
        for i in range(m):
            if not (math.isfinite(t[i]) and math.isfinite(a[i])):
                finite = False
                break
        if not finite:
            continue
        t0, t1 = w0, stop
        if not t1 > t0 or t1 < t[0] or t0 > t[m - 1]:
            continue
        t0 = max(t0, t[0])
        t1 = min(t1, t[m - 1])
        inside = 0
        for i in range(m):
            if t[i] >= t0 and t[i] <= t1:
                inside += 1
        if inside < 8:
            continue
        s0 = np.int64(0)  # (likewise for _counted_median)
        while s0 < m and not (t[s0] >= t0 - pad_s):
            s0 += 1
        s1 = m - 1
        while s1 >= 0 and not (t[s1] <= t1 + pad_s):
            s1 -= 1
        count = s1 - s0 + 1
        uniform = True
        if by_counts:  # the steps s0 .. s1 - 1 of the grid, by their counts
            step = _counted_median(vals, counts, s0, s0 + max(count - 1, 0))
            if not step > 0:
                continue
            for v in range(vals.size):
                if counts[v, s0 + count - 1] > counts[v, s0] and abs(vals[v] - step) > 0.01 * step:
                    uniform = False
                    break
        else:
            for i in range(count - 1):
                buf[i] = t[s0 + i + 1] - t[s0 + i]
            step = _median(buf, count - 1)
            if not step > 0:
                continue
            for i in range(count - 1):
                if abs(buf[i] - step) > 0.01 * step:
                    uniform = False
                    break
        if not uniform:
            continue
        fs = 1.0 / step
        lo = mode_hz[b] / _HALF_OCTAVE
        hi = min(mode_hz[b] * _HALF_OCTAVE, 0.45 * fs)
        if not (0 < lo and lo < hi and hi < fs / 2.0):
            continue
        y = _band_pass(a[s0:s1 + 1].copy(), fs, lo, hi)
        trim = edge_periods * (1.0 / math.sqrt(lo * hi))
        kept = 0
        for i in range(count):
            ti = t[s0 + i]
            if ti >= t0 and ti <= t1 and ti >= t0 + trim and ti <= t1 - trim:
                kept += 1
        ym = np.empty(max(kept, inside))
        k = 0
        for i in range(count):
            ti = t[s0 + i]
            if ti >= t0 and ti <= t1 and (kept < 4 or (ti >= t0 + trim and ti <= t1 - trim)):
                ym[k] = y[i]
                k += 1
        # cycles between upward zero crossings; the largest max - min
        best = -np.inf
        first = -1
        cycles = 0
        for i in range(k - 1):
            if ym[i] < 0 and ym[i + 1] >= 0:
                if first >= 0:
                    hi_v = ym[first + 1]
                    lo_v = ym[first + 1]
                    for j in range(first + 1, i + 1):
                        hi_v = max(hi_v, ym[j])
                        lo_v = min(lo_v, ym[j])
                    best = max(best, hi_v - lo_v)
                    cycles += 1
                first = i
        if cycles == 0:
            hi_v = ym[0]
            lo_v = ym[0]
            for j in range(k):
                hi_v = max(hi_v, ym[j])
                lo_v = min(lo_v, ym[j])
            best = hi_v - lo_v
        start[b] = t0
        end[b] = t1
        rule[b] = code
        if math.isfinite(best):
            amplitude[b] = best


@njit(cache=True, nogil=True)
def accel_rows(drive, road, radius, grade, inertia, out):
    """The longitudinal acceleration a = r_w (tau_drive + tau_road - tau_grade) / J_vehicle of
    every member (rows of ``drive`` and ``road``, the vehicle node's drive torque and the
    road brake's torque [N*m]; ``radius`` [m], ``grade`` [N*m], ``inertia`` [kg*m^2] per
    member) into ``out`` [m/s^2]: the operations and order of launch_result's numpy
    expression on every element (the same bits), without its temporaries."""
    for b in range(drive.shape[0]):
        r, g, j = radius[b], grade[b], inertia[b]
        for i in range(drive.shape[1]):
            out[b, i] = r * ((drive[b, i] + road[b, i]) - g) / j


_COPY_TILE = 64  # samples per tile of accel_raw and raw_rows (a tile of 128 members' 3 rows: 200 kB)


@njit(cache=True, nogil=True)
def accel_raw(raw, r_drive, r_road, first, radius, grade, inertia, out):
    """:func:`accel_rows` of one engine chunk read from its raw output (``raw``: samples,
    recorded rows, the chunk's members; rows ``r_drive`` and ``r_road`` the drive and road
    torques, recorded as they are) into the rows ``first`` .. of ``out``: the same operations
    on the same numbers, without the two columns copied out first; in tiles of
    :data:`_COPY_TILE` samples, members inner, samples innermost (a tile of the chunk read
    from the cache, each member's row written in runs: about 40 % less CPU than samples
    outer)."""
    n, _, nb = raw.shape
    for i0 in range(0, n, _COPY_TILE):
        i1 = min(n, i0 + _COPY_TILE)
        for b in range(nb):
            g = first + b
            for i in range(i0, i1):
                out[g, i] = radius[g] * ((raw[i, r_drive, b] + raw[i, r_road, b]) - grade[g]) / inertia[g]


@njit(cache=True, nogil=True)
def raw_rows(raw, row, first, out):
    """Row ``row`` of one engine chunk's raw output (samples, recorded rows, members) into the
    rows ``first`` .. of ``out`` (members, samples), in tiles of samples as :func:`accel_raw`."""
    n, _, nb = raw.shape
    for i0 in range(0, n, _COPY_TILE):
        i1 = min(n, i0 + _COPY_TILE)
        for b in range(nb):
            for i in range(i0, i1):
                out[first + b, i] = raw[i, row, b]
