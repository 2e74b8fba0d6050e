"""The bootstrap 95 % interval on engine-synthesised KDK24 records covers the truth in
about 95 % of seeded repetitions (issue 4, "What must be shown").

200 conditions of 10 engagements, 2 % torque noise, engagement-to-engagement scatter
(mu0 sd 0.005, mu' sd 0.001 s/m, F_n sd 100 N, recorded). The population law is the truth.
Coverage is binomial(200, 0.95), sd 1.5 %: accept 88-99 % (about -4.5 / +2.5 sd; this
seed gives 92.5 % for mu', 95 % for mu0). The unit test tests/unit/identify/test_uncertainty.py
does the same on synthetic points.
"""

from judderlab.dyno import synthesize_engagements
from judderlab.friction import LinearFriction
from judderlab.identify import analyse_record, bootstrap_condition


def test_bootstrap_interval_coverage_on_engine_records():
    n_cond, n_eng = 200, 10
    rec = synthesize_engagements(LinearFriction(0.42, -0.005), n_cond * n_eng, torque_noise=0.02,
                                 mu0_scatter=0.005, gradient_scatter=0.001, normal_force_scatter=100.0,
                                 seed=5)
    p = rec.parameters
    ana = analyse_record(rec.time, rec.motor_speed, rec.disc_speed, rec.torque, normal_force=rec.normal_force,
                         outer_radius=p.outer_radius, inner_radius=p.inner_radius, surfaces=p.surfaces)
    assert len(ana.points) == n_cond * n_eng
    hits_slope = hits_mu0 = 0
    for c in range(n_cond):
        u = bootstrap_condition(ana.points[c * n_eng:(c + 1) * n_eng], n_resamples=500, seed=c)
        hits_slope += u.slope_ci95[0] <= -0.005 <= u.slope_ci95[1]
        hits_mu0 += u.mu0_ci95[0] <= 0.42 <= u.mu0_ci95[1]
    assert 0.88 <= hits_slope / n_cond <= 0.99
    assert 0.88 <= hits_mu0 / n_cond <= 0.99
