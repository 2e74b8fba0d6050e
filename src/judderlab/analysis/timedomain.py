"""Growth rate and amplitude of an oscillation from batched simulations.

The time-domain counterpart of the linear analysis: each batch member is simulated on
the engine's fixed-step kernel and the oscillation of one column (e.g. the bench's bar
angle ``disc.phi``) is cut into whole periods of the expected mode inside a window;
each period's offset (the slipping equilibrium) is removed and its RMS taken. The growth
rate is the least-squares slope of ln(RMS) against time,

    sigma = d ln A / dt  [1/s]                                                 (1)

(for a linear mode A ~ exp(Re(lambda) t), so sigma estimates Re(lambda)), and the
amplitude is sqrt(2) * RMS of the last whole period.

Statuses per member: ``"ok"``; ``"stick-slip"`` when a clutch stuck inside the window
(the linear picture of a slipping clutch no longer holds; sigma is still reported);
``"diverged"`` when the kernel stopped on its speed limit (sigma from the valid part,
+inf if fewer than two periods were valid); ``"tie-up"`` as reported by the kernel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from judderlab.errors import ModelError

__all__ = ["GrowthEstimate", "envelope_growth", "simulate_growth"]


@dataclass(frozen=True)
class GrowthEstimate:
    """Growth rates of a batch. growth [1/s], amplitude [unit of the column], status per member."""

    growth: np.ndarray
    amplitude: np.ndarray
    status: list

    def __len__(self):
        return self.growth.size


def envelope_growth(t, x, period, window, n_valid=None):
    """Eq. (1) for a batch of signals.

    Parameters
    ----------
    t : ndarray (n,)
        uniform sample times. [s]
    x : ndarray (B, n)
        the signals.
    period : float or ndarray (B,)
        period of the oscillation (one segment), one for all or one per member. [s]
    window : (float, float)
        start and end of the analysed part. [s]
    n_valid : ndarray (B,), optional
        samples valid per member (default all).

    Returns
    -------
    growth : ndarray (B,)
        d ln(A)/dt [1/s]; +inf where fewer than two whole periods are valid.
    amplitude : ndarray (B,)
        sqrt(2) * RMS of the last whole valid period, about its mean.
    """
    t = np.asarray(t, dtype=float)
    x = np.atleast_2d(np.asarray(x, dtype=float))
    B, n = x.shape
    dt = float(t[1] - t[0])
    periods = np.broadcast_to(np.asarray(period, dtype=float), (B,))
    if not np.all(np.isfinite(periods)):
        raise ModelError("expected finite periods", field="period")
    P_all = np.rint(periods / dt).astype(np.int64)
    if np.any(P_all < 4):
        bad = float(periods[np.argmin(P_all)])
        raise ModelError(f"the period {bad:g} s spans fewer than 4 samples of {dt:g} s", field="period")
    i0 = int(np.searchsorted(t, window[0] - 1e-12))
    i1 = int(np.searchsorted(t, window[1] + 1e-12))
    valid = np.full(B, n) if n_valid is None else np.asarray(n_valid)
    growth = np.full(B, np.inf)
    amplitude = np.full(B, np.inf)
    full = valid >= i1
    groups = []
    for P in np.unique(P_all):
        same = P_all == P
        groups.append((np.flatnonzero(same & full), i1, int(P)))
        groups += [([b], int(valid[b]), int(P)) for b in np.flatnonzero(same & ~full)]
    for members, stop, P in groups:
        if len(members) == 0:
            continue
        nseg = (stop - i0) // P
        if nseg < 2:
            continue
        seg = x[members, i0:i0 + nseg * P].reshape(len(members), nseg, P)
        seg = seg - seg.mean(axis=2, keepdims=True)
        rms = np.sqrt(np.mean(seg * seg, axis=2))
        tc = t[i0] + (np.arange(nseg) + 0.5) * P * dt
        y = np.log(np.maximum(rms, 1e-300))
        tm = tc - tc.mean()
        growth[members] = (y - y.mean(axis=1, keepdims=True)) @ tm / (tm @ tm)
        amplitude[members] = math.sqrt(2.0) * rms[:, -1]
    return growth, amplitude


def simulate_growth(network, parameters, *, column, period, window, t_end=None, dt=None,
                    output_interval=1e-3, clutch=None, speed_limit=1e4, progress=None) -> GrowthEstimate:
    """Simulate a batch and estimate each member's growth rate, Eq. (1).

    Parameters
    ----------
    network : Network
        the base network.
    parameters : dict of str -> array_like (B,)
        dotted parameter paths varied over the batch (``simulate_batch``).
    column : str
        the oscillating column, e.g. ``"disc.phi"``.
    period : float or array_like (B,)
        expected period of the oscillation (e.g. 1 / the linear mode's frequency), one
        for all or one per member. [s]
    window : (float, float)
        analysed time window. [s]
    t_end : float, optional
        end time [s]; default the window's end.
    clutch : str, optional
        the clutch whose sticking marks "stick-slip"; default every clutch.
    """
    from judderlab.drivetrain.simulate import simulate_batch

    t_end = window[1] if t_end is None else t_end
    names = [c.name for c in network.clutches] if clutch is None else [clutch]
    res = simulate_batch(network, parameters, t_end=t_end, output_interval=output_interval, dt=dt,
                         outputs=[column] + [f"{c}.mode" for c in names], energy=False,
                         speed_limit=speed_limit, progress=progress)
    x = res.column(column)
    growth, amplitude = envelope_growth(res.t, x, period, window, res.n_valid)
    i0 = int(np.searchsorted(res.t, window[0] - 1e-12))
    stuck = np.zeros(len(res), dtype=bool)
    for c in names:
        stuck |= np.any(res.column(f"{c}.mode")[:, i0:] == 0, axis=1)
    status = []
    for b, st in enumerate(res.status):
        status.append(st if st != "ok" else ("stick-slip" if stuck[b] else "ok"))
    return GrowthEstimate(growth=growth, amplitude=amplitude, status=status)
