"""A channel named by an alias followed by its unit (``disc_speed_rpm``, ``torque_Nm``) is
found as the alias is, and read in that unit: ``motor_speed_rpm`` was an alias of its own
while ``disc_speed_rpm`` was refused as a missing channel.

Expected values from the unit definitions (1 rpm = 2*pi/60 rad/s, 1 kN = 1000 N,
T[degC] = T[K] - 273.15); rel=1e-12 allows only floating-point rounding.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.errors import InputFileError
from judderlab.io import ALL_CHANNELS, CHANNELS, DEFAULT_ALIASES, REQUIRED, read_csv
from judderlab.io.channels import NAME_UNITS, resolve_channels

RPM = 2 * math.pi / 60


def test_disc_speed_rpm_is_read_as_motor_speed_rpm_is(tmp_path):
    f = tmp_path / "r.csv"
    f.write_text("time,motor_speed_rpm,disc_speed_rpm,torque\n0.0,1500,0,1\n0.1,1500,600,1\n")
    record, meta = read_csv(f)
    assert meta["channels"]["disc_speed"] == "disc_speed_rpm"
    assert meta["units"]["disc_speed"] == meta["units"]["motor_speed"] == "rpm"
    np.testing.assert_allclose(record.disc_speed, [0.0, 600 * RPM], rtol=1e-12)
    np.testing.assert_allclose(record.motor_speed, [1500 * RPM] * 2, rtol=1e-12)


@pytest.mark.parametrize("canonical", [c for c in ALL_CHANNELS if ALL_CHANNELS[c].dimension is not None])
def test_every_alias_of_every_channel_takes_every_unit_word_of_its_dimension(canonical):
    dimension = ALL_CHANNELS[canonical].dimension
    words = [w for w, (_, d) in NAME_UNITS.items() if d == dimension]
    for alias in DEFAULT_ALIASES[canonical]:
        for word in words:
            for name in (f"{alias}_{word}", f"{alias.upper()} {word}", f"{alias}-{word.upper()}"):
                found = resolve_channels(["other", name], None, [canonical], [canonical], file="f")
                assert found == {canonical: name}


def test_the_unit_word_must_be_of_the_channels_dimension():
    # torque_rpm is not a torque; a unit-less speed_nm is not a speed
    with pytest.raises(InputFileError, match="required channel not found"):
        resolve_channels(["time", "motor_speed", "disc_speed", "torque_rpm"], None, list(CHANNELS), REQUIRED,
                         file="f")
    found = resolve_channels(["time", "motor_speed", "disc_speed_nm", "disc_speed_rpm", "torque"], None,
                             list(CHANNELS), REQUIRED, file="f")
    assert found["disc_speed"] == "disc_speed_rpm"


def test_the_alias_itself_wins_and_two_unit_spellings_are_an_error():
    native = ["time", "motor_speed", "disc_speed", "disc_speed_rpm", "torque"]
    assert resolve_channels(native, None, list(CHANNELS), REQUIRED, file="f")["disc_speed"] == "disc_speed"
    with pytest.raises(InputFileError, match=r"several channels match 'disc_speed': 'disc_speed_rpm', "
                                             r"'disk_speed_rpm'") as info:
        resolve_channels(["time", "motor_speed", "disc_speed_rpm", "disk_speed_rpm", "torque"], None,
                         list(CHANNELS), REQUIRED, file="f.csv")
    assert info.value.channel == "disc_speed" and info.value.file == "f.csv"


def test_other_units_in_the_name_are_converted(tmp_path):
    f = tmp_path / "r.csv"
    f.write_text("time_ms,n_motor_rpm,disc_speed_rads,torque_Nm,clamp_force_kN,temperature_kelvin\n"
                 "0,1500,0,135,1.8,373.15\n100,1500,20,140,1.9,374.15\n")
    record, meta = read_csv(f)
    assert meta["units"] == {"time": "ms", "motor_speed": "rpm", "disc_speed": "rad/s", "torque": "N*m",
                             "normal_force": "kN", "temperature": "K"}
    np.testing.assert_allclose(record.time, [0.0, 0.1], rtol=1e-12)
    np.testing.assert_allclose(record.disc_speed, [0.0, 20.0], rtol=1e-12)
    np.testing.assert_allclose(record.normal_force, [1800.0, 1900.0], rtol=1e-12)
    np.testing.assert_allclose(record.temperature, [100.0, 101.0], rtol=1e-12)


def test_a_missing_channel_says_a_unit_may_follow_the_alias():
    with pytest.raises(InputFileError) as info:
        resolve_channels(["time", "motor_speed", "torque", "disc_rpm"], None, list(CHANNELS), REQUIRED, file="f")
    assert "each also followed by its unit, e.g. 'disc_speed_rpm'" in str(info.value)
