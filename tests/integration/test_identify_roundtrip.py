"""Round trip: engine-synthesised KDK24 records with known friction laws -> segmentation ->
mu(v) points -> fits (issue 4, "What must be shown").

Noise budget: 2 % torque noise is sigma_T = 0.02 * i F_n r_m mu0 = 2.56 N*m, i.e.
sigma_mu = 0.0084 per sample. One engagement gives ~125 slipping samples at 50 Hz over
v = 0.2..12.6 m/s (std(v) = 3.6 m/s), so SE(mu') = 0.0084 / (sqrt(125) 3.6) = 2.1e-4 s/m
per engagement and 6.6e-5 s/m pooled over 10; SE(mu0) = 5e-4 pooled. The issue's
tolerances (+-0.0005 s/m, +-0.005) are then > 7 standard errors; the tests also check
the errors against 4 stated standard errors.
"""

import numpy as np
import pytest
from scipy.stats import t as t_dist

from judderlab.dyno import synthesize_engagements
from judderlab.friction import LinearFriction, PolynomialFriction
from judderlab.identify import (
    engagement_stats,
    fit_condition,
    mu_points,
    segment_engagements,
    select_model,
)


def _identify(rec, *, recorded_force=True):
    p = rec.parameters
    seg = segment_engagements(rec.time, rec.motor_speed, rec.disc_speed, rec.torque)
    force = rec.normal_force if recorded_force else p.normal_force
    pts = [mu_points(rec.time, rec.motor_speed, rec.disc_speed, rec.torque, force, e,
                     mean_radius=p.mean_radius, surfaces=p.surfaces, sync_tolerance=seg.sync_tolerance)
           for e in seg]
    return seg, pts


@pytest.mark.parametrize("recorded_force", [True, False])
@pytest.mark.parametrize("gradient", [-0.013, -0.005, 0.0, 0.005, 0.013])
def test_linear_laws_identified(gradient, recorded_force):
    rec = synthesize_engagements(LinearFriction(0.42, gradient), 10, torque_noise=0.02, seed=11)
    seg, pts = _identify(rec, recorded_force=recorded_force)
    assert len(seg) == 10 and seg.incomplete == ()
    cf = fit_condition(pts)
    params, report = cf.pooled
    assert params["gradient"] == pytest.approx(gradient, abs=5e-4)
    assert params["mu0"] == pytest.approx(0.42, abs=5e-3)
    assert params["gradient"] == pytest.approx(gradient, abs=4 * report.standard_errors["gradient"])
    assert params["mu0"] == pytest.approx(0.42, abs=4 * report.standard_errors["mu0"])
    assert report.standard_errors["gradient"] == pytest.approx(6.6e-5, rel=0.25)
    assert report.residual_std == pytest.approx(0.0084, rel=0.1)
    assert cf.mean["gradient"] == pytest.approx(gradient, abs=5e-4)


def test_linear_truth_chosen_linear_and_polynomial_truth_polynomial():
    lin = synthesize_engagements(LinearFriction(0.42, -0.003), 10, torque_noise=0.02, seed=3)
    _, pts = _identify(lin)
    choice = select_model(np.concatenate([p.v for p in pts]), np.concatenate([p.mu for p in pts]))
    assert choice.model == "linear"
    # F6 at 250 degC shape (thesis ch. 6): negative linear term, positive quadratic term
    truth = PolynomialFriction((0.40, -0.012, 0.0008))
    poly = synthesize_engagements(truth, 10, torque_noise=0.02, seed=3)
    _, pts = _identify(poly)
    choice = select_model(np.concatenate([p.v for p in pts]), np.concatenate([p.mu for p in pts]))
    assert choice.model == "polynomial"
    cf = fit_condition(pts, model="polynomial")
    for k, c in enumerate(truth.coefficients):
        se = cf.pooled[1].standard_errors[f"c{k}"]
        assert cf.pooled[0]["coefficients"][k] == pytest.approx(c, abs=4 * se)


def test_mean_of_fits_interval_covers_truth():
    # 40 conditions of 10 engagements with engagement-to-engagement scatter
    # (mu0 sd 0.005, mu' sd 0.001 s/m, F_n sd 100 N recorded): the t(9) 95 % interval of
    # the mean of per-engagement gradients covers the population gradient. Coverage is
    # binomial(40, 0.95), sd 3.4 %; accept >= 85 % (~3 sd).
    n_cond, n_eng = 40, 10
    rec = synthesize_engagements(LinearFriction(0.42, -0.005), n_cond * n_eng, torque_noise=0.02,
                                 mu0_scatter=0.005, gradient_scatter=0.001, normal_force_scatter=100.0,
                                 seed=2024)
    seg, pts = _identify(rec)
    assert len(seg) == n_cond * n_eng
    q = t_dist.ppf(0.975, n_eng - 1)
    hits = 0
    for c in range(n_cond):
        cf = fit_condition(pts[c * n_eng:(c + 1) * n_eng])
        hits += abs(cf.mean["gradient"] + 0.005) <= q * cf.standard_error["gradient"]
    assert hits / n_cond >= 0.85


def test_segmentation_finds_every_engagement_and_reports_the_cut_one():
    rec = synthesize_engagements(LinearFriction(0.42, 0.005), 8, torque_noise=0.02, cut_last=True, seed=7)
    seg = segment_engagements(rec.time, rec.motor_speed, rec.disc_speed, rec.torque)
    assert len(seg) == 7
    assert [(i.reason, i.start_time) for i in seg.incomplete] == [
        ("record ends before lock-up", pytest.approx(rec.truth[-1].start_time, abs=0.1))]
    # lock-up found within 2 samples of the engine's stick event (the slip falls by
    # ~60 rad/s^2, so the 1.57 rad/s sync tolerance is reached < 1 sample early)
    locks = [e.lock_time for e in seg]
    assert locks == pytest.approx([t.lock_time for t in rec.truth[:7]], abs=0.04)
    # closing detected within the 0.3 s ramp
    starts = [e.start_time - t.start_time for e, t in zip(seg, rec.truth)]
    assert all(0 <= s <= 0.3 for s in starts)


@pytest.mark.parametrize("noise,rtol", [(0.0, 2e-3), (0.02, 1e-2)])
def test_energy_per_engagement_closed_form(noise, rtol):
    # prescribed 1500 rpm motor, 2.0 kg*m^2 from rest to lock-up: E = J w^2 / 2 = 24.67 kJ.
    # Noise-free: 50 Hz trapezoid and the lock-up between samples cost < 0.1 % (rtol 0.2 %).
    # 2 % noise: sum of ~140 noisy samples * slip speed * dt, sd ~ 50 J = 0.2 % (rtol 1 %).
    rec = synthesize_engagements(LinearFriction(0.42, -0.005), 5, torque_noise=noise, seed=1)
    p = rec.parameters
    seg = segment_engagements(rec.time, rec.motor_speed, rec.disc_speed, rec.torque)
    stats = [engagement_stats(rec.time, rec.motor_speed, rec.disc_speed, rec.torque, rec.temperature, e,
                              outer_radius=p.outer_radius, inner_radius=p.inner_radius, surfaces=p.surfaces)
             for e in seg]
    energies = [s.dissipated_energy for s in stats]
    assert energies == pytest.approx([p.engagement_energy] * 5, rel=rtol)
    # temperature rises through every engagement and between start and peak
    assert all(s.peak_temperature > s.start_temperature for s in stats)
    # peak power ~ T * w at the start of slip: 2 * 1800 * 0.0846 * 0.36 * 157 / 346 cm^2 ~ 50 W/cm^2
    assert all(40 < s.peak_specific_power < 60 and s.regime == "fading" for s in stats)
    assert [s.slip_time for s in stats] == pytest.approx(
        [t.lock_time - t.start_time for t in rec.truth], abs=0.1)


def test_analyse_record_matches_the_steps():
    from judderlab.identify import analyse_record

    rec = synthesize_engagements(LinearFriction(0.42, 0.005), 4, torque_noise=0.02, seed=9, cut_last=True)
    p = rec.parameters
    ana = analyse_record(rec.time, rec.motor_speed, rec.disc_speed, rec.torque, normal_force=p.normal_force,
                         outer_radius=p.outer_radius, inner_radius=p.inner_radius, surfaces=p.surfaces,
                         temperature=rec.temperature)
    assert len(ana.points) == len(ana.stats) == 3 and len(ana.segmentation.incomplete) == 1
    assert ana.mean_radius == pytest.approx(p.mean_radius)
    seg, pts = _identify(rec, recorded_force=False)
    for a, b in zip(ana.points, pts):
        np.testing.assert_array_equal(a.mu, b.mu)


def test_stribeck_law_identified_from_engine_records():
    # a falling-then-flat Stribeck law; 0.5 % torque noise (sigma_mu ~ 0.0024), 10
    # engagements pooled: parameters within 4 stated standard errors
    from judderlab.friction import StribeckFriction
    from judderlab.identify import fit_stribeck_lstsq

    truth = StribeckFriction(mu_coulomb=0.38, mu_static=0.46, stribeck_velocity=3.0, exponent=2.0, viscous=0.002)
    rec = synthesize_engagements(truth, 10, torque_noise=0.005, seed=4)
    _, pts = _identify(rec)
    params, report = fit_stribeck_lstsq(np.concatenate([p.v for p in pts]), np.concatenate([p.mu for p in pts]))
    for name in ("mu_coulomb", "mu_static", "stribeck_velocity", "viscous"):
        assert params[name] == pytest.approx(getattr(truth, name), abs=4 * report.standard_errors[name])
