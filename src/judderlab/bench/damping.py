"""Damping of a decaying (or growing) torsional oscillation, from the bar angle.

Two estimators of the damping C [N*m*s/rad] of an oscillator of known inertia J
[kg*m^2] whose angle is, in a window,

    theta(t) = theta_eq + A exp(-delta t) cos(omega_d t + phi),   delta = C / (2 J)

(Eqs. 5.1-5.3 in [1]). A growing oscillation has delta < 0 and a negative C.

* :func:`damping_log_decrement` - the thesis's logarithmic decrement (Eq. 5.7 in [1]),
  C = 2 J f_d ln(theta_i / theta_{i+1}), from successive peaks one period apart,
  measured about the window's equilibrium theta_eq. Peaks are the turning points of
  the sampled angle refined by a parabola through the three samples around each; the
  equilibrium, unless given, is the Aitken extrapolation
  (p0 p2 - p1^2) / (p0 + p2 - 2 p1) of every three successive turning points p0, p1, p2
  (exact for a geometric decay), averaged with weights (p0 + p2 - 2 p1)^2. Maxima and
  minima both count: ln(theta_i / theta_{i+1}) is averaged over every pair of turning
  points one period apart, f_d = 1 / (2 * mean half-period spacing).
* :func:`damping_sinusoid_fit` - a least-squares fit of the five parameters
  (theta_eq, A cos phi, -A sin phi, delta, omega_d) of the model above to every sample of
  the window (``scipy.optimize.least_squares``, Levenberg-Marquardt, analytic Jacobian),
  started from the log-decrement estimate. It uses all samples, not only the peaks, so
  it is the more robust of the two on noisy or distorted records.

Both report "not measurable" - ``measurable`` False, ``damping`` NaN and the ``reason`` -
when the window holds fewer than ``min_cycles`` full cycles above the noise floor
(``noise_floor`` times the largest amplitude in the window, and at least
``amplitude_floor``), or no oscillation at all.

Batch forms :func:`damping_log_decrement_batch` and :func:`damping_sinusoid_fit_batch`
work on many records at once (shape (batch, samples), one window per member); the batch
fit is a vectorised Levenberg-Marquardt on the same model and objective as the single
fit (checked against it in the tests), so that 10^5 windows take seconds.

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010, §5.2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "DampingEstimate",
    "DampingEstimates",
    "damping_log_decrement",
    "damping_sinusoid_fit",
    "damping_log_decrement_batch",
    "damping_sinusoid_fit_batch",
    "damping_both_batch",
    "damping_pair_batch",
    "METHODS",
]

METHODS = ("fit", "log-decrement")
_NOT_FOUND = "no oscillation found in the window"
_TOO_SHORT = "too few cycles: the window holds less than one full cycle"


@dataclass(frozen=True)
class DampingEstimate:
    """Damping estimated from one window.

    Attributes
    ----------
    method : str
        "log-decrement" or "fit".
    damping : float
        C = 2 J delta; NaN if not measurable. [N*m*s/rad]
    decay_rate : float
        delta; negative for a growing oscillation. [1/s]
    frequency : float
        damped frequency f_d. [Hz]
    equilibrium : float
        theta_eq of the window. [rad]
    amplitude : float
        amplitude about theta_eq at the first turning point (log decrement) or at the
        window start (fit). [rad]
    cycles : float
        full cycles above the noise floor that the estimate rests on. [-]
    measurable : bool
    reason : str
        why not measurable ("" if measurable).
    """

    method: str
    damping: float
    decay_rate: float
    frequency: float
    equilibrium: float
    amplitude: float
    cycles: float
    measurable: bool
    reason: str


@dataclass(frozen=True)
class DampingEstimates:
    """Damping estimated from a batch of windows: the fields of DampingEstimate as arrays (batch,)."""

    method: str
    damping: np.ndarray
    decay_rate: np.ndarray
    frequency: np.ndarray
    equilibrium: np.ndarray
    amplitude: np.ndarray
    cycles: np.ndarray
    measurable: np.ndarray
    reason: tuple

    def __len__(self):
        return len(self.damping)

    def __getitem__(self, i) -> DampingEstimate:
        return DampingEstimate(self.method, float(self.damping[i]), float(self.decay_rate[i]),
                               float(self.frequency[i]), float(self.equilibrium[i]), float(self.amplitude[i]),
                               float(self.cycles[i]), bool(self.measurable[i]), self.reason[i])


# --- input handling ------------------------------------------------------------------------
def _inputs(time, angles, inertia, window):
    t = np.asarray(time, dtype=float)
    x = np.asarray(angles, dtype=float)
    if t.ndim != 1:
        raise ValueError("time must be 1-D")
    if x.ndim == 1:
        x = x[None, :]
    if x.ndim != 2 or x.shape[1] != t.size:
        raise ValueError(f"angles must have shape (samples,) or (batch, samples) with {t.size} samples, "
                         f"got {np.shape(angles)}")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise ValueError("time must be strictly increasing")
    B = x.shape[0]
    J = np.broadcast_to(np.asarray(inertia, dtype=float), (B,)).astype(float)
    if np.any(~np.isfinite(J)) or np.any(J <= 0):
        raise ValueError("inertia must be finite and > 0 [kg*m^2]")
    if window is None:
        t0 = np.full(B, -np.inf)
        t1 = np.full(B, np.inf)
    else:
        t0 = np.broadcast_to(np.asarray(window[0], dtype=float), (B,)).astype(float)
        t1 = np.broadcast_to(np.asarray(window[1], dtype=float), (B,)).astype(float)
    if B and bool(np.all(t0 == t0[0]) and np.all(t1 == t1[0])):  # one window for all: its row compared once
        mask = np.isfinite(x) & ((t >= t0[0]) & (t <= t1[0]))[None, :]
    else:
        mask = (t[None, :] >= t0[:, None]) & (t[None, :] <= t1[:, None]) & np.isfinite(x)
    cols = np.flatnonzero(mask.any(axis=0))
    if cols.size and (cols[0] > 0 or cols[-1] < t.size - 1):  # work on the windows' columns only
        c0, c1 = int(cols[0]), int(cols[-1]) + 1
        t, x, mask = t[c0:c1], x[:, c0:c1], mask[:, c0:c1]
    return t, x, J, mask


def _empty(method, B):
    nan = np.full(B, np.nan)
    return dict(method=method, damping=nan.copy(), decay_rate=nan.copy(), frequency=nan.copy(),
                equilibrium=nan.copy(), amplitude=nan.copy(), cycles=np.zeros(B),
                measurable=np.zeros(B, dtype=bool), reason=[""] * B)


# --- logarithmic decrement ----------------------------------------------------------------
def damping_log_decrement_batch(time, angles, inertia, *, window=None, equilibrium=None,
                                min_cycles: float = 2.0, noise_floor: float = 1e-3,
                                amplitude_floor: float = 1e-9, smoothing: int = 1) -> DampingEstimates:
    """Log-decrement damping (Eq. 5.7 in [1]) of a batch of records.

    Parameters
    ----------
    time : array_like (n,)
        sample times, strictly increasing. [s]
    angles : array_like (batch, n) or (n,)
        oscillating angle. [rad]
    inertia : float or array_like (batch,)
        J of the oscillator. [kg*m^2]
    window : (start, end), optional
        times bounding each member's window (scalars or arrays (batch,)). [s]
    equilibrium : float or array_like (batch,), optional
        theta_eq [rad]; estimated from the turning points when omitted.
    min_cycles : float
        full cycles above the noise floor needed for a measurement. [-]
    noise_floor : float
        turning points whose amplitude is below noise_floor times the window's largest
        amplitude are ignored. [-]
    amplitude_floor : float
        amplitudes below this are ignored. [rad]
    smoothing : int
        length [samples, odd] of a centred moving average applied inside the window
        before the turning points are searched, for noisy records (1: none). A linear
        time-invariant filter maps exp((-delta + i omega_d) t) onto itself times a
        constant, so it leaves the decrement and f_d unchanged; the window loses
        smoothing // 2 samples at each end.

    Returns
    -------
    DampingEstimates
    """
    t, x, J, mask = _inputs(time, angles, inertia, window)
    return _log_decrement(t, x, J, mask, equilibrium, min_cycles, noise_floor, amplitude_floor, smoothing)


def _log_decrement(t, x, J, mask, equilibrium, min_cycles, noise_floor, amplitude_floor, smoothing=1, threads=None):
    """threads: 1 runs the compiled part on the calling thread (else on all cores)."""
    if smoothing > 1:
        x, mask = _moving_average(x, mask, int(smoothing) | 1)
    import contextlib

    from judderlab.bench._fitkernel import _jl_logdec, _jl_logdec_serial
    from judderlab.bench.fast import PARALLEL_LOCK

    B, n = x.shape
    out = _empty("log-decrement", B)
    if n < 3:
        out["reason"] = ["the window holds fewer than 3 samples"] * B
        return _finish(out)
    # turning points refined by a parabola, the Aitken equilibrium, the floors and the
    # period pairs, per member in compiled code (numba; the numpy version of the same
    # operations is kept in the tests as the reference)
    given = equilibrium is not None
    eq_in = (np.broadcast_to(np.asarray(equilibrium, dtype=float), (B,)).astype(float) if given
             else np.zeros(B))
    res = np.zeros((B, 8))
    serial = threads == 1  # the caller runs batches on several threads itself
    with contextlib.nullcontext() if serial else PARALLEL_LOCK:
        (_jl_logdec_serial if serial else _jl_logdec)(
            np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(x, dtype=float),
            np.ascontiguousarray(mask, dtype=np.bool_), given, eq_in, float(noise_floor), float(amplitude_floor), res)
    eq, lam, f, first_amp, cycles = (res[:, k] for k in range(5))
    n_keep, n_raw = (res[:, k].astype(np.int64) for k in (6, 7))
    out["equilibrium"] = eq.copy()
    C, ok = _logdec_damping(res, J, min_cycles)
    reasons = [""] * B
    for k in np.flatnonzero(~ok).tolist():
        if n_raw[k] == 0 or (n_keep[k] == 0 and np.isfinite(eq[k])):
            reasons[k] = _NOT_FOUND  # no turning point, or none above the floors
        elif not np.isfinite(eq[k]):
            reasons[k] = _TOO_SHORT if n_raw[k] < 3 else _NOT_FOUND
        else:
            reasons[k] = (f"too few cycles: the window holds {cycles[k]:g} full cycles above the noise "
                          f"floor, {min_cycles:g} needed")
    out.update(damping=np.where(ok, C, np.nan), decay_rate=np.where(ok, lam * f, np.nan),
               frequency=np.where(ok, f, np.nan), amplitude=first_amp.copy(), cycles=cycles.copy(),
               measurable=ok, reason=reasons)
    return _finish(out)


def _logdec_damping(res, J, min_cycles):
    """C = 2 J f lambda per member and whether it is measurable (a period pair, enough
    cycles, finite), from the compiled log decrement's rows ``res`` (B, 8)."""
    eq, lam, f, cycles = res[:, 0], res[:, 1], res[:, 2], res[:, 4]
    C = 2.0 * J * f * lam
    return C, (res[:, 5].astype(np.int64) > 0) & (cycles >= min_cycles) & np.isfinite(C) & np.isfinite(eq)


def _moving_average(x, mask, L):
    """Centred moving average of length L (odd) inside each member's window."""
    xz = np.where(mask, x, 0.0)
    c = np.concatenate([np.zeros((x.shape[0], 1)), np.cumsum(xz, axis=1)], axis=1)
    m = np.concatenate([np.zeros((x.shape[0], 1)), np.cumsum(mask, axis=1)], axis=1)
    h = L // 2
    out = np.full_like(x, np.nan)
    valid = np.zeros_like(mask)
    if x.shape[1] >= L:
        s = (c[:, L:] - c[:, :-L]) / L
        full = (m[:, L:] - m[:, :-L]) == L
        out[:, h:x.shape[1] - h] = np.where(full, s, np.nan)
        valid[:, h:x.shape[1] - h] = full
    return out, valid


def _spectral_start(t, x, mask, amplitude_floor):
    """(delta, omega) start values from the spectrum and the per-period RMS of each window.

    For members whose turning points give no log-decrement estimate (noisy records):
    f from the peak of the Hann-windowed, zero-padded spectrum (refined by a parabola
    in log magnitude), delta from a straight line through log RMS per period. NaN where
    no oscillation is found; ``short`` marks members that vary but hold less than a cycle.
    """
    B = x.shape[0]
    delta = np.full(B, np.nan)
    omega = np.full(B, np.nan)
    short = np.zeros(B, dtype=bool)  # varies, but less than one cycle found
    for k in range(B):
        sel = mask[k]
        if sel.sum() < 8:
            short[k] = sel.sum() >= 3
            continue
        ts, xs = t[sel], x[k, sel]
        n = ts.size
        h = (ts[-1] - ts[0]) / (n - 1)
        grid = ts[0] + h * np.arange(n)
        ys = np.interp(grid, ts, xs) if not np.allclose(grid, ts, rtol=0, atol=1e-9 * h) else xs
        ys = ys - ys.mean()
        if not np.any(np.abs(ys) > amplitude_floor):
            continue
        nfft = 1 << int(math.ceil(math.log2(4 * n)))
        spec = np.abs(np.fft.rfft(ys * np.hanning(n), nfft))
        j = int(np.argmax(spec[1:])) + 1
        if 1 <= j < spec.size - 1 and spec[j - 1] > 0 and spec[j + 1] > 0 and spec[j] > 0:
            a, b0, c = np.log(spec[j - 1]), np.log(spec[j]), np.log(spec[j + 1])
            den = a - 2 * b0 + c
            j = j + (0.5 * (a - c) / den if den != 0 else 0.0)
        f = j / (nfft * h)
        duration = ts[-1] - ts[0]
        if not (f > 0 and f * duration >= 1.0):
            short[k] = True
            continue
        per = max(2, int(round(1.0 / (f * h))))
        m = n // per
        if m >= 2:
            chunks = ys[: m * per].reshape(m, per)
            rms = np.sqrt(np.mean(chunks**2, axis=1))
            centres = h * (np.arange(m) + 0.5) * per
            good = rms > 0
            d = -np.polyfit(centres[good], np.log(rms[good]), 1)[0] if good.sum() >= 2 else 0.0
        else:
            d = 0.0
        delta[k] = d
        omega[k] = 2.0 * math.pi * f
    return delta, omega, short


def _finish(out) -> DampingEstimates:
    out["reason"] = tuple(out["reason"])
    return DampingEstimates(**out)


def damping_log_decrement(time, angle, inertia, *, window=None, equilibrium=None, min_cycles: float = 2.0,
                          noise_floor: float = 1e-3, amplitude_floor: float = 1e-9) -> DampingEstimate:
    """Log-decrement damping C = 2 J f_d ln(theta_i / theta_{i+1}) (Eq. 5.7 in [1]).

    Parameters
    ----------
    time : array_like (n,)
        sample times. [s]
    angle : array_like (n,)
        oscillating angle. [rad]
    inertia : float
        J. [kg*m^2]
    window : (start, end), optional
        the part of the record to use. [s]
    equilibrium : float, optional
        theta_eq [rad]; estimated from the turning points when omitted.
    min_cycles, noise_floor, amplitude_floor :
        see :func:`damping_log_decrement_batch`.

    Returns
    -------
    DampingEstimate
        ``measurable`` False and ``damping`` NaN (with the reason) when the window holds
        too few cycles.
    """
    angle = np.asarray(angle, dtype=float)
    if angle.ndim != 1:
        raise ValueError("angle must be 1-D; use damping_log_decrement_batch for a batch")
    return damping_log_decrement_batch(time, angle, inertia, window=window, equilibrium=equilibrium,
                                       min_cycles=min_cycles, noise_floor=noise_floor,
                                       amplitude_floor=amplitude_floor)[0]


# --- least-squares damped-sinusoid fit -----------------------------------------------------
def _basis(tau, delta, omega):
    E = np.exp(-delta * tau)
    return E, np.cos(omega * tau), np.sin(omega * tau)


def _linear_part(tau, x, w, delta, omega):
    """Least-squares (e, a, b) of e + E (a cos + b sin) for fixed delta, omega (batched)."""
    E, c, s = _basis(tau, delta[:, None], omega[:, None])
    G = np.stack([np.ones_like(E), E * c, E * s], axis=-1) * w[..., None]  # (B, n, 3)
    Gt = G.transpose(0, 2, 1)
    A = Gt @ G
    g = (Gt @ (x * w)[..., None])[..., 0]
    A += np.eye(3) * (1e-300 + 1e-14 * np.trace(A, axis1=1, axis2=2))[:, None, None]
    return np.linalg.solve(A, g[..., None])[..., 0]


def _model_and_jacobian(tau, p):
    e, a, bb, delta, omega = (p[:, k, None] for k in range(5))
    E, c, s = _basis(tau, delta, omega)
    osc = E * (a * c + bb * s)
    model = e + osc
    J = np.stack([np.ones_like(E), E * c, E * s, -tau * osc, tau * E * (bb * c - a * s)], axis=-1)
    return model, J


def _fit_inputs(t, x, mask, members=None):
    """What the compiled fit reads of the members fitted (``members``, default all): each
    window's first and last sample, the samples (outside the window zero, unless every
    window is one run: the kernel reads first..last only) and whether the step is uniform."""
    n = x.shape[1]
    sub = mask if members is None else mask[members]
    if sub.shape[0] and n and bool((sub == sub[0]).all()):  # one window for all (the bench's): its row once
        row = sub[0]
        first = np.full(sub.shape[0], np.argmax(row), dtype=np.int64)
        last = np.full(sub.shape[0], n - 1 - np.argmax(row[::-1]), dtype=np.int64)
        one_run = bool(np.count_nonzero(row) == last[0] - first[0] + 1)
    else:
        first = np.argmax(sub, axis=1).astype(np.int64)
        last = (n - 1 - np.argmax(sub[:, ::-1], axis=1)).astype(np.int64)
        one_run = bool(np.array_equal(sub.sum(axis=1), last - first + 1))
    if members is None and one_run:
        xs = np.ascontiguousarray(x)
    else:
        xs = np.ascontiguousarray(np.where(sub, x if members is None else x[members], 0.0))
    steps = np.diff(t)
    uniform = bool(steps.size == 0 or np.max(np.abs(steps - steps.mean())) <= 1e-9 * steps.mean())
    return first, last, xs, uniform


def _fit_cycles(delta, f, duration, noise_floor):
    """Cycles above the noise floor in a window of ``duration`` for decay rate delta."""
    with np.errstate(divide="ignore", invalid="ignore"):
        live = np.where(delta > 0, np.minimum(duration, math.log(1.0 / noise_floor) / delta), duration)
    return np.where(np.isfinite(f), f * live, 0.0)


def _fit_start(t, x, mask, J, noise_floor, amplitude_floor, known=None, threads=None):
    """Start values (delta, omega) per member: log decrement, else the spectrum; NaN if none.

    known: a log-decrement estimate of the same windows already at hand (its measurable
    members are used as they are).
    """
    B = x.shape[0]
    delta = np.full(B, np.nan)
    omega = np.full(B, np.nan)
    todo = np.arange(B) if known is None else np.flatnonzero(~np.asarray(known.measurable))
    if known is not None:
        got = np.flatnonzero(known.measurable)
        delta[got] = known.decay_rate[got]
        omega[got] = 2.0 * math.pi * known.frequency[got]
    if todo.size:
        ld = _log_decrement(t, x[todo], J[todo], mask[todo], None, 1.0, noise_floor, amplitude_floor,
                            threads=threads)
        delta[todo] = np.where(ld.measurable, ld.decay_rate, np.nan)
        omega[todo] = np.where(ld.measurable, 2.0 * math.pi * ld.frequency, np.nan)
    short = np.zeros(B, dtype=bool)
    rest = np.flatnonzero(~(np.isfinite(delta) & np.isfinite(omega)))
    if rest.size:
        d, w, sh = _spectral_start(t, x[rest], mask[rest], amplitude_floor)
        delta[rest], omega[rest], short[rest] = d, w, sh
    return delta, omega, short


def _fit_tests(p, cost, duration, min_cycles, noise_floor, amplitude_floor):
    """The tests of fitted parameters p (B, 5): frequency, amplitude, finite, cycles above
    the noise floor, amplitude above its floor, measurable."""
    f = np.abs(p[:, 4]) / (2.0 * math.pi)
    amp = np.hypot(p[:, 1], p[:, 2])
    finite = np.isfinite(p).all(axis=1) & np.isfinite(cost)
    cyc = np.where(finite, _fit_cycles(p[:, 3], f, duration, noise_floor), 0.0)
    big = finite & (amp > amplitude_floor)
    return f, amp, finite, cyc, big, big & (f > 0) & (cyc >= min_cycles)


def _fit_verdict(p, cost, duration, J, min_cycles, noise_floor, amplitude_floor):
    """Damping, frequency, amplitude, cycles, measurable, reason from fitted parameters (B, 5)."""
    e, delta = p[:, 0], p[:, 3]
    f, amp, finite, cyc, big, ok = _fit_tests(p, cost, duration, min_cycles, noise_floor, amplitude_floor)
    reasons = [""] * p.shape[0]
    for k in np.flatnonzero(~ok).tolist():
        if not finite[k]:
            reasons[k] = "the fit did not converge"
        elif not big[k]:
            reasons[k] = f"{_NOT_FOUND} (fitted amplitude {amp[k]:.3g} rad)"
        else:
            reasons[k] = (f"too few cycles: the fitted oscillation holds {cyc[k]:g} full cycles above the "
                          f"noise floor, {min_cycles:g} needed")
    return dict(damping=np.where(ok, 2.0 * J * delta, np.nan), decay_rate=np.where(ok, delta, np.nan),
                frequency=np.where(ok, f, np.nan), equilibrium=e, amplitude=amp, cycles=cyc, measurable=ok,
                reason=reasons)


def damping_both_batch(time, angles, inertia, *, window=None, min_cycles: float = 2.0,
                       noise_floor: float = 1e-3, amplitude_floor: float = 1e-9, max_iterations: int = 100,
                       threads: int | None = None) -> tuple[DampingEstimates, DampingEstimates]:
    """Both estimators of the same windows: (log decrement, fit), the fit started from it.

    Equal to :func:`damping_log_decrement_batch` and then :func:`damping_sinusoid_fit_batch`
    with ``log_decrement=`` its result (same parameters), with the windows prepared once.
    ``threads``: 1 runs both on the calling thread (for a caller that spreads batches over
    threads itself, :func:`judderlab.bench.fast.simulate_evaluate`), the same numbers.
    """
    t, x, J, mask = _inputs(time, angles, inertia, window)
    ld = _log_decrement(t, x, J, mask, None, min_cycles, noise_floor, amplitude_floor, threads=threads)
    fit = _sinusoid_fit(t, x, J, mask, min_cycles, noise_floor, amplitude_floor, max_iterations, threads, ld)
    return ld, fit


def damping_pair_batch(time, angles, inertia, *, window=None, min_cycles: float = 2.0, noise_floor: float = 1e-3,
                       amplitude_floor: float = 1e-9, max_iterations: int = 100) -> tuple[np.ndarray, np.ndarray]:
    """The dampings of :func:`damping_both_batch` (``threads=1``): (log decrement, fit) [N*m*s/rad].

    The same numbers to the bit (tested), with none of the other estimates and reasons
    built: when every member's log decrement is measurable (the fits then start from it
    alone), the same compiled steps and the same arithmetic on their results run here
    directly; otherwise :func:`damping_both_batch` runs. For a caller that needs the
    dampings only, one batch per thread (the programme's evaluation of each task,
    :func:`judderlab.bench.run.run_bench_linear_columns`).
    """
    from judderlab.bench._fitkernel import _jl_fit, _jl_logdec_serial

    t, x, J, mask = _inputs(time, angles, inertia, window)
    B, n = x.shape
    if B and n >= 3:
        # _log_decrement (no smoothing, the equilibrium estimated), on the calling thread
        res = np.zeros((B, 8))
        _jl_logdec_serial(np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(x, dtype=float),
                          np.ascontiguousarray(mask, dtype=np.bool_), False, np.zeros(B), float(noise_floor),
                          float(amplitude_floor), res)
        C, ok = _logdec_damping(res, J, min_cycles)
        if ok.all():
            # _sinusoid_fit started from that log decrement (_fit_start's known values)
            lam, f = res[:, 1], res[:, 2]
            delta0 = lam * f
            omega0 = 2.0 * math.pi * f
            if np.isfinite(delta0).all() and np.isfinite(omega0).all():
                first, last, xs, uniform = _fit_inputs(t, x, mask)
                p = np.zeros((B, 5))
                p[:, 3] = delta0
                p[:, 4] = omega0
                cost = np.zeros(B)
                _jl_fit(t, xs, first, last, p, cost, np.zeros(B, dtype=np.int64), uniform, int(max_iterations),
                        1e-10)
                # _fit_verdict's damping
                fit_ok = _fit_tests(p, cost, t[last] - t[first], min_cycles, noise_floor, amplitude_floor)[-1]
                return C, np.where(fit_ok, 2.0 * J * p[:, 3], np.nan)
    ld, fit = damping_both_batch(time, angles, inertia, window=window, min_cycles=min_cycles, noise_floor=noise_floor,
                                 amplitude_floor=amplitude_floor, max_iterations=max_iterations, threads=1)
    return ld.damping, fit.damping


def damping_sinusoid_fit_batch(time, angles, inertia, *, window=None, min_cycles: float = 2.0,
                               noise_floor: float = 1e-3, amplitude_floor: float = 1e-9,
                               max_iterations: int = 100, threads: int | None = None,
                               log_decrement: DampingEstimates | None = None) -> DampingEstimates:
    """Least-squares damped-sinusoid damping of a batch of records.

    Same model, objective (sum of squared residuals over each window), start values and
    measurability rule as :func:`damping_sinusoid_fit`, solved for every member by a
    compiled Levenberg-Marquardt (numba, all cores by default); parameters as
    :func:`damping_log_decrement_batch`. ``log_decrement``: the log-decrement estimate of
    the same windows if already computed; its results are used as start values.
    """
    t, x, J, mask = _inputs(time, angles, inertia, window)
    return _sinusoid_fit(t, x, J, mask, min_cycles, noise_floor, amplitude_floor, max_iterations, threads,
                         log_decrement)


def _sinusoid_fit(t, x, J, mask, min_cycles, noise_floor, amplitude_floor, max_iterations, threads,
                  log_decrement):
    from judderlab.bench._fitkernel import _jl_fit
    from judderlab.drivetrain.simulate import _cores

    B, n = x.shape
    out = _empty("fit", B)
    delta0, omega0, short = _fit_start(t, x, mask, J, noise_floor, amplitude_floor, known=log_decrement,
                                       threads=threads)
    started = np.isfinite(delta0) & np.isfinite(omega0)
    out["reason"] = [""] * B
    for k in np.flatnonzero(~started).tolist():
        out["reason"][k] = _TOO_SHORT if short[k] else _NOT_FOUND
    members = np.flatnonzero(started)
    if members.size == 0:
        return _finish(out)
    every = members.size == B
    first, last, xs, uniform = _fit_inputs(t, x, mask, None if every else members)
    p = np.zeros((members.size, 5))
    p[:, 3] = delta0[members]
    p[:, 4] = omega0[members]
    cost = np.zeros(members.size)
    iters = np.zeros(members.size, dtype=np.int64)
    n_threads = max(1, min(threads or _cores(), members.size // 64 or 1))
    bounds = np.linspace(0, members.size, n_threads + 1).astype(int)

    def run(k):
        s0, s1 = bounds[k], bounds[k + 1]
        pk = np.ascontiguousarray(p[s0:s1])
        ck = np.zeros(s1 - s0)
        ik = np.zeros(s1 - s0, dtype=np.int64)
        _jl_fit(t, xs[s0:s1], first[s0:s1], last[s0:s1], pk, ck, ik, uniform, int(max_iterations), 1e-10)
        p[s0:s1], cost[s0:s1], iters[s0:s1] = pk, ck, ik

    if n_threads > 1:
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(n_threads) as pool:
            list(pool.map(run, range(n_threads)))
    else:
        run(0)
    res = _fit_verdict(p, cost, t[last] - t[first], J[members], min_cycles, noise_floor, amplitude_floor)
    for key, val in res.items():
        if key == "reason":
            if every:
                out["reason"] = list(val)
            else:
                for j, k in enumerate(members.tolist()):
                    out["reason"][k] = val[j]
        else:
            out[key][members] = val
    return _finish(out)


def damping_sinusoid_fit(time, angle, inertia, *, window=None, min_cycles: float = 2.0,
                         noise_floor: float = 1e-3, amplitude_floor: float = 1e-9) -> DampingEstimate:
    """Damping from a least-squares fit of a damped sinusoid (``scipy.optimize.least_squares``).

    Fits theta(t) = theta_eq + exp(-delta tau) (a cos(omega_d tau) + b sin(omega_d tau)),
    tau = t - t_window_start, to every sample of the window and returns C = 2 J delta
    (Eq. 5.3 in [1]) and f_d = omega_d / (2 pi).

    Parameters
    ----------
    time, angle : array_like (n,)
        sample times [s] and angle [rad].
    inertia : float
        J. [kg*m^2]
    window : (start, end), optional
        the part of the record to fit. [s]
    min_cycles, noise_floor, amplitude_floor :
        as in :func:`damping_log_decrement_batch`; here cycles count the fitted envelope
        above noise_floor times its value at the window start.

    Returns
    -------
    DampingEstimate
    """
    from scipy.optimize import least_squares

    angle = np.asarray(angle, dtype=float)
    if angle.ndim != 1:
        raise ValueError("angle must be 1-D; use damping_sinusoid_fit_batch for a batch")
    t, x, J, mask = _inputs(time, angle, inertia, window)
    delta0, omega0, short = _fit_start(t, x, mask, J, noise_floor, amplitude_floor)
    if not (np.isfinite(delta0[0]) and np.isfinite(omega0[0])):
        return DampingEstimate("fit", math.nan, math.nan, math.nan, math.nan, math.nan, 0.0, False,
                               _TOO_SHORT if short[0] else _NOT_FOUND)
    sel = mask[0]
    ts, xs = t[sel], x[0, sel]
    tau = ts - ts[0]
    lin = _linear_part(tau[None, :], xs[None, :], np.ones((1, ts.size)), delta0, omega0)[0]
    p0 = np.array([*lin, delta0[0], omega0[0]])

    def residual(p):
        return _model_and_jacobian(tau[None, :], p[None, :])[0][0] - xs

    def jacobian(p):
        return _model_and_jacobian(tau[None, :], p[None, :])[1][0]

    with np.errstate(over="ignore", invalid="ignore"):
        sol = least_squares(residual, p0, jac=jacobian, method="lm", x_scale="jac",
                            ftol=1e-14, xtol=1e-14, gtol=1e-14, max_nfev=2000)
    cost = np.array([2.0 * sol.cost])
    res = _fit_verdict(sol.x[None, :], cost, tau[-1], J, min_cycles, noise_floor, amplitude_floor)
    return DampingEstimate("fit", *(float(res[k][0]) for k in ("damping", "decay_rate", "frequency", "equilibrium",
                                                                 "amplitude", "cycles")),
                           bool(res["measurable"][0]), res["reason"][0])
