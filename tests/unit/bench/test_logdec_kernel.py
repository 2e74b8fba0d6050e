"""The compiled log decrement (numba) against the vectorised numpy version it replaced.

The numpy implementation below is the estimator as it was before it moved to compiled
code (same operations, vectorised over all turning points of the batch); on noisy,
clean, growing, short, flat and gappy windows both must give the same numbers (to
round-off: 1e-12 relative) and the same measurability and reasons.
"""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.bench.damping import _NOT_FOUND, _TOO_SHORT, _inputs, damping_log_decrement_batch

J = 0.035  # [kg*m^2]


def _numpy_log_decrement(t, x, J, mask, equilibrium, min_cycles, noise_floor, amplitude_floor):
    B, n = x.shape
    out = {}
    if n < 3:
        out["reason"] = ["the window holds fewer than 3 samples"] * B
        return out
    d = np.diff(x, axis=1)
    left, right = d[:, :-1], d[:, 1:]
    ext = (left * right < 0) & mask[:, :-2] & mask[:, 1:-1] & mask[:, 2:]
    b, i = np.nonzero(ext)
    i = i + 1
    y0, y1, y2 = x[b, i - 1], x[b, i], x[b, i + 1]
    den = y0 - 2.0 * y1 + y2
    p = 0.5 * (y0 - y2) / den
    value = y1 - 0.25 * (y0 - y2) * p
    h = 0.5 * (t[i + 1] - t[i - 1])
    te = t[i] + p * h
    kind = np.where(left[b, i - 1] > 0, 1.0, -1.0)  # +1 maximum, -1 minimum
    same1 = b[1:] == b[:-1]
    same2 = b[2:] == b[:-2]

    if equilibrium is None:
        v0, v1, v2 = value[:-2], value[1:-1], value[2:]
        dd = v0 + v2 - 2.0 * v1
        with np.errstate(divide="ignore", invalid="ignore"):
            e_k = (v0 * v2 - v1 * v1) / dd
        w_k = np.where(same2 & np.isfinite(e_k), dd * dd, 0.0)
        sw = np.bincount(b[:-2], weights=w_k, minlength=B) if b.size > 2 else np.zeros(B)
        swe = np.bincount(b[:-2], weights=w_k * np.nan_to_num(e_k), minlength=B) if b.size > 2 else np.zeros(B)
        with np.errstate(divide="ignore", invalid="ignore"):
            eq = np.where(sw > 0, swe / sw, np.nan)
    else:
        eq = np.broadcast_to(np.asarray(equilibrium, dtype=float), (B,)).astype(float)
    out["equilibrium"] = eq

    amp = np.abs(value - eq[b])
    amax = np.zeros(B)
    np.maximum.at(amax, b, np.where(np.isfinite(amp), amp, 0.0))
    keep = ((value - eq[b]) * kind > 0) & (amp >= noise_floor * amax[b]) & (amp > amplitude_floor)
    n_keep = np.bincount(b[keep], minlength=B)
    pair2 = same2 & keep[:-2] & keep[1:-1] & keep[2:]
    pair1 = same1 & keep[:-1] & keep[1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        logs = np.log(amp[:-2] / amp[2:])
    n2 = np.bincount(b[:-2][pair2], minlength=B)
    s2 = np.bincount(b[:-2][pair2], weights=logs[pair2], minlength=B)
    n1 = np.bincount(b[:-1][pair1], minlength=B)
    s1 = np.bincount(b[:-1][pair1], weights=(te[1:] - te[:-1])[pair1], minlength=B)
    first_amp = np.full(B, np.nan)
    kb = b[keep]
    ka = amp[keep]
    if kb.size:
        starts = np.r_[0, np.flatnonzero(kb[1:] != kb[:-1]) + 1]
        first_amp[kb[starts]] = ka[starts]
    cycles = np.maximum(n_keep - 1, 0) / 2.0
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = s2 / n2  # mean ln(theta_i / theta_{i+1}) per period
        f = 1.0 / (2.0 * s1 / n1)
    C = 2.0 * J * f * lam
    ok = (n2 > 0) & (cycles >= min_cycles) & np.isfinite(C) & np.isfinite(eq)
    reasons = []
    n_raw = np.bincount(b, minlength=B)
    for k in range(B):
        if ok[k]:
            reasons.append("")
        elif n_raw[k] == 0 or (n_keep[k] == 0 and np.isfinite(eq[k])):
            reasons.append(_NOT_FOUND)  # no turning point, or none above the floors
        elif not np.isfinite(eq[k]):
            reasons.append(_TOO_SHORT if n_raw[k] < 3 else _NOT_FOUND)
        else:
            reasons.append(f"too few cycles: the window holds {cycles[k]:g} full cycles above the noise "
                           f"floor, {min_cycles:g} needed")
    out.update(damping=np.where(ok, C, np.nan), decay_rate=np.where(ok, lam * f, np.nan),
               frequency=np.where(ok, f, np.nan), amplitude=first_amp, cycles=cycles, measurable=ok,
               reason=reasons)
    return out




def _records(rng):
    t = np.arange(0.0, 2.0, 2e-3)
    rows = []
    for C in (-0.05, 0.0, 0.1, 0.363, 0.62):
        delta = C / (2 * J)
        wd = np.sqrt(100 / J - delta**2)
        rows.append(1.3 + 0.2 * np.exp(-delta * t) * np.cos(wd * t + rng.uniform(0, 6)))
    rows.append(rows[2] + 2e-3 * rng.standard_normal(t.size))  # noisy: spurious turning points
    rows.append(np.full(t.size, 0.7))                           # flat: no oscillation
    gappy = rows[3].copy()
    gappy[300:340] = np.nan                                     # a hole in the record
    rows.append(gappy)
    return t, np.array(rows)


@pytest.mark.parametrize("window_end", [2.0, 0.25, 0.12, 0.004])  # long, few cycles, < 1 cycle, 3 samples
@pytest.mark.parametrize("equilibrium", [None, 1.3])
def test_compiled_log_decrement_equals_the_numpy_version(window_end, equilibrium):
    t, x = _records(np.random.default_rng(5))
    window = (np.zeros(len(x)), np.full(len(x), window_end))
    got = damping_log_decrement_batch(t, x, J, window=window, equilibrium=equilibrium)
    tt, xx, JJ, mask = _inputs(t, x, J, window)
    ref = _numpy_log_decrement(tt, xx, JJ, mask, equilibrium, 2.0, 1e-3, 1e-9)
    assert list(got.reason) == list(ref["reason"])
    assert np.array_equal(got.measurable, ref["measurable"])
    for key in ("damping", "decay_rate", "frequency", "equilibrium", "amplitude", "cycles"):
        np.testing.assert_allclose(getattr(got, key), ref[key], rtol=1e-12, atol=0, equal_nan=True, err_msg=key)
    if window_end == 2.0:
        assert got.measurable[:6].all() and not got.measurable[6]  # and the check is not vacuous
        assert got.reason[6] == _NOT_FOUND
    if window_end <= 0.12:  # about one bar period (8.5 Hz) or less: fewer than the 2 cycles needed
        assert not got.measurable.any()


def test_both_estimators_at_once_equal_the_two_calls():
    from judderlab.bench.damping import damping_both_batch, damping_sinusoid_fit_batch

    t, x = _records(np.random.default_rng(6))
    window = (np.full(len(x), 0.1), np.full(len(x), 1.9))
    ld, fit = damping_both_batch(t, x, J, window=window)
    ld1 = damping_log_decrement_batch(t, x, J, window=window)
    fit1 = damping_sinusoid_fit_batch(t, x, J, window=window, log_decrement=ld1)
    for a, b in ((ld, ld1), (fit, fit1)):
        assert a.reason == b.reason
        for key in ("damping", "frequency", "equilibrium", "amplitude", "cycles"):
            np.testing.assert_array_equal(getattr(a, key), getattr(b, key))
    assert fit.measurable[:6].all()
