"""Reading launch recordings: vehicle channels in every format, aliases, maps, units."""

import math

import numpy as np
import pytest

from judderlab.errors import InputFileError
from judderlab.io import write
from judderlab.launches.channels import load_channel_map, read_launch_record
from judderlab.launches.synth import LaunchSpec, synthetic_launch_record

RPM = 2 * math.pi / 60


@pytest.fixture(scope="module")
def short_record():
    return synthetic_launch_record([LaunchSpec(t_start_s=2.0, p2p_ms2=1.0)], seed=0, pedal=True)[0]


@pytest.mark.parametrize("suffix", [".csv", ".tdms", ".mf4"])
def test_round_trip_every_format(tmp_path, short_record, suffix):
    path = write(tmp_path / f"launch{suffix}", short_record)
    record, meta = read_launch_record(path)
    for name in short_record.channels:
        np.testing.assert_array_equal(getattr(record, name), getattr(short_record, name))  # exact: float64 / repr
    assert meta["channels"]["pedal"] == "pedal"


def test_pedal_is_optional(tmp_path, short_record):
    from judderlab.io import Record

    bare = Record(**{c: getattr(short_record, c) for c in short_record.channels if c != "pedal"})
    record, meta = read_launch_record(write(tmp_path / "bare.tdms", bare))
    assert record.pedal is None and "pedal" not in meta["channels"]


def test_native_names_units_and_channel_map(tmp_path):
    path = tmp_path / "logger.csv"
    path.write_text("Zeit,n_Mot,Getriebedrehzahl,ax_Sitz,T_Glocke\n"
                    "s,U/min,1/min,g,degC\n"
                    "0.000,800,0,0.158,80.5\n"
                    "0.001,800,0,0.159,80.5\n", encoding="utf-8")
    map_file = tmp_path / "map.toml"
    map_file.write_text('[channels]\n"n_Mot" = "engine_speed"\n"ax_Sitz" = "longitudinal_acceleration"\n'
                        '"T_Glocke" = "housing_temperature"\n[launch]\ngear_ratio = 1.0\n', encoding="utf-8")
    channels, units, launch = load_channel_map(map_file)
    record, meta = read_launch_record(path, channels, units)
    assert record.engine_speed[0] == pytest.approx(800 * RPM)
    assert meta["channels"]["gearbox_speed"] == "Getriebedrehzahl"  # default alias
    assert record.longitudinal_acceleration[0] == pytest.approx(0.158 * 9.80665)  # g is standard gravity
    assert launch == {"gear_ratio": 1.0}


def test_flat_channel_map(tmp_path):
    map_file = tmp_path / "flat.toml"
    map_file.write_text('"a" = "engine_speed"\n"b" = "gearbox_speed"\n', encoding="utf-8")
    assert load_channel_map(map_file) == ({"a": "engine_speed", "b": "gearbox_speed"}, {}, {})


@pytest.mark.parametrize("text, match", [
    ("[channels\n", "not a valid TOML"),
    ("[channels]\na = 3\n", "expected a string"),
    ("[launch]\ngear = 3\n", "unknown setting"),
    ("[launch]\ngear_ratio = 'x'\n", "expected a number"),
    ("[chanels]\na = 'b'\n", "unknown table"),
])
def test_bad_channel_map(tmp_path, text, match):
    map_file = tmp_path / "bad.toml"
    map_file.write_text(text, encoding="utf-8")
    with pytest.raises(InputFileError, match=match):
        load_channel_map(map_file)


def test_missing_required_channel_names_it(tmp_path):
    path = tmp_path / "no_accel.csv"
    path.write_text("time,engine_speed,gearbox_speed,housing_temperature\n0,80,0,60\n0.001,80,0,60\n",
                    encoding="utf-8")
    with pytest.raises(InputFileError, match="longitudinal_acceleration: required channel not found"):
        read_launch_record(path)


def test_dyno_default_selection_unchanged(tmp_path, short_record):
    """A reader's default selection is still the dynamometer's: a launch file lacks torque."""
    from judderlab.io import read

    path = write(tmp_path / "launch.tdms", short_record)
    with pytest.raises(InputFileError, match="required channel not found"):
        read(path)
