"""judderlab calibrate: the shipped c180 is the calibration on the thesis's vehicle tests,
a round trip recovers known parameters, and parameters the launches do not depend on are
reported as such.

The round trip is the independent check: a campaign is synthesised (vehicle-synth's
library function: the vehicle model, sensor noise, the recording) with a vehicle whose
half-shaft damping is tripled and clamp load 10 % lower, rated as `judderlab rate` rates
recordings, and calibrated from the nominal vehicle. Tolerances: each parameter within 10 %
of the truth and the truth inside the 95 % interval (the issue's criteria).
"""

import math

import pytest

from judderlab.launches.summary import MeasuredLaunch, measured_from_rated, thesis_vehicle_tests
from judderlab.vehicle import c180
from judderlab.vehicle.calibrate import calibrate_vehicle, parse_parameter
from judderlab.vehicle.predict import materials_by_name


@pytest.fixture(scope="module")
def materials():
    return materials_by_name()


def test_the_shipped_c180_is_the_calibration_on_the_thesis_tests(materials):
    """Start far from the shipped value: the fit lands on it (the data file's value is
    this fit rounded to 3 digits: within 1 %) with a finite interval around it."""
    start = c180().replace(tyre_damping=60.0)
    res = calibrate_vehicle(start, thesis_vehicle_tests().launches, materials, [parse_parameter("tyre_damping=20:2000")])
    p = res.parameters["tyre_damping"]
    assert p.identifiable and p.low95 < c180().tyre_damping < p.high95
    assert p.value == pytest.approx(c180().tyre_damping, rel=0.01)
    rows = {r["label"]: r for r in res.launches}
    # the three lines the shipped materials can predict; the other six are named with why
    assert sorted(k for k, r in rows.items() if r["predictable"]) == ["F6 after cooling", "F8 100C housing",
                                                                      "F9 after cooling"]
    for r in rows.values():
        assert r["predictable"] or r["reason"]
    # the car (ch. 8): F6 ~2.5, F9 ~2 m/s^2 after cooling: the band 1.5-3.5 m/s^2
    for label in ("F6 after cooling", "F9 after cooling"):
        assert 1.5 <= rows[label]["predicted_p2p_ms2"] <= 3.5
    assert rows["F8 100C housing"]["predicted_p2p_ms2"] < 1.0
    assert res.rms_log_error < 0.2


def test_round_trip_recovers_damping_and_clamp_load(materials):
    from judderlab.launches.campaign import rate_record
    from judderlab.launches.vehicle_synth import vehicle_campaign

    nominal = c180()
    truth = nominal.replace(half_shaft_damping=3 * nominal.half_shaft_damping, clamp_load=0.9 * nominal.clamp_load)
    # F6 from 60 to 150 degC facing temperature (inside its map) and two launches after cooling
    record, _ = vehicle_campaign(materials["F6"], n_launches=12, after_cooling=2, first_temp_c=27.0,
                                 last_temp_c=67.0, vehicle=truth, seed=1)
    measured = measured_from_rated(rate_record(record), materials["F6"])
    assert len(measured) == 12 and sum(m.after_cooling for m in measured) == 2
    res = calibrate_vehicle(nominal, measured, materials,
                            [parse_parameter("half_shaft_damping=0.3:30"), parse_parameter("clamp_load=3 kN:5.5 kN"),
                             parse_parameter("rolling_resistance=0.005:0.03")])
    for name in ("half_shaft_damping", "clamp_load"):
        p, true = res.parameters[name], getattr(truth, name)
        assert p.identifiable, (name, p.reason)
        assert p.value == pytest.approx(true, rel=0.10), name
        assert p.low95 <= true <= p.high95, (name, p.low95, true, p.high95)
    rr = res.parameters["rolling_resistance"]
    assert not rr.identifiable and rr.reason and rr.low95 is None
    assert res.evaluations <= 40


def test_a_parameter_without_effect_is_not_identifiable(materials):
    """On a flat road the rolling resistance (0.005-0.03) barely moves the judder of an
    after-cooling launch; the wheelbase moves nothing while the tyres grip (it only sets the
    adhesion limit through the load transfer on a grade)."""
    flat = c180().replace(grade=0.0)
    launch = MeasuredLaunch("F9 after cooling", "F9", p2p_ms2=2.0, condition="after-cooling-250C", after_cooling=True)
    res = calibrate_vehicle(flat, [launch], materials, [parse_parameter("tyre_damping=20:2000"),
                                                        parse_parameter("wheelbase=2.4:3.0")])
    wb = res.parameters["wheelbase"]
    assert not wb.identifiable and wb.value == flat.wheelbase and "do not depend" in wb.reason
    assert wb.effect_sigma < 0.1
    assert res.vehicle.wheelbase == flat.wheelbase
    assert math.isfinite(res.chi2)


def test_unpredictable_launches_only_is_an_error(materials):
    from judderlab.errors import ModelError

    launch = MeasuredLaunch("F8 after cooling", "F8", above_ms2=2.0, condition="after-cooling-250C", after_cooling=True)
    with pytest.raises(ModelError, match="none of the measured launches can be predicted"):
        calibrate_vehicle(c180(), [launch], materials, [parse_parameter("tyre_damping=20:2000")])


@pytest.mark.parametrize("text, match", [("tyre_damping", "NAME=LO:HI"), ("colour=1:2", "unknown vehicle field"),
                                         ("tyre_damping=5:1", "LO < HI"), ("clamp_load=3 m:4 m", "force")])
def test_bad_parameters(text, match):
    from judderlab.errors import JudderlabError

    with pytest.raises(JudderlabError, match=match):
        parse_parameter(text)


def test_calibrate_command_writes_a_calibrated_vehicle_file(tmp_path, capsys):
    import hashlib
    import json

    from judderlab.cli import main
    from judderlab.vehicle.preset import load_launch, load_vehicle

    summary = tmp_path / "tests.toml"
    summary.write_text('[[launch]]\nlabel = "F9 ac"\nmaterial = "F9"\ncondition = "after-cooling-250C"\n'
                       'accel_p2p = "2 m/s^2"\n\n[[launch]]\nlabel = "F8 hot"\nmaterial = "F8"\n'
                       'condition = "after-cooling-250C"\naccel_p2p = "> 2 m/s^2"\n')
    vehicle = tmp_path / "car.toml"
    from judderlab.vehicle.writer import vehicle_toml

    vehicle.write_text(vehicle_toml(c180().replace(tyre_damping=100.0, name="car"),
                                    tables={"launch": {"engine_speed": "2000 rpm"}}))
    out = tmp_path / "car_calibrated.toml"
    argv = ["calibrate", "--summary", str(summary), "--vehicle", str(vehicle), "--parameter", "tyre_damping=20:2000",
            "--out", str(out), "--json"]
    assert main(argv) == 0
    report = json.loads(capsys.readouterr().out)
    assert set(report) >= {"parameters", "launches", "rms_log_error"}
    p = report["parameters"]["tyre_damping"]
    assert set(p) >= {"value", "low95", "high95", "identifiable"} and p["identifiable"]
    assert p["low95"] < p["value"] < p["high95"]
    rows = {r["label"]: r for r in report["launches"]}
    assert set(rows["F9 ac"]) >= {"measured_p2p_ms2", "predicted_p2p_ms2", "measured_frequency_hz",
                                  "predicted_frequency_hz"}
    assert rows["F9 ac"]["predicted_p2p_ms2"] == pytest.approx(2.0, rel=0.05)  # one launch: an exact fit
    assert not rows["F8 hot"]["predictable"] and "no numbers" in rows["F8 hot"]["reason"]
    # the calibrated file reads like any vehicle file, keeps the [launch] table, and says where it came from
    calibrated, scenario = load_launch(out)
    assert calibrated.tyre_damping == pytest.approx(p["value"], rel=1e-12)
    assert load_vehicle(out).replace(tyre_damping=100.0) == load_vehicle(vehicle)
    import tomllib

    data = tomllib.loads(out.read_text())
    inputs = data["calibration"]["inputs"]
    assert inputs[0]["sha256"] == hashlib.sha256(summary.read_bytes()).hexdigest()
    assert data["calibration"]["vehicle"]["sha256"] == hashlib.sha256(vehicle.read_bytes()).hexdigest()
    assert "[calibrated]" in data["notes"]["tyre_damping"]
    # never over an existing file without --overwrite
    assert main(argv) == 2
    assert main(argv + ["--overwrite"]) == 0
