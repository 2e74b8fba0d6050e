"""The KDK24 preset: geometry, network, closed-form engagement energy."""

import math

import numpy as np
import pytest

from judderlab.drivetrain import simulate
from judderlab.dyno import RPM, DynoParameters, dyno_network, synthesize_engagements
from judderlab.errors import ModelError
from judderlab.friction import LinearFriction, StribeckFriction


def test_defaults_and_geometry():
    p = DynoParameters()
    assert p.inertia == 2.0 and p.motor_speed == pytest.approx(1500 * RPM) and p.normal_force == 1800.0
    # Eq. (3.14) for 0.100 / 0.067 m: (2/3)(1e-3 - 3.00763e-4)/(1e-2 - 4.489e-3)
    assert p.mean_radius == pytest.approx(0.0845868, rel=1e-6)
    assert p.facing_area == pytest.approx(math.pi * (0.01 - 0.004489))
    assert p.engagement_energy == pytest.approx(0.5 * 2.0 * (50 * math.pi) ** 2)  # 24.67 kJ
    assert p.with_(inertia=1.0).inertia == 1.0


@pytest.mark.parametrize("field,value", [("inertia", 0.0), ("inner_radius", 0.2), ("surfaces", 1.5),
                                         ("normal_force", -1.0)])
def test_invalid_parameters(field, value):
    with pytest.raises(ModelError, match=field):
        DynoParameters(**{field: value})


@pytest.mark.parametrize("law", [LinearFriction(0.42, -0.013), LinearFriction(0.42, 0.013)])
def test_reference_solver_energy_closed_form(law):
    # prescribed motor speed, flywheel from rest to lock-up: dissipated = J w^2 / 2
    # whatever the law; the reference integrator's energy balance to rtol 1e-6
    p = DynoParameters()
    res = simulate(dyno_network(law, p), t_end=4.5, output_interval=0.01, solver="reference")
    assert res.dissipated["clutch"] == pytest.approx(p.engagement_energy, rel=1e-6)
    assert res["flywheel.w"][-1] == pytest.approx(p.motor_speed, rel=1e-9)
    assert [e.kind for e in res.events_of("clutch")][-1] == "stick"


def test_synthesis_truth_and_shapes():
    rec = synthesize_engagements(LinearFriction(0.42, -0.005), 3, mu0_scatter=0.01, normal_force_scatter=100.0,
                                 torque_noise=0.02, seed=5)
    n = rec.time.size
    assert all(a.shape == (n,) for a in (rec.motor_speed, rec.disc_speed, rec.torque, rec.normal_force,
                                         rec.temperature))
    assert np.all(np.diff(rec.time) == pytest.approx(0.02))
    assert len(rec.truth) == 3 and all(t.lock_time is not None for t in rec.truth)
    assert len({t.friction.mu0 for t in rec.truth}) == 3 and len({t.normal_force for t in rec.truth}) == 3
    assert all(t.dissipated_energy == pytest.approx(rec.parameters.engagement_energy, rel=1e-6)
               for t in rec.truth)
    # the pressure plate warms by about E / C = 24.7 kJ / 4000 J/K = 6.2 K per engagement
    assert rec.temperature.max() - rec.temperature[0] == pytest.approx(3 * 6.17, rel=0.1)
    again = synthesize_engagements(LinearFriction(0.42, -0.005), 3, mu0_scatter=0.01,
                                   normal_force_scatter=100.0, torque_noise=0.02, seed=5)
    np.testing.assert_array_equal(rec.torque, again.torque)


def test_synthesis_rejects_scatter_on_other_laws():
    with pytest.raises(ModelError, match="StribeckFriction"):
        synthesize_engagements(StribeckFriction(0.4, 0.5, 1.0), 1, mu0_scatter=0.01)
    with pytest.raises(ModelError, match="2 friction laws for 3"):
        synthesize_engagements([LinearFriction(0.4, 0.0)] * 2, 3)


def test_speed_quantisation_and_cut():
    rec = synthesize_engagements(LinearFriction(0.42, 0.0), 2, speed_resolution=0.5, cut_last=True)
    np.testing.assert_allclose(rec.disc_speed / 0.5, np.round(rec.disc_speed / 0.5), atol=1e-9)
    assert rec.cut and rec.truth[-1].lock_time is None
    assert rec.disc_speed[-1] < 0.7 * rec.parameters.motor_speed  # ends mid-slip
