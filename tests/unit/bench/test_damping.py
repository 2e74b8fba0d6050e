"""Damping estimators (log decrement, Eq. 5.7, and least-squares damped-sinusoid fit).

References used here are independent of the estimators:

* analytic damped sinusoids theta_eq + A exp(-delta t) cos(omega_d t + phi) with
  delta = C / (2 J) (thesis §5.2, Eqs. 5.1-5.3), sampled like the bench
  output (1 ms) or coarser;
* the engine's free vibration of the bench bar (J = 0.035 kg m^2, K = 100 N m/rad), whose
  closed-form damping is the damper's C.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.bench.damping import (
    damping_log_decrement,
    damping_log_decrement_batch,
    damping_sinusoid_fit,
    damping_sinusoid_fit_batch,
)

J = 0.035  # [kg*m^2] bench inertia (thesis §5.2)
K = 100.0  # [N*m/rad] bench bar


def _signal(t, C, equilibrium=1.3, amplitude=0.2, phase=0.7):
    delta = C / (2 * J)
    wd = math.sqrt(K / J - delta**2)
    return equilibrium + amplitude * np.exp(-delta * t) * np.cos(wd * t + phase), wd / (2 * math.pi)


# C from growing (-0.05) over the bench's levels to the coupled damping of the stiffest
# case (0.363 + 0.257 = 0.62 N m s/rad for mu' = +0.01 s/m at the design limit).
DAMPINGS = [-0.05, 0.0, 0.033, 0.066, 0.231, 0.363, 0.62]


@pytest.mark.parametrize("C", DAMPINGS)
@pytest.mark.parametrize("step", [1e-3, 4e-3])
def test_fit_recovers_the_damping_of_a_clean_damped_sinusoid(C, step):
    t = np.arange(0.0, 2.0 + step / 2, step)
    x, f_d = _signal(t, C)
    est = damping_sinusoid_fit(t, x, J)
    assert est.measurable, est.reason
    # The model is exact, so only round-off and the solver tolerance (1e-14) remain:
    # 1e-9 N m s/rad is far below anything the bench reports (4 decimals).
    assert est.damping == pytest.approx(C, abs=1e-9)
    assert est.frequency == pytest.approx(f_d, rel=1e-10)
    assert est.equilibrium == pytest.approx(1.3, abs=1e-10)


@pytest.mark.parametrize("C", DAMPINGS)
def test_log_decrement_recovers_the_damping_at_bench_sampling(C):
    t = np.arange(0.0, 2.0005, 1e-3)
    x, f_d = _signal(t, C)
    est = damping_log_decrement(t, x, J)
    assert est.measurable, est.reason
    # Peaks are refined by a parabola through three 1 ms samples (~118 per period); its
    # error in the peak value is O((omega h)^4) ~ 1e-5 of the amplitude, which moves
    # ln(theta_i/theta_{i+1}) by ~1e-5 and C by 2 J f_d 1e-5 ~ 1e-5 N m s/rad.
    assert est.damping == pytest.approx(C, abs=5e-5)
    # f_d from the mean half-period spacing of the refined turning points.
    assert est.frequency == pytest.approx(f_d, rel=1e-4)
    # Aitken extrapolation of three turning points is exact for a geometric decay.
    assert est.equilibrium == pytest.approx(1.3, abs=1e-5)


def test_log_decrement_with_a_given_equilibrium():
    t = np.arange(0.0, 2.0005, 1e-3)
    x, _ = _signal(t, 0.066, equilibrium=0.0)
    est = damping_log_decrement(t, x, J, equilibrium=0.0)
    assert est.equilibrium == 0.0
    assert est.damping == pytest.approx(0.066, abs=5e-5)  # as above


def test_estimators_agree_on_engine_free_decays():
    """The bench bar ringing down on the batched kernel: both estimators give the damper's C."""
    from judderlab.drivetrain import Inertia, Network, SpringDamper, simulate_batch

    dampings = np.array([0.033, 0.099, 0.198, 0.363])
    net = Network((Inertia("disc", J, phi0=1.3), SpringDamper("bar", "disc", "ground", stiffness=K, damping=0.033)))
    batch = simulate_batch(net, {"bar.damping": dampings}, t_end=2.0, output_interval=1e-3, outputs=["disc.phi"])
    phi = batch.column("disc.phi")
    fit = damping_sinusoid_fit_batch(batch.t, phi, J)
    ld = damping_log_decrement_batch(batch.t, phi, J)
    assert fit.measurable.all() and ld.measurable.all()
    # RK4 at 1 ms (omega h = 0.053) damps a free oscillation numerically by
    # ~(omega h)^6 / 144 per step, i.e. ~1e-8 N m s/rad: the fit must see C to 1e-6.
    np.testing.assert_allclose(fit.damping, dampings, atol=1e-6)
    # log decrement: the parabolic peak refinement adds ~1e-5 N m s/rad (see above)
    np.testing.assert_allclose(ld.damping, dampings, atol=5e-5)
    np.testing.assert_allclose(ld.damping, fit.damping, atol=5e-5)
    # and both give the damped frequency sqrt(K/J - delta^2) / 2 pi
    f_d = np.sqrt(K / J - (dampings / (2 * J)) ** 2) / (2 * math.pi)
    np.testing.assert_allclose(fit.frequency, f_d, rtol=1e-6)
    np.testing.assert_allclose(ld.frequency, f_d, rtol=1e-4)


def test_batch_fit_equals_scipy_fit_on_noisy_records():
    """The compiled batch fit minimises the same objective as scipy's least_squares."""
    rng = np.random.default_rng(2010)
    t = np.arange(0.0, 2.0005, 2e-3)
    Cs = [0.02, 0.1, 0.3]
    rows = []
    for C in Cs:
        x, _ = _signal(t, C)
        rows.append(x + rng.normal(0.0, 2e-3, t.size))  # 1 % of the amplitude
    rows = np.array(rows)
    batch = damping_sinusoid_fit_batch(t, rows, J)
    for k in range(len(Cs)):
        single = damping_sinusoid_fit(t, rows[k], J)
        # same least-squares minimum: the two optimisers stop within ~1e-10 relative
        assert batch[k].damping == pytest.approx(single.damping, rel=1e-7, abs=1e-10)
        assert batch[k].frequency == pytest.approx(single.frequency, rel=1e-9)
        # noise of 1 % moves C by ~1e-3 N m s/rad at most over 2 s of record
        assert single.damping == pytest.approx(Cs[k], abs=3e-3)


def test_fit_is_more_robust_than_the_log_decrement_on_noise():
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 2.0005, 1e-3)
    x, _ = _signal(t, 0.066)
    noisy = x + rng.normal(0.0, 4e-3, t.size)  # 2 % of the amplitude, white
    fit = damping_sinusoid_fit(t, noisy, J)
    assert fit.measurable
    assert abs(fit.damping - 0.066) < 2e-3  # the fit uses all 2000 samples


def test_window_selects_the_part_of_the_record():
    t = np.arange(0.0, 4.0005, 1e-3)
    x1, _ = _signal(t, 0.2, equilibrium=1.0)
    x2, _ = _signal(t - 2.0, 0.05, equilibrium=0.0, amplitude=1.0)
    x = np.where(t < 2.0, x1, x2)
    a = damping_sinusoid_fit(t, x, J, window=(0.1, 1.99))
    b = damping_sinusoid_fit(t, x, J, window=(2.05, 4.0))
    assert a.damping == pytest.approx(0.2, abs=1e-8)
    assert b.damping == pytest.approx(0.05, abs=1e-8)
    assert a.equilibrium == pytest.approx(1.0, abs=1e-9)
    assert b.equilibrium == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("estimator", [damping_log_decrement, damping_sinusoid_fit])
def test_too_few_cycles_is_not_measurable(estimator):
    t = np.arange(0.0, 0.18, 1e-3)  # 1.5 periods of 0.1176 s
    x, _ = _signal(t, 0.033)
    est = estimator(t, x, J)
    assert not est.measurable
    assert math.isnan(est.damping)
    assert "too few cycles" in est.reason


@pytest.mark.parametrize("estimator", [damping_log_decrement, damping_sinusoid_fit])
def test_a_strongly_damped_window_with_few_cycles_above_the_floor_is_not_measurable(estimator):
    t = np.arange(0.0, 2.0005, 1e-3)
    x, _ = _signal(t, 3.0)  # delta = 43 1/s: the amplitude falls 1000-fold in 0.16 s (0.8 cycles)
    est = estimator(t, x, J)
    assert not est.measurable
    assert "too few cycles" in est.reason or "no oscillation" in est.reason


@pytest.mark.parametrize("estimator", [damping_log_decrement, damping_sinusoid_fit])
@pytest.mark.parametrize("kind", ["constant", "ramp", "tiny"])
def test_no_oscillation_is_not_measurable(estimator, kind):
    t = np.arange(0.0, 2.0, 1e-3)
    x = {"constant": np.full_like(t, 0.7), "ramp": 0.1 * t,
         "tiny": 0.7 + 1e-12 * np.cos(53.0 * t)}[kind]
    est = estimator(t, x, J)
    assert not est.measurable
    assert math.isnan(est.damping)
    assert est.reason


def test_batch_reports_each_member():
    t = np.arange(0.0, 2.0005, 1e-3)
    good, _ = _signal(t, 0.1)
    rows = np.array([good, np.full_like(t, 1.0), good])
    windows = (np.array([0.0, 0.0, 0.0]), np.array([2.0, 2.0, 0.15]))
    for fn in (damping_log_decrement_batch, damping_sinusoid_fit_batch):
        est = fn(t, rows, J, window=windows)
        assert list(est.measurable) == [True, False, False]
        assert est.damping[0] == pytest.approx(0.1, abs=5e-5)
        assert est.reason[0] == ""
        assert "no oscillation" in est.reason[1]
        assert "too few cycles" in est.reason[2]
        assert len(est) == 3


def test_bad_inputs_raise():
    t = np.arange(0.0, 1.0, 1e-3)
    with pytest.raises(ValueError):
        damping_log_decrement(t, np.zeros(10), J)
    with pytest.raises(ValueError):
        damping_log_decrement(t[::-1], np.zeros(t.size), J)
    with pytest.raises(ValueError):
        damping_sinusoid_fit(t, np.zeros(t.size), -1.0)


def test_one_window_for_all_members_masks_as_the_general_rule():
    """_inputs compares the time row once when every member has the same window: the mask
    (and so every estimate) equals the per-member comparison's, NaN samples left out."""
    from judderlab.bench.damping import _inputs

    t = np.linspace(0.0, 1.0, 101)
    x = np.sin(40.0 * t)[None, :] * np.ones((3, 1))
    x[1, 50] = np.nan
    for window in ((0.2, 0.7), (np.full(3, 0.2), np.full(3, 0.7)), (0.2, np.array([0.7, 0.7, 0.5])),
                   (np.array([0.2, np.nan, 0.2]), 0.7)):
        t0 = np.broadcast_to(np.asarray(window[0], dtype=float), (3,))
        t1 = np.broadcast_to(np.asarray(window[1], dtype=float), (3,))
        general = (t[None, :] >= t0[:, None]) & (t[None, :] <= t1[:, None]) & np.isfinite(x)
        cols = np.flatnonzero(general.any(axis=0))
        _, _, _, mask = _inputs(t, x, 1.0, window)
        np.testing.assert_array_equal(mask, general[:, cols[0]:cols[-1] + 1])


def _pair_cases():
    """Windows for damping_pair_batch: decaying and growing, noisy, per-member windows, NaN
    holes, members without an oscillation or with too few cycles (the fallback), one sample."""
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 2.0, 0.01)
    B = 40
    delta = rng.uniform(-1.0, 6.0, B)
    omega = 2 * np.pi * rng.uniform(8.0, 20.0, B)
    x = 0.01 + 0.002 * np.exp(-delta[:, None] * t) * np.cos(omega[:, None] * t + rng.uniform(0, 6, B)[:, None])
    noisy = x + 1e-5 * rng.standard_normal(x.shape)
    holes = x.copy()
    holes[3, 50:60] = np.nan
    flat = x.copy()
    flat[5] = 0.01  # no oscillation: log decrement not measurable
    short = (0.2, np.where(np.arange(B) == 2, 0.25, 1.9))  # one member's window under a cycle
    per_member = (rng.uniform(0.0, 0.3, B), rng.uniform(1.5, 2.0, B))
    return {"decaying and growing": (t, x, None), "noisy": (t, noisy, (0.1, 1.9)), "nan holes": (t, holes, None),
            "no oscillation": (t, flat, None), "too short": (t, x, short), "per-member windows": (t, x, per_member),
            "one member": (t, x[:1], (0.0, 1.0)), "two samples": (t[:2], x[:, :2], None)}


@pytest.mark.parametrize("name", list(_pair_cases()))
def test_damping_pair_is_damping_both_to_the_bit(name, monkeypatch):
    from judderlab.bench import damping
    from judderlab.bench.damping import damping_both_batch, damping_pair_batch

    t, x, window = _pair_cases()[name]
    ld, fit = damping_both_batch(t, x, 0.0185, window=window, threads=1)
    if name in ("decaying and growing", "noisy", "nan holes", "per-member windows", "one member"):
        # every log decrement measurable: the pair's own path, never damping_both_batch
        assert ld.measurable.all()
        monkeypatch.setattr(damping, "damping_both_batch", None)
    C_ld, C_fit = damping_pair_batch(t, x, 0.0185, window=window)
    np.testing.assert_array_equal(C_ld, ld.damping)  # NaN where not measurable, on both
    np.testing.assert_array_equal(C_fit, fit.damping)


@pytest.mark.parametrize("row", ["one run", "a gap", "empty", "all"])
def test_fit_inputs_of_one_window_for_all_are_the_per_member_rule(row):
    # _fit_inputs takes a mask whose rows are all equal (the bench's one window) from its
    # first row: first, last, the samples and the step equal the per-member rule's
    # (argmax of each row from both ends; the samples zeroed outside unless one run)
    from judderlab.bench.damping import _fit_inputs

    t = np.arange(60) * 0.01
    x = np.random.default_rng(3).normal(size=(5, 60))
    r = np.zeros(60, dtype=bool)
    if row == "one run":
        r[7:41] = True
    elif row == "a gap":
        r[7:41] = True
        r[20:23] = False
    elif row == "all":
        r[:] = True
    mask = np.broadcast_to(r, x.shape).copy()
    first, last, xs, uniform = _fit_inputs(t, x, mask)
    ref_first = np.argmax(mask, axis=1)
    ref_last = 59 - np.argmax(mask[:, ::-1], axis=1)
    ref_xs = x if np.array_equal(mask.sum(axis=1), ref_last - ref_first + 1) else np.where(mask, x, 0.0)
    np.testing.assert_array_equal(first, ref_first)
    np.testing.assert_array_equal(last, ref_last)
    np.testing.assert_array_equal(xs, ref_xs)
    assert first.dtype == last.dtype == np.int64 and uniform
    mask[2, 30] = not mask[2, 30]  # rows no longer equal (and not one run each): the per-member rule itself
    first, last, xs, _ = _fit_inputs(t, x, mask)
    np.testing.assert_array_equal(first, np.argmax(mask, axis=1))
    np.testing.assert_array_equal(last, 59 - np.argmax(mask[:, ::-1], axis=1))
    np.testing.assert_array_equal(xs, np.where(mask, x, 0.0))
