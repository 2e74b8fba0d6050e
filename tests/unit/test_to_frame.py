"""``to_frame()`` and array columns of every result object (bench, launch, launch-mc, rate,
programme, identify): one row per case, the records' values unchanged, units in
``df.attrs["units"]`` (read from the column names' suffixes), ``result.<field>`` the same
numbers as a numpy array. The comparisons are exact: a frame is the records, not a
recomputation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.bench.run import cases_from_materials, run_bench
from judderlab.frame import unit_of, units_of
from judderlab.friction.laws import LinearFriction
from judderlab.friction.materials import shipped_material_paths, shipped_materials

F8 = next(p for p in shipped_material_paths() if p.stem == "gregori2010_F8")


def _same(a, b):
    return (a is None and (b is None or (isinstance(b, float) and math.isnan(b)))) or a == b


@pytest.mark.parametrize("name, unit", [("R_Nms", "N*m*s/rad"), ("speed_rpm", "rpm"), ("f_coupled_Hz", "Hz"),
                                        ("v_op_m_s", "m/s"), ("dmu_dv_s_m", "s/m"), ("accel_p2p_ms2", "m/s^2"),
                                        ("housing_temp_c", "degC"), ("plate_median_degC", "degC"),
                                        ("peak_specific_power_W_cm2", "W/cm^2"), ("energy_J", "J"),
                                        ("verdict", ""), ("level", ""), ("material", "")])
def test_unit_of_names(name, unit):
    assert unit_of(name) == unit


@pytest.fixture(scope="module")
def bench():
    f8 = [m for m in shipped_materials() if m.name == "F8"]
    return run_bench(cases_from_materials(f8), traces=False)


def test_bench_frame_and_arrays(bench):
    df = bench.to_frame()
    records = bench.to_records()
    assert len(df) == len(bench) == len(records)
    assert df.attrs["units"]["R_Nms"] == "N*m*s/rad" and df.attrs["units"]["speed_rpm"] == "rpm"
    for rec, (_, row) in zip(records, df.iterrows()):
        assert all(_same(rec[k], row[k]) for k in rec)
    assert isinstance(bench.R, np.ndarray) and bench.R.dtype == float
    np.testing.assert_array_equal(bench.R, np.array([c.R for c in bench.cases]))
    assert list(bench.verdict) == [c.verdict for c in bench.cases]
    assert bench.converged.dtype == bool
    # vectorised use: the verdict from R by the 0.10 N*m*s/rad threshold (thesis §5.2)
    finite = np.isfinite(bench.R)
    assert np.all((bench.R[finite] >= 0.10) == (bench.verdict[finite] == "judder-prone"))
    with pytest.raises(AttributeError, match="no column"):
        bench.column("nonsense")
    with pytest.raises(AttributeError):
        bench.nonsense  # noqa: B018


def test_launch_frames():
    from judderlab.frame import launches_frame
    from judderlab.vehicle import load_vehicle
    from judderlab.vehicle.launch import simulate_launches

    vehicle = load_vehicle("c180")
    results = simulate_launches(vehicle, [LinearFriction(0.43, -0.0015), LinearFriction(0.43, 0.013)], dt="1 ms")
    df = launches_frame(results)
    assert len(df) == 2
    assert df.attrs["units"]["accel_p2p_ms2"] == "m/s^2"
    assert list(df["verdict"]) == [r.rating.verdict for r in results]
    assert list(df["accel_p2p_ms2"]) == [r.accel_p2p_ms2 for r in results]
    series = results[0].to_frame()
    assert len(series) == len(results[0].t)
    np.testing.assert_array_equal(series["engine_speed"].to_numpy(), results[0]["engine_speed"])
    assert series.attrs["units"]["t_s"] == "s"
    assert series.attrs["units"]["engine_speed"] == results[0].units["engine_speed"]


def test_launch_dt_units_equal_seconds():
    from judderlab.vehicle import load_vehicle
    from judderlab.vehicle.launch import simulate_launch

    vehicle = load_vehicle("c180")
    law = LinearFriction(0.43, -0.0015)
    a = simulate_launch(vehicle, law, dt="0.5 ms")
    b = simulate_launch(vehicle, law, dt=5e-4)
    np.testing.assert_array_equal(a["engine_speed"], b["engine_speed"])
    from judderlab.errors import UnitError

    with pytest.raises(UnitError, match="dt"):
        simulate_launch(vehicle, law, dt="0.5 m")


def test_monte_carlo_frame():
    from judderlab.programme.montecarlo import vehicle_monte_carlo

    result = vehicle_monte_carlo(LinearFriction(0.43, -0.0015), 8, seed=1, chunk_size=8)
    df = result.to_frame()
    assert len(df) == 8
    assert df.attrs["units"]["amplitude_ms2"] == "m/s^2"
    np.testing.assert_array_equal(result.amplitude_ms2, np.asarray(result.launches["amplitude_ms2"]))
    # Table 2 (thesis): notes <= 2.5 acceptable, 3 borderline, >= 3.5 not acceptable
    for note, rated, v in zip(df["note"], df["rated"], df["verdict"]):
        expect = ("not measurable" if not rated else "acceptable" if note <= 2.5 else
                  "borderline" if note == 3 else "not acceptable")
        assert v == expect


def test_programme_frames():
    from judderlab.friction.materials import load_material
    from judderlab.programme.file import default_programme
    from judderlab.programme.runner import run_programme

    result = run_programme(load_material(F8), default_programme(), engagements=120, seed=2)
    eng = result.to_frame()
    assert len(eng) == 120
    assert eng.attrs["units"]["R_Nms"] == "N*m*s/rad" and eng.attrs["units"]["time_h"] == "h"
    np.testing.assert_array_equal(result.R, result.engagements["R_Nms"])
    np.testing.assert_array_equal(result.verdict, result.engagements["verdict"])
    stages = result.stages_frame()
    assert len(stages) == len(result.stages)
    assert stages.attrs["units"]["R_median_Nms"] == "N*m*s/rad"
    assert list(stages["engagements"]) == [s.engagements for s in result.stages]


def test_rate_frame(tmp_path):
    from judderlab.cli import main
    from judderlab.launches.campaign import JSON_KEYS, rate_recording

    # TDMS: the same campaign as CSV takes 10 s to write and rate instead of 2.4 s; the
    # CSV path is rated in tests/integration/test_launches_vehicle_synth.py
    path = tmp_path / "camp.tdms"
    assert main(["vehicle-synth", "--launches", "4", "--out", str(path), "--model", "signal"]) == 0
    rated = rate_recording(path)
    df = rated.to_frame()
    assert list(df.columns) == list(JSON_KEYS)
    assert len(df) == len(rated.launches)
    assert df.attrs["units"]["accel_p2p_ms2"] == "m/s^2" and df.attrs["units"]["housing_temp_c"] == "degC"
    assert list(rated.verdict) == [r["verdict"] for r in rated.to_records()]
    assert rated.accel_p2p_ms2.dtype == float


def test_identify_frame(tmp_path):
    from judderlab.cli import main
    from judderlab.identify.pipeline import IdentifyOptions, identify_records

    path = tmp_path / "F8.tdms"
    assert main(["dyno-synth", "--material", str(F8), "--engagements", "6", "--out", str(path), "--seed", "5"]) == 0
    result = identify_records([path], IdentifyOptions(n_resamples=50, normal_force="1.8 kN"))
    df = result.to_frame()
    assert len(df) == len(result.conditions)
    assert df.attrs["units"]["slope"] == "s/m"
    np.testing.assert_array_equal(result.slope, np.array([c.uncertainty.slope for c in result.conditions]))
    assert list(result.condition) == [c.name for c in result.conditions]


def test_identify_options_units():
    from judderlab.errors import UnitError
    from judderlab.identify.pipeline import IdentifyOptions

    o = IdentifyOptions(normal_force="1.8 kN", outer_radius="100 mm", targets=["60 degC", 150])
    assert (o.normal_force, o.outer_radius, o.targets) == (pytest.approx(1800.0, rel=1e-12),
                                                             pytest.approx(0.1, rel=1e-12), (60.0, 150.0))
    with pytest.raises(UnitError, match="normal_force"):
        IdentifyOptions(normal_force="1.8 kg")


def test_units_of_is_per_column():
    assert units_of(["R_Nms", "material"]) == {"R_Nms": "N*m*s/rad", "material": ""}


@pytest.mark.parametrize("name, unit", [
    ("R_Nms", "N*m*s/rad"), ("growth_rate_per_s", "1/s"), ("sliding_speed_m_per_s", "m/s"),
    ("operating_slope_s_per_m", "s/m"), ("damping_factor_Nms_per_s_per_m", "N*m*s/rad per s/m"),
    ("energy_density_J_mm2", "J/mm^2"), ("normal_force_N", "N"), ("peak_degC", "degC"),
    ("mu_C", ""),  # a Coulomb level, not a temperature: no unit is guessed from a bare "_C"
    ("verdict", ""),
])
def test_the_unit_a_column_name_carries(name, unit):
    from judderlab.frame import unit_of

    assert unit_of(name) == unit
