"""Channel names, aliases, unit conversion and the Record container.

Expected conversion factors are written out from the unit definitions
(1 rpm = 2*pi/60 rad/s, T[degC] = (T[degF] - 32) * 5/9, T[degC] = T[K] - 273.15);
rel=1e-12 allows only floating-point rounding.
"""

import math

import numpy as np
import pytest

from judderlab.errors import InputFileError
from judderlab.io import CHANNELS, REQUIRED, Record, nonfinite_runs
from judderlab.io.channels import apply_conversion, resolve_channels, unit_conversion

RPM = 2 * math.pi / 60


def test_required_channels():
    assert REQUIRED == ("time", "motor_speed", "disc_speed", "torque")
    assert list(CHANNELS) == ["time", "motor_speed", "disc_speed", "torque", "normal_force",
                              "temperature", "condition"]


def test_aliases_match_case_and_separators():
    native = ["Zeit", "Drehzahl Motor", "Inertia-Speed", "Shaft_Torque", "Temperatur", "x"]
    found = resolve_channels(native, None, list(CHANNELS), REQUIRED, file="f.csv")
    assert found == {"time": "Zeit", "motor_speed": "Drehzahl Motor",
                     "disc_speed": "Inertia-Speed", "torque": "Shaft_Torque",
                     "temperature": "Temperatur"}


def test_channel_map_wins_over_aliases():
    native = ["time", "torque", "M_shaft", "n1", "n2"]
    found = resolve_channels(native, {"M_shaft": "torque", "n1": "motor_speed",
                                      "n2": "disc_speed"}, list(CHANNELS), REQUIRED, file="f")
    assert found["torque"] == "M_shaft"


def test_missing_channel_lists_found():
    with pytest.raises(InputFileError) as info:
        resolve_channels(["time", "torque", "n_motor"], None, list(CHANNELS), REQUIRED,
                         file="run.csv")
    message = str(info.value)
    assert info.value.file == "run.csv" and info.value.channel == "disc_speed"
    assert message.startswith("run.csv: disc_speed: required channel not found")
    assert "'time', 'torque', 'n_motor'" in message


def test_two_matches_is_an_error():
    with pytest.raises(InputFileError, match="several channels match 'torque'") as info:
        resolve_channels(["time", "torque", "Torque", "motor_speed", "disc_speed"], None,
                         list(CHANNELS), REQUIRED, file="f.csv")
    assert info.value.channel == "torque"


def test_channel_map_errors_name_the_channel():
    with pytest.raises(InputFileError, match="unknown canonical channel 'torq'") as info:
        resolve_channels(["time", "M"], {"M": "torq"}, list(CHANNELS), REQUIRED, file="f")
    assert info.value.channel == "M"
    with pytest.raises(InputFileError, match="channels found: 'time', 'M'") as info:
        resolve_channels(["time", "M"], {"Moment": "torque"}, list(CHANNELS), REQUIRED,
                         file="f")
    assert info.value.channel == "Moment"


@pytest.mark.parametrize(("unit", "canonical", "scale", "offset"), [
    ("rpm", "motor_speed", RPM, 0.0),
    ("U/min", "motor_speed", RPM, 0.0),
    ("1/min", "disc_speed", RPM, 0.0),
    ("rad/s", "motor_speed", 1.0, 0.0),
    ("Nm", "torque", 1.0, 0.0),        # pint alone would read nanometres
    ("kN*m", "torque", 1000.0, 0.0),
    ("kN", "normal_force", 1000.0, 0.0),
    ("ms", "time", 1e-3, 0.0),
    ("degC", "temperature", 1.0, 0.0),
    ("°C", "temperature", 1.0, 0.0),
    ("K", "temperature", 1.0, -273.15),
    ("degF", "temperature", 5 / 9, -32 * 5 / 9),
    (None, "torque", 1.0, 0.0),
    ("", "torque", 1.0, 0.0),
])
def test_unit_conversion(unit, canonical, scale, offset):
    got_scale, got_offset = unit_conversion(unit, canonical, file="f")
    assert got_scale == pytest.approx(scale, rel=1e-12)
    assert got_offset == pytest.approx(offset, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize(("unit", "expect"), [
    ("blorps", "unknown unit 'blorps'"), ("furlong", "expected a torque"),
    ("N", r"expected a torque \[N\*m\].*got 'N'"), ("Hz", "ambiguous"),
])
def test_bad_unit_names_file_and_channel(unit, expect):
    with pytest.raises(InputFileError, match=expect) as info:
        unit_conversion(unit, "torque" if unit != "Hz" else "motor_speed", file="run.csv",
                        native="Moment")
    assert str(info.value).startswith("run.csv: Moment: unit ")


def test_apply_conversion_identity_is_a_copy():
    values = np.array([1.0, 2.0])
    out = apply_conversion(values, 1.0, 0.0)
    assert out is not values and np.array_equal(out, values)


def test_nonfinite_runs():
    values = np.array([1, np.nan, np.nan, 2, np.inf, 3, -np.inf, np.nan])
    assert nonfinite_runs(values) == [(1, 3), (4, 5), (6, 8)]
    assert nonfinite_runs(values, offset=100) == [(101, 103), (104, 105), (106, 108)]
    assert nonfinite_runs(np.ones(4)) == []


def test_record_is_read_only_and_checks_lengths():
    record = Record(time=[0.0, 1.0], torque=[1, 2])
    assert record.torque.dtype == np.float64 and record.channels == ("time", "torque")
    with pytest.raises(ValueError):
        record.torque[0] = 5.0
    with pytest.raises(ValueError, match="torque: has 3 samples, time has 2"):
        Record(time=[0.0, 1.0], torque=[1, 2, 3])
    with pytest.raises(ValueError, match="needs a time channel"):
        Record(time=None)
    assert len(record.slice(1, 2)) == 1
