"""Quantity arguments of the Python API: plain SI numbers, unit strings, pint quantities.

The reference for "500 rpm" is the definition 1 rpm = 2 pi / 60 rad/s (written out here,
not taken from judderlab); conversions are compared to 1e-12 relative (a few float
roundings in the parser's multiplication). The sweep is compared with separate calls to
the bit: the same members of a kernel batch must give the same numbers whatever else is
in the batch.
"""

from __future__ import annotations

import math

import numpy as np
import pint
import pytest

from judderlab.bench.run import BenchCase, cases_from_materials, run_bench
from judderlab.errors import UnitError
from judderlab.friction.laws import LinearFriction
from judderlab.friction.materials import shipped_materials
from judderlab.quantity import as_si, as_si_list

UREG = pint.UnitRegistry()
RPM_REF = 2.0 * math.pi / 60.0


@pytest.mark.parametrize("value", ["500 rpm", "500rpm", 500 * UREG.rpm, UREG.Quantity(500, "revolution/minute")])
def test_500_rpm_is_500_2pi_over_60_rad_s(value):
    assert as_si(value, "angular_velocity", "speeds") == pytest.approx(500 * RPM_REF, rel=1e-12)


def test_plain_number_stays_si():
    assert as_si(500, "angular_velocity", "speeds") == 500.0
    assert as_si(np.float32(0.5), "rotational_damping", "damping") == pytest.approx(0.5, rel=1e-7)
    assert as_si("1.8 kN", "force", "clamp") == pytest.approx(1800.0, rel=1e-12)
    assert as_si(1.8 * UREG.kN, "force", "clamp") == pytest.approx(1800.0, rel=1e-12)


def test_lists_and_arrays():
    assert as_si_list(["200 rpm", 52.36], "angular_velocity", "speeds") == pytest.approx([200 * RPM_REF, 52.36])
    assert as_si_list(np.array([1.0, 2.0]) * UREG.rpm, "angular_velocity", "speeds") == pytest.approx(
        [RPM_REF, 2 * RPM_REF])
    assert as_si_list(0.033, "rotational_damping", "damping") == [0.033]


@pytest.mark.parametrize("value, needle", [
    ("500 furlongs", "furlongs"),  # unknown unit
    ("1.8 kN", "angular"),  # wrong dimension
    (9 * UREG.Hz, "ambiguous"),  # the 2 pi trap of pint, refused as in files
    (float("nan"), "finite"),
])
def test_bad_units_name_the_parameter(value, needle):
    with pytest.raises(UnitError) as err:
        as_si_list(["500 rpm", value], "angular_velocity", "speeds")
    assert err.value.field == "speeds[1]"
    assert needle in str(err.value)


def test_bench_case_speed_with_unit():
    law = LinearFriction(0.5, -0.003)
    assert BenchCase("m", "c", law, "500 rpm").motor_speed == pytest.approx(500 * RPM_REF, rel=1e-12)
    assert BenchCase("m", "c", law, 500 * UREG.rpm).motor_speed == pytest.approx(500 * RPM_REF, rel=1e-12)
    assert BenchCase("m", "c", law, 52.0).motor_speed == 52.0  # rad/s
    with pytest.raises(UnitError, match="motor_speed"):
        BenchCase("m", "c", law, "500 N")


@pytest.fixture(scope="module")
def f8_cases():
    f8 = [m for m in shipped_materials() if m.name == "F8"]
    return cases_from_materials(f8, speeds=[1.0])  # 1 rad/s: replaced by speeds= below


def test_the_issue_call_one_batch_equal_to_separate_calls(f8_cases):
    levels = [0.033, 0.099, 0.363]
    sweep = run_bench(f8_cases, speeds=["500 rpm"], damping=levels, traces=False)
    n = len(f8_cases)
    assert len(sweep) == n * len(levels)
    assert sweep.metadata["batches"] == [n * len(levels)]  # every case at every level in one batch
    assert sweep.metadata["kernel_batches"] == 1  # F8's laws are one family
    for k, d in enumerate(levels):
        alone = run_bench(f8_cases, speeds=[500 * RPM_REF], damping=d, traces=False)
        got = sweep.cases[k * n:(k + 1) * n]
        assert [c.damping for c in got] == [d] * n
        assert [c.to_record() for c in got] == [c.to_record() for c in alone.cases]  # to the bit
    assert np.all(sweep.speed_rpm == pytest.approx(500.0, rel=1e-12))


def test_sweep_traces_align_with_results(f8_cases):
    sweep = run_bench(f8_cases[:1], speeds="500 rpm", damping=["0.033 N*m*s/rad", 0.363])
    assert [t.damping for t in sweep.traces] == [0.033, 0.363]
    assert [c.damping for c in sweep.cases] == [0.033, 0.363]


def test_run_bench_bad_units_name_the_parameter(f8_cases):
    with pytest.raises(UnitError) as err:
        run_bench(f8_cases, speeds=["500 N"], traces=False)
    assert err.value.field == "speeds[0]"
    with pytest.raises(UnitError) as err:
        run_bench(f8_cases, damping=[0.033, "0.1 N*m"], traces=False)
    assert err.value.field == "damping[1]"
    assert "no angle" in str(err.value)


def test_run_bench_time_and_threshold_units(f8_cases):
    case = f8_cases[:1]
    a = run_bench(case, speeds="500 rpm", damping=0.033, output_interval="1 ms", dt=1 * UREG.ms,
                  threshold="0.1 N*m*s/rad", traces=False)
    b = run_bench(case, speeds=500 * RPM_REF, damping=0.033, output_interval=1e-3, dt=1e-3, threshold=0.1,
                  traces=False)
    assert a.cases[0].to_record() == b.cases[0].to_record()
    with pytest.raises(UnitError) as err:
        run_bench(case, output_interval="1 m", traces=False)
    assert err.value.field == "output_interval"


def test_run_bench_clamp_load_with_unit(f8_cases):
    from judderlab.bench.preset import BenchParameters

    case = f8_cases[:1]
    a = run_bench(case, speeds="500 rpm", damping=0.033, normal_force="1.2 kN", traces=False)
    b = run_bench(case, speeds="500 rpm", damping=0.033, parameters=BenchParameters().with_(normal_force=1200.0),
                  traces=False)
    assert a.cases[0].to_record() == b.cases[0].to_record()
    # R_lin = -i F r_m^2 mu' (the linearised R, judderlab.bench.r_factor): proportional to the clamp load
    c = run_bench(case, speeds="500 rpm", damping=0.033, traces=False)
    assert a.cases[0].R_lin == pytest.approx(c.cases[0].R_lin * 1200.0 / 1800.0, rel=1e-12)
    with pytest.raises(UnitError) as err:
        run_bench(case, normal_force="1.2 kN*m", traces=False)
    assert err.value.field == "normal_force"


def test_bench_parameters_take_unit_strings_and_pint_quantities():
    from judderlab.bench.preset import BenchParameters

    ureg = pint.UnitRegistry()
    given = BenchParameters(motor_speed="800 rpm", normal_force="1.8 kN", inertia="350 kg*cm^2",
                            stiffness=100 * ureg("N*m/rad"), mean_radius="84.5 mm",
                            machine_damping="0.066 N*m*s/rad")
    si = BenchParameters(motor_speed=800 * 2 * math.pi / 60, normal_force=1800.0, inertia=0.035,
                         stiffness=100.0, mean_radius=0.0845, machine_damping=0.066)
    for name in ("motor_speed", "normal_force", "inertia", "stiffness", "mean_radius", "machine_damping"):
        assert getattr(given, name) == pytest.approx(getattr(si, name), rel=1e-15), name
    assert BenchParameters(motor_speed=500.0).motor_speed == 500.0  # a plain number is rad/s
    with pytest.raises(UnitError, match="bench.motor_speed"):
        BenchParameters(motor_speed="800 N")


def test_launch_scenario_classes_take_unit_strings():
    from judderlab.vehicle.scenario import ConstantTorque, IdleController, LaunchScenario, ParkingBrake, PedalRelease

    rpm = 2 * math.pi / 60
    e = ConstantTorque(torque="0.09 kN*m", initial_speed="2000 rpm")
    assert e.torque == pytest.approx(90.0, rel=1e-15) and e.initial_speed == pytest.approx(2000 * rpm, rel=1e-15)
    g = IdleController(idle_speed="800 rpm", gain="1.5 N*m*s/rad")
    assert g.idle_speed == pytest.approx(800 * rpm, rel=1e-15) and g.initial_speed == g.idle_speed
    p = PedalRelease(part_c_start="3000 ms", part_a_duration="50 ms")
    assert p.part_c_start == pytest.approx(3.0) and p.part_a_duration == pytest.approx(0.05)
    assert ParkingBrake(release="0.4 s").release == pytest.approx(0.4)
    sc = LaunchScenario(t_end="3.5 s", output_interval="1 ms")
    assert (sc.t_end, sc.output_interval) == (3.5, pytest.approx(1e-3))
    assert LaunchScenario(t_end=3.5) == sc  # the same scenario as in SI
    with pytest.raises(UnitError, match="LaunchScenario.t_end"):
        LaunchScenario(t_end="3.5 rpm")
