"""The programme's thermal time line (programme.schedule): energy, heating, cooling, thermostat."""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.bench import RPM, BenchParameters, EngagementProtocol, bench_network
from judderlab.drivetrain import simulate_batch
from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction
from judderlab.friction.materials import parse_material
from judderlab.friction.thermal_map import facing_states, friction_map
from judderlab.programme.file import parse_programme
from judderlab.programme.schedule import (
    engagement_energy,
    force_impulse,
    plan_programme,
    stage_rngs,
)
from judderlab.thermal import ClutchThermal

MATERIAL = parse_material({"name": "M", "conditions": {
    "60C": {"law": "linear", "mu0": 0.42, "gradient": 0.004},
    "150C": {"law": "linear", "mu0": 0.44, "gradient": 0.002},
    "250C": {"law": "linear", "mu0": 0.40, "gradient": -0.006},
    "after-cooling-250C": {"law": "linear", "mu0": 0.43, "gradient": -0.003, "after_cooling": True},
}})


def _programme(stages, **top):
    return parse_programme({"stages": stages, **top})


@pytest.mark.parametrize("rpm", [200.0, 500.0, 800.0])
@pytest.mark.parametrize("gradient", [-0.006, 0.0, 0.01])
def test_closed_form_energy_matches_the_engine(rpm, gradient):
    p = BenchParameters(motor_speed=rpm * RPM, machine_damping=0.363)
    net = bench_network(LinearFriction(0.43, gradient), p)
    batch = simulate_batch(net, {"brake.damping": np.array([0.363])}, t_end=4.31, output_interval=1e-3, dt=1e-3,
                           outputs=["clutch.E"], energy=True)
    engine = batch.column("clutch.E")[0][-1]
    v = p.mean_radius * p.motor_speed
    closed = engagement_energy(0.43 + gradient * v, v, force_impulse(EngagementProtocol(), p.normal_force),
                               p.surfaces, normal_force=p.normal_force, mean_radius=p.mean_radius,
                               stiffness=p.stiffness)
    # Eq. (1) neglects only the disc's oscillation about its equilibrium (a few rad/s
    # against 21-84 rad/s of slip, averaging out for a linear law); 0.1 % covers it and the
    # engine's RK4 error (1e-7 relative), while a missing wind-up term (80 J) would fail
    # it at 200 rpm (1.4 %)
    assert closed == pytest.approx(engine, rel=1e-3)


def test_force_impulse_of_the_default_protocol():
    # ramp 0.3 s (mean F/2), slip 2.0 s at F, opening 0.01 s (mean F/2)
    assert force_impulse(EngagementProtocol(), 1800.0) == pytest.approx(1800.0 * 2.155, rel=1e-12)


def test_heating_and_cooling_between_engagements_follow_the_closed_form():
    thermal = ClutchThermal()
    prog = _programme([{"speed": "500 rpm", "temperature": "200 degC", "engagements": 40, "pause": "20 s",
                        "tolerance": 500}], facing={"initial_temperature": "100 degC"})
    s = plan_programme(friction_map(MATERIAL), prog, thermal, BenchParameters(), EngagementProtocol())
    assert s.warmups == [0] and s.wait == [0.0]  # the band 200 +- 500 K never intervenes
    cycle = EngagementProtocol().windows().end + 20.0
    # independent recomputation: rise share*E/C_p, then exp(-cycle/tau) towards the ambient
    expected = thermal.ambient + (s.plate[:-1] + thermal.plate_share * s.energy[:-1] / thermal.plate_capacity
                                  - thermal.ambient) * math.exp(-cycle / thermal.plate_time_constant)
    np.testing.assert_allclose(s.plate[1:], expected, rtol=1e-13)
    expected_f = thermal.ambient + (s.flywheel[:-1] + (1 - thermal.plate_share) * s.energy[:-1]
                                    / thermal.flywheel_capacity - thermal.ambient) * math.exp(
        -cycle / thermal.flywheel_time_constant)
    np.testing.assert_allclose(s.flywheel[1:], expected_f, rtol=1e-13)
    np.testing.assert_allclose(np.diff(s.time), cycle, rtol=1e-12)
    assert s.plate[0] == 100.0


def test_thermostat_holds_the_band_and_warm_up_reaches_it():
    prog = _programme([{"speed": "800 rpm", "temperature": "150 degC", "engagements": 200, "pause": "1 s",
                        "tolerance": 5, "cool_to": "50 degC"},
                       {"speed": "200 rpm", "temperature": "60 degC", "engagements": 50, "pause": "1 s"}])
    s = plan_programme(friction_map(MATERIAL), prog, ClutchThermal(), BenchParameters(), EngagementProtocol())
    first = s.stage == 0
    assert s.warmups[0] > 0  # from the ambient 25 degC
    assert np.all(s.plate[first] >= 145.0) and np.all(s.plate[first] <= 155.0)
    assert s.wait[0] > 0  # at 800 rpm a rise of ~7 K exceeds the band: the bench waits
    # after cool_to 50 degC the next stage starts below its band and warms up to it
    assert s.warmups[1] > 0 and np.all(s.plate[~first] >= 55.0) and np.all(s.plate[~first] <= 65.0)
    assert s.end[0] < s.start[1] + 1e-9


def test_unreachable_target_is_an_error():
    prog = _programme([{"speed": "200 rpm", "temperature": "250 degC", "engagements": 5, "pause": "60 s"}])
    with pytest.raises(ModelError, match="cannot be reached"):
        plan_programme(friction_map(MATERIAL), prog, ClutchThermal(), BenchParameters(), EngagementProtocol())


def test_after_cooling_states_follow_the_rule():
    prog = _programme([{"speed": "500 rpm", "temperature": "250 degC", "engagements": 30, "cool_to": "40 degC"},
                       {"speed": "500 rpm", "temperature": "60 degC", "engagements": 30}])
    fmap = friction_map(MATERIAL)
    s = plan_programme(fmap, prog, ClutchThermal(), BenchParameters(), EngagementProtocol())
    applies, _ = facing_states(s.plate, fmap.stress_temperatures, cooled_below=fmap.cooled_below,
                               stress_margin=fmap.stress_margin, peaks=s.peak)
    np.testing.assert_array_equal(s.applies, applies)
    assert np.all(s.applies[s.stage == 0] == -1)  # hot: the map
    assert np.all(s.applies[s.stage == 1] == 0)  # stressed at 250, then cooled: after cooling


def test_scatter_draws_depend_only_on_seed_and_stage():
    prog = _programme([{"speed": "500 rpm", "temperature": "60 degC", "engagements": 20},
                       {"speed": "800 rpm", "temperature": "60 degC", "engagements": 10}],
                      seed=7, scatter={"mu0": 0.01, "gradient": "0.001 s/m"})
    s = plan_programme(friction_map(MATERIAL), prog, ClutchThermal(), BenchParameters(), EngagementProtocol())
    z = stage_rngs(7, 2)[1].standard_normal((10, 2))
    np.testing.assert_array_equal(s.d_mu0[20:], 0.01 * z[:, 0])
    np.testing.assert_array_equal(s.d_gradient[20:], 0.001 * z[:, 1])
    assert np.std(s.d_gradient) > 0
