"""A channel named by an alias followed by a unit of two or more words (``disc_speed_rad_s``,
``disc speed (rad/s)``, ``torque_N_m``, ``n_motor_1_min``) is found and read in that unit: the
unit suffix used to be read as its last word only, so ``disc_speed_rad_s`` (last word ``s``)
was ignored as an unknown column and reported as a missing channel. A name that is an alias
followed by something that is not a unit of its channel's dimension is named in the error
(required channel) or in a warning (optional channel), never read in a guessed unit.

Expected values from the unit definitions (1 rpm = 1 U/min = 1 1/min = 2*pi/60 rad/s,
1 kN*m = 1000 N*m, 1 daN = 10 N, 1 ms = 1e-3 s, T[degC] = T[K] - 273.15,
1 g_0 = 9.80665 m/s^2 by definition); rel=1e-12 allows only floating-point rounding.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from judderlab.errors import InputFileError, JudderlabWarning
from judderlab.io import CHANNELS, REQUIRED, read_csv
from judderlab.io.channels import resolve_channels, unit_from_name

RPM = 2 * math.pi / 60


def _csv(tmp_path, header: list[str], rows: list[list[float]]):
    f = tmp_path / "r.csv"
    f.write_text(",".join(header) + "\n" + "".join(",".join(map(repr, r)) + "\n" for r in rows),
                 encoding="utf-8")
    return f


# (column name, canonical channel, unit recorded in the metadata, SI value of 1 of it)
COMPOUND = [
    ("disc_speed_rad_s", "disc_speed", "rad/s", 1.0),
    ("disc speed (rad/s)", "disc_speed", "rad/s", 1.0),
    ("Disc-Speed rad/s", "disc_speed", "rad/s", 1.0),
    ("disc_speed_1_min", "disc_speed", "rpm", RPM),
    ("disc_speed_1/min", "disc_speed", "rpm", RPM),
    ("disc_speed_U/min", "disc_speed", "rpm", RPM),
    ("disc_speed (U/min)", "disc_speed", "U/min", RPM),
    ("torque_N_m", "torque", "N*m", 1.0),
    ("torque N m", "torque", "N*m", 1.0),
    ("torque_N.m", "torque", "N*m", 1.0),
    ("torque_kN_m", "torque", "kN*m", 1000.0),
    ("torque (Nm)", "torque", "Nm", 1.0),
    ("time (ms)", "time", "ms", 1e-3),
    ("t_s", "time", "s", 1.0),
    ("clamp_force_N", "normal_force", "N", 1.0),
    ("clamp_force_daN", "normal_force", "daN", 10.0),
    ("clamp force (kN)", "normal_force", "kN", 1000.0),
    ("temperature_deg_C", "temperature", "degC", 1.0),
    ("temperature (°C)", "temperature", "°C", 1.0),
]


@pytest.mark.parametrize("name, canonical, unit, factor", COMPOUND, ids=[c[0] for c in COMPOUND])
def test_an_alias_followed_by_a_compound_unit_is_read_in_it(tmp_path, name, canonical, unit, factor):
    columns = {"time": "time", "motor_speed": "motor_speed", "disc_speed": "disc_speed", "torque": "torque"}
    columns[canonical] = name
    header = list(columns.values()) + ([name] if canonical not in columns else [])
    values = [[0.0, 100.0, 0.0, 2.0], [3.0, 100.0, 50.0, 4.0]]
    if canonical not in ("time", "motor_speed", "disc_speed", "torque"):
        values = [r + [v] for r, v in zip(values, (10.0, 20.0))]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", JudderlabWarning)  # the other columns carry no unit (read as SI)
        record, meta = read_csv(_csv(tmp_path, header, values))
    assert meta["channels"][canonical] == name
    assert meta["units"][canonical] == unit
    k = header.index(name)
    expected = [r[k] * factor for r in values]
    np.testing.assert_allclose(getattr(record, canonical), expected, rtol=1e-12)


def test_a_temperature_in_kelvin_and_an_acceleration_in_g_by_name(tmp_path):
    f = _csv(tmp_path, ["time", "n_motor_rpm", "disc_speed_rad_s", "torque_N_m", "temperature_K"],
             [[0.0, 1500.0, 0.0, 135.0, 373.15], [0.1, 1500.0, 20.0, 140.0, 374.15]])
    record, meta = read_csv(f)
    np.testing.assert_allclose(record.temperature, [100.0, 101.0], rtol=1e-12)
    np.testing.assert_allclose(record.motor_speed, [1500 * RPM] * 2, rtol=1e-12)
    assert unit_from_name("accel_m_s2", "longitudinal_acceleration") == "m/s^2"
    assert unit_from_name("a_x [m/s²]", "longitudinal_acceleration") == "m/s²"
    assert unit_from_name("accel_g", "longitudinal_acceleration") == "g_0"
    assert resolve_channels(["time", "accel_m_s^2"], None, ["time", "longitudinal_acceleration"],
                            ["time", "longitudinal_acceleration"], file="v.csv") == {
        "time": "time", "longitudinal_acceleration": "accel_m_s^2"}


def test_the_seconds_of_rad_s_are_never_read_as_a_time():
    # the name's last word alone would be 's', a time: the whole unit is taken first
    assert unit_from_name("disc_speed_rad_s", "disc_speed") == "rad/s"
    assert unit_from_name("Drehzahl_Scheibe_rad_s", "disc_speed") == "rad/s"  # a mapped name, no alias
    found = resolve_channels(["time_s", "motor_speed", "disc_speed_rad_s", "torque"], None, list(CHANNELS),
                             REQUIRED, file="f")
    assert found["disc_speed"] == "disc_speed_rad_s" and found["time"] == "time_s"


def test_a_speed_in_m_s_is_refused_naming_the_column(tmp_path):
    f = _csv(tmp_path, ["time", "motor_speed", "disc_speed_m_s", "torque"], [[0.0, 1.0, 0.0, 1.0]])
    with pytest.raises(InputFileError, match="required channel not found") as info:
        read_csv(f)
    assert info.value.channel == "disc_speed" and info.value.file == str(f)
    assert ("'disc_speed_m_s' starts with the alias 'disc_speed', but its unit 'm s' is a velocity, "
            "not an angular velocity") in str(info.value)
    with pytest.raises(InputFileError, match="states the unit 'm s', which is not angular_velocity") as info:
        unit_from_name("Drehzahl_m_s", "disc_speed", file="f.csv")  # as a channel map gives it
    assert info.value.channel == "Drehzahl_m_s"


@pytest.mark.parametrize("name, part", [
    ("disc_speed_1_s_x", "'1 s x' after it is not a unit of angular velocity judderlab reads from a name"),
    # 1/s has no angle: revolutions or radians per second? (a rig's 1/min counts revolutions)
    ("disc_speed_1_s", "'1 s' after it is not a unit of angular velocity judderlab reads from a name"),
    ("disc speed (1/s)", "'1/s' is not a unit of angular velocity"),
    ("disc speed (rad)", "'rad' is not a unit of angular velocity"),
    ("disc_speed [furlong/fortnight]", "'furlong/fortnight' is not a unit of angular velocity"),
    ("disc_speed_N_m", "its unit 'N m' is a torque, not an angular velocity"),
])
def test_a_required_channel_with_a_unit_part_not_understood_is_named_in_the_error(name, part):
    with pytest.raises(InputFileError) as info:
        resolve_channels(["time", "motor_speed", name, "torque"], None, list(CHANNELS), REQUIRED,
                         file="run.tdms")
    text = str(info.value)
    assert text.startswith("run.tdms: disc_speed: required channel not found")
    assert f"{name!r} starts with the alias 'disc_speed', but {part}" in text


def test_an_optional_channel_with_a_unit_part_not_understood_is_warned_about_and_not_read(tmp_path):
    f = _csv(tmp_path, ["time", "motor_speed_rpm", "disc_speed_rpm", "torque_Nm", "clamp_force_lbf_x",
                        "temperature (oil)"], [[0.0, 1.0, 0.0, 1.0, 5.0, 60.0], [0.1, 1.0, 0.0, 1.0, 5.0, 60.0]])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        record, meta = read_csv(f)
    assert record.normal_force is None and record.temperature is None  # not read in a guessed unit
    messages = [str(w.message) for w in caught if issubclass(w.category, JudderlabWarning)]
    assert (f"{f}: clamp_force_lbf_x: not read as normal_force: it starts with the alias 'clamp_force', "
            "but 'lbf x' after it is not a unit of force") in "\n".join(messages)
    assert (f"{f}: temperature (oil): not read as temperature: it starts with the alias 'temperature', "
            "but 'oil' is not a unit of temperature; if it is the temperature, map it with "
            "channel_map={'temperature (oil)': 'temperature'} and give its unit") in messages


def test_other_channels_and_found_ones_give_no_warning(tmp_path):
    # housing_temperature is a channel of its own; temperature_setpoint is not looked at once
    # temperature is found; n_mot_rpm is the engine speed (an alias of it followed by rpm)
    native = ["time", "motor_speed", "disc_speed", "torque", "temperature", "temperature_setpoint",
              "housing_temperature", "n_mot_rpm"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        found = resolve_channels(native, None, list(CHANNELS), REQUIRED, file="f")
    assert "normal_force" not in found and found["temperature"] == "temperature"


def test_a_bank_of_channels_not_read_is_one_warning():
    """temperature_1 .. temperature_8 (a rig's thermocouples, none of them the temperature
    channel): one warning naming how many and the first few, not eight; two are still
    warned about one by one."""
    bank = ["time", "motor_speed", "disc_speed", "torque"] + [f"temperature_{i}" for i in range(1, 9)]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        found = resolve_channels(bank, None, list(CHANNELS), REQUIRED, file="rig.csv")
    assert "temperature" not in found
    messages = [str(w.message) for w in caught if issubclass(w.category, JudderlabWarning)]
    assert len(messages) == 1
    assert messages[0].startswith("rig.csv: 8 channels not read as temperature ('temperature_1', 'temperature_2', "
                                  "'temperature_3', 'temperature_4', ...)")
    assert "channel_map={'temperature_1': 'temperature'}" in messages[0]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        resolve_channels(bank[:6], None, list(CHANNELS), REQUIRED, file="rig.csv")
    assert [str(w.message).split(":")[1].strip() for w in caught] == ["temperature_1", "temperature_2"]
