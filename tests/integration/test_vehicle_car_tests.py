"""The calibrated c180 against the thesis's car (ch. 8) and the issue's targets.

Independent references: the measured launches of ch. 8 (F6 and F9 after cooling about 2.5
and 2 m/s^2, F8 at 225 degC face without judder), the thesis's range of vehicle-driveline
damping (0.05-0.10 N m s/rad, §4.5; the issue's band for a calibrated value 0.03-0.15) and
the tyres' adhesion limit, a bound from statics: the contact passes at most mu_road N r_w.
"""

import numpy as np
import pytest

from judderlab.friction.laws import LinearFriction
from judderlab.vehicle import c180
from judderlab.vehicle.validation import bench_condition_rows, validation_markdown, validation_rows


@pytest.fixture(scope="module")
def rows():
    return validation_rows()


@pytest.fixture(scope="module")
def bench_rows():
    return {(r["material"], r["condition"]): r for r in bench_condition_rows()}


def test_after_cooling_launches_judder_as_in_the_car(rows):
    by = {r["label"]: r for r in rows}
    for label in ("F6 after cooling", "F9 after cooling"):
        r = by[label]
        assert r["predictable"] and r["status"] == "ok"
        assert 1.5 <= r["predicted_p2p_ms2"] <= 3.5  # the car: about 2.5 and 2 m/s^2 (+-20 % read by eye)
        assert r["agrees"]
        assert 8.0 <= r["predicted_frequency_hz"] <= 12.0  # Albers & Herbst's passenger-car band
    assert by["F8 100C housing"]["predicted_p2p_ms2"] < 1.0 and by["F8 100C housing"]["agrees"]


def test_lines_without_numbers_are_named_not_dropped(rows):
    assert len(rows) == 9
    missing = [r for r in rows if not r["predictable"]]
    assert len(missing) == 6
    for r in missing:
        assert r["reason"] and r["predicted_p2p_ms2"] is None


def test_bench_conditions_in_the_car(bench_rows):
    # the targets: F8 250C and F9 150C acceptable (< 1 m/s^2), F8 60C not acceptable
    for key in (("F8", "250C"), ("F9", "150C")):
        assert bench_rows[key]["predicted_p2p_ms2"] < 1.0 and bench_rows[key]["predicted_verdict"] == "acceptable"
    f8 = bench_rows[("F8", "60C")]
    # a constant engine torque runs away with mu' = -0.013 s/m; on an idle governor it judders
    assert f8["status"] == "diverged" and f8["idle_verdict"] == "not acceptable"
    # rising laws never judder
    for (mat, cond), r in bench_rows.items():
        if r["law"] and "gradient=0.0" in r["law"] and not r["law"].startswith("linear(mu0=0.43, gradient=-"):
            assert r["predicted_verdict"] == "acceptable", (mat, cond)


def test_the_validation_table_in_the_docs_is_what_the_model_gives(rows):
    from pathlib import Path

    from judderlab.vehicle.validation import END, START

    page = (Path(__file__).resolve().parents[2] / "docs" / "vehicle.md").read_text(encoding="utf-8")
    block = START + page.split(START, 1)[1].split(END, 1)[0] + END
    expected = validation_markdown(rows, list(bench_condition_rows()))
    assert block == expected, "regenerate with: python -m judderlab.vehicle.validation docs/vehicle.md"


def test_modes_report_realistic_disc_damping(capsys):
    import json

    from judderlab.cli import main

    assert main(["modes", "--preset", "c180", "--json"]) == 0
    modes = json.loads(capsys.readouterr().out)
    judder = [m for m in modes if m["phase"] == "slipping"][0]
    assert 0.03 <= judder["equivalent_disc_damping_Nms"] <= 0.15
    assert all(m["equivalent_disc_damping_Nms"] is None for m in modes[1:])


def test_the_tyres_bound_the_acceleration():
    """F8 at 60 degC on an idle governor: a violent judder, the wheels slip on the road, and
    the car's acceleration swings no more than the adhesion limit allows:
    |a - a_static| <= mu_road N r_w^2 / J_vehicle each way (the road brake and grade are constant
    while the car rolls)."""
    from judderlab.vehicle.launch import simulate_launch
    from judderlab.vehicle.scenario import IdleController, LaunchScenario

    v = c180()
    sc = LaunchScenario(engine=IdleController(initial_speed=LaunchScenario().engine.initial_speed), t_end=5.0)
    r = simulate_launch(v, LinearFriction(0.43, -0.013), sc)
    assert r.ok and r.rating.verdict == "not acceptable"
    a = r["acceleration"]
    moving = r.t > r.motion_start_s + 0.05
    bound = v.adhesion_torque * v.wheel_radius / v.vehicle_node_inertia
    road = v.rolling_resistance_force * v.wheel_radius**2 / v.vehicle_node_inertia
    grade = v.grade_torque * v.wheel_radius / v.vehicle_node_inertia
    assert np.max(a[moving]) <= bound - grade - road + 1e-6
    assert np.min(a[moving]) >= -bound - grade - road - 1e-6
    assert np.ptp(a[moving]) <= 2 * bound + 1e-6
    # and the tyres did slip: the bound is reached, not just respected
    assert np.max(np.abs(r["tyre_slip_speed"])) > 0.01
