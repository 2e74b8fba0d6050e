"""mu points and engagement statistics on a hand-built engagement with known mu."""

import math

import numpy as np
import pytest

from judderlab.errors import IdentificationError
from judderlab.identify import Engagement, engagement_stats, friction_power_regime, mu_points

DT, W, RM, I = 0.02, 157.08, 0.0846, 2


def _engagement(mu0=0.42, gradient=-0.005, force=1800.0, n_ramp=15, n_slip=150):
    """Normal force ramps over n_ramp samples; disc speed rises linearly to W."""
    n = n_slip + 5
    t = np.arange(n) * DT
    fn = np.concatenate([force * np.arange(1, n_ramp + 1) / n_ramp, np.full(n - n_ramp, force)])
    disc = np.concatenate([np.linspace(0.0, W, n_slip + 1), np.full(n - n_slip - 1, W)])
    v = RM * (W - disc)
    tq = I * fn * RM * (mu0 + gradient * v)
    tq[n_slip:] = 0.0
    fn[n_slip + 2:] = force
    return t, np.full(n, W), disc, tq, fn, Engagement(0, n_slip, 0.0, n_slip * DT)


def test_mu_points_recover_the_law_and_skip_the_ramp():
    t, wm, wd, tq, fn, e = _engagement()
    pts = mu_points(t, wm, wd, tq, fn, e, mean_radius=RM, surfaces=I, min_force_fraction=0.95)
    # ramp reaches 95 % of 1800 N at sample 14 (15 * 0.95 = 14.25 -> index 14)
    assert pts.time[0] == pytest.approx(14 * DT)
    np.testing.assert_allclose(pts.mu, 0.42 - 0.005 * pts.v, rtol=1e-12)
    np.testing.assert_allclose(pts.v, RM * (wm - wd)[14:150], rtol=1e-12)


def test_scalar_force_excludes_ramp_by_time():
    t, wm, wd, tq, fn, e = _engagement(n_ramp=1)
    pts = mu_points(t, wm, wd, tq, 1800.0, e, mean_radius=RM, surfaces=I, ramp_duration=0.3)
    assert pts.time[0] == pytest.approx(0.3)
    np.testing.assert_allclose(pts.mu, 0.42 - 0.005 * pts.v, rtol=1e-12)


def test_mu_points_bad_arguments():
    t, wm, wd, tq, fn, e = _engagement()
    with pytest.raises(IdentificationError, match="normal_force"):
        mu_points(t, wm, wd, tq, fn[:-1], e, mean_radius=RM)
    with pytest.raises(IdentificationError, match="mean_radius"):
        mu_points(t, wm, wd, tq, fn, e, mean_radius=0.0)


def test_stats_energy_power_and_temperatures():
    t, wm, wd, tq, fn, e = _engagement(gradient=0.0, n_ramp=1)
    temp = 60.0 + t
    s = engagement_stats(t, wm, wd, tq, temp, e, outer_radius=0.1, inner_radius=0.067, surfaces=I)
    torque = I * 1800.0 * RM * 0.42
    # constant torque, slip speed falling linearly from W to 0 over the slip: E = T W t_s / 2;
    # the power is linear in time, so the trapezoidal rule is exact (rel 1e-9)
    assert s.dissipated_energy == pytest.approx(torque * W * e.slip_time / 2, rel=1e-9)
    area = I * math.pi * (0.1**2 - 0.067**2) * 1e4  # [cm^2], both sides
    assert s.peak_specific_power == pytest.approx(torque * W / area, rel=1e-9)
    assert s.mean_specific_power == pytest.approx(s.peak_specific_power / 2, rel=1e-9)
    assert s.regime == "fading"
    assert s.start_temperature == pytest.approx(60.0)
    assert s.peak_temperature == pytest.approx(60.0 + t[e.lock])
    assert s.slip_time == pytest.approx(3.0)


@pytest.mark.parametrize("q,regime", [(0.5, "wear"), (0.999, "wear"), (1.0, "thermal destruction"),
                                      (9.99, "thermal destruction"), (10.0, "fading"), (55.0, "fading")])
def test_regimes(q, regime):
    assert friction_power_regime(q) == regime
