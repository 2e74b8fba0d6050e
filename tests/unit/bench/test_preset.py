"""The bench preset network (thesis parameters, §5.2 and §5.4)."""

import math

import pytest

from judderlab.bench import BenchParameters, RPM, bench_network, equilibrium_angle, natural_frequency, \
    operating_sliding_speed
from judderlab.drivetrain import Clutch, Damper, Inertia, SpeedSource, SpringDamper
from judderlab.errors import ModelError
from judderlab.friction import LinearFriction


def test_thesis_defaults():
    p = BenchParameters()
    assert (p.inertia, p.stiffness, p.mean_radius, p.surfaces, p.normal_force) == (0.035, 100.0, 0.0845, 2, 1800.0)
    assert p.motor_speed == pytest.approx(500 * 2 * math.pi / 60, rel=1e-15)
    assert p.machine_damping == 0.033
    assert natural_frequency(p) == pytest.approx(8.5072, abs=1e-4)  # sqrt(K/J)/2pi (thesis: "9 Hz")
    assert operating_sliding_speed(p) == pytest.approx(4.4244, abs=1e-4)  # r_m * 500 rpm
    assert equilibrium_angle(0.5, p) == pytest.approx(1.521, abs=1e-3)


def test_network_components():
    law = LinearFriction(0.5, -0.003)
    net = bench_network(law, BenchParameters(motor_speed=200 * RPM, machine_damping=0.066))
    motor, disc, bar, brake, clutch = net.components
    assert isinstance(motor, SpeedSource) and motor.speed.value == pytest.approx(200 * RPM)
    assert isinstance(disc, Inertia) and disc.J == 0.035
    assert isinstance(bar, SpringDamper) and bar.stiffness == 100.0 and bar.damping == 0.0
    assert isinstance(brake, Damper) and brake.damping == 0.066
    assert isinstance(clutch, Clutch) and (clutch.a, clutch.b) == ("motor", "disc")
    assert clutch.friction == law and clutch.surfaces == 2 and clutch.mean_radius == 0.0845
    assert clutch.normal_force.values == (0.0, 1800.0, 1800.0, 0.0)


@pytest.mark.parametrize("kwargs", [dict(inertia=0.0), dict(stiffness=-1.0), dict(motor_speed=float("nan")),
                                    dict(machine_damping=-0.1), dict(surfaces=1.5), dict(normal_force=0.0)])
def test_bad_parameters(kwargs):
    with pytest.raises(ModelError):
        BenchParameters(**kwargs)
