"""Launch scenario steps: cushion-spring engagement, parking brake, engine models."""

import math

import numpy as np
import pytest

from judderlab.drivetrain.signals import evaluate
from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction
from judderlab.vehicle import c180
from judderlab.vehicle.scenario import (
    RPM,
    ConstantTorque,
    IdleController,
    LaunchScenario,
    ParkingBrake,
    PedalRelease,
    cushion_spring_force,
)


def test_cushion_curve_ends():
    assert cushion_spring_force(0.0, 4300.0) == 0.0
    assert cushion_spring_force(1.0, 4300.0) == pytest.approx(4300.0)
    assert cushion_spring_force(2.0, 4300.0) == pytest.approx(4300.0)  # fully compressed
    assert cushion_spring_force(0.5, 4300.0, exponent=2.0) == pytest.approx(4300.0 / 4)


def test_pedal_release_passes_the_parts_levels():
    v = c180()
    p = PedalRelease(start=0.1, part_a_duration=0.05, part_a_level=0.05, part_b_duration=0.1,
                     part_b_level=1 / 3, part_c_start=2.0, part_c_duration=0.3)
    force = LaunchScenario(pedal=p).normal_force(v)
    assert evaluate(force, 0.05) == 0.0                       # open before the facings touch
    assert evaluate(force, 0.15) == pytest.approx(0.05 * v.clamp_load)  # end of part A
    assert evaluate(force, 0.25) == pytest.approx(v.clamp_load / 3)     # end of part B
    assert evaluate(force, 1.9) == pytest.approx(v.clamp_load / 3)      # held while launching
    assert evaluate(force, 2.31) == pytest.approx(v.clamp_load)         # part C: full clamp load
    t = np.linspace(0, 3, 601)
    assert np.all(np.diff(evaluate(force, t)) >= -1e-9)               # the pedal only rises


def test_parking_brake_released_when_the_clutch_can_hold_the_car():
    v = c180()
    law = LinearFriction(0.43, -0.0015)
    sc = LaunchScenario()
    t_rel = sc.release_time(v, law)
    capacity = lambda t: v.surfaces * v.mean_radius * law.mu(v.mean_radius * sc.engine.initial_speed) * \
        evaluate(sc.normal_force(v), t)
    assert capacity(t_rel) >= v.hill_holding_torque
    assert capacity(t_rel - 2e-3) < v.hill_holding_torque  # not much later than needed
    fixed = LaunchScenario(parking_brake=ParkingBrake(release=0.3))
    assert fixed.release_time(v, law) == 0.3
    road = fixed.road_force(v, law)
    assert evaluate(road, 0.2) > evaluate(road, 0.4) == pytest.approx(v.rolling_resistance_force)


def test_hill_holding_torque_closed_form():
    v = c180()
    g = 9.80665
    alpha = math.atan(0.16)
    expected = v.vehicle_mass * g * (math.sin(alpha) + v.rolling_resistance * math.cos(alpha)) * \
        v.wheel_radius / (v.gear_ratio * v.final_drive_ratio)
    assert v.hill_holding_torque == pytest.approx(expected)


def test_idle_controller_pulls_the_unloaded_engine_to_idle():
    """J1 w' = k (w_idle - w) with the clutch open: w = w_idle + (w0 - w_idle) exp(-k t / J1)."""
    from judderlab.drivetrain import simulate
    from judderlab.vehicle.preset import vehicle_network

    v = c180()
    engine = IdleController(idle_speed=800 * RPM, gain=1.5, throttle_times=(0.0,), throttle_torques=(0.0,),
                            initial_speed=1000 * RPM)
    sc = LaunchScenario(engine=engine, pedal=PedalRelease(start=1.0, part_c_start=2.0), t_end=0.9)
    res = simulate(vehicle_network(v, LinearFriction(0.43), sc), t_end=0.9, solver="reference")
    t = res.t
    expected = 800 * RPM + 200 * RPM * np.exp(-1.5 * t / v.engine_side_inertia)
    # reference solver at rtol 1e-10: agreement to 1e-6 rad/s
    np.testing.assert_allclose(res["engine.w"], expected, atol=1e-6)


@pytest.mark.parametrize("kwargs", [{"part_b_level": 1.5}, {"part_a_level": 0.5, "part_b_level": 0.3},
                                    {"part_c_start": 0.1}, {"part_a_duration": 0.0}])
def test_pedal_release_rejects_bad_steps(kwargs):
    with pytest.raises(ModelError):
        PedalRelease(**kwargs)


def _vehicle_file(tmp_path, launch_table):
    from importlib import resources

    text = (resources.files("judderlab.vehicle") / "data" / "c180.toml").read_text()
    path = tmp_path / "car.toml"
    path.write_text(text + "\n[launch]\n" + launch_table)
    return path


def test_launch_table_of_a_vehicle_file(tmp_path):
    from judderlab.vehicle.preset import load_launch

    v, sc = load_launch(_vehicle_file(tmp_path, 'engine_torque = "100 N*m"\nengine_speed = "1800 rpm"\n'
                                                'part_b_level = 0.4\nt_end = "2.5 s"\n'))
    assert v == c180()
    assert sc.engine == ConstantTorque(100.0, 1800 * RPM)
    assert sc.pedal.part_b_level == 0.4 and sc.t_end == 2.5
    _, idle = load_launch(_vehicle_file(tmp_path, 'idle_speed = "850 rpm"\ngovernor_gain = "2 N*m*s/rad"\n'
                                                  'throttle_times = ["0 s", "0.5 s"]\n'
                                                  'throttle_torques = ["10 N*m", "80 N*m"]\n'))
    assert isinstance(idle.engine, IdleController) and idle.engine.throttle_torques == (10.0, 80.0)
    assert idle.engine.initial_speed == pytest.approx(850 * RPM)


@pytest.mark.parametrize("table, field", [
    ('engine_torq = "90 N*m"\n', "launch.engine_torq"),
    ('engine_speed = "90 N*m"\n', "launch.engine_speed"),
    ('part_b_level = 1.5\n', "launch.part_b_level"),
    ('engine_torque = "90 N*m"\nidle_speed = "800 rpm"\n', "launch.engine_torque"),
])
def test_launch_table_errors_name_the_key(tmp_path, table, field):
    from judderlab.vehicle.preset import load_launch

    path = _vehicle_file(tmp_path, table)
    with pytest.raises(ModelError) as err:
        load_launch(path)
    assert err.value.field == field and str(path) in str(err.value)
