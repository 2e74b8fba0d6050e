"""Tests for judderlab.units: unit strings to SI at the edges.

Expected values are written out from the unit definitions (1 rpm = 2*pi/60 rad/s, ...);
rel=1e-12 allows only floating-point rounding in pint's conversion factors.
"""

import math
import pickle

import pytest

from judderlab.errors import ModelError, UnitError
from judderlab.units import DIMENSIONS, to_si, to_si_array

TWO_PI = 2 * math.pi


@pytest.mark.parametrize(
    ("value", "dimension", "expected"),
    [
        ("500 rpm", "angular_velocity", 500 * TWO_PI / 60),
        ("1 rev/s", "angular_velocity", TWO_PI),
        ("52.36 rad/s", "angular_velocity", 52.36),
        ("100 rpm/s", "angular_acceleration", 100 * TWO_PI / 60),
        ("90 deg", "angle", math.pi / 2),
        ("9 Hz", "frequency", 9.0),
        ("1800 N", "force", 1800.0),
        ("1.8 kN", "force", 1800.0),
        ("150 N*m", "torque", 150.0),
        ("0.035 kg*m^2", "inertia", 0.035),
        ("100 N*m/rad", "rotational_stiffness", 100.0),
        ("100 N*m/deg", "rotational_stiffness", 100 * 180 / math.pi),
        ("0.033 N*m*s/rad", "rotational_damping", 0.033),
        ("0.0845 m", "length", 0.0845),
        ("200 mm", "length", 0.2),
        ("2 s", "time", 2.0),
        ("20 ms", "time", 0.02),
        ("1.5 kg", "mass", 1.5),
        ("0.5 m/s", "linear_velocity", 0.5),
        ("0.02 s/m", "friction_gradient", 0.02),
        ("5 kJ", "energy", 5000.0),
        ("10 kW", "power", 10000.0),
        ("9.81 m/s^2", "acceleration", 9.81),
        ("2 bar", "pressure", 2e5),
        ("1.2", "dimensionless", 1.2),
        ("35 %", "dimensionless", 0.35),
        ("1e3", "force", 1000.0),
        ("  500rpm ", "angular_velocity", 500 * TWO_PI / 60),
    ],
)
def test_to_si_converts_unit_strings(value, dimension, expected):
    assert to_si(value, dimension) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("value", "expected_celsius"),
    [("60 degC", 60.0), ("333.15 K", 60.0), ("140 degF", 60.0), (60, 60.0), ("-40 degC", -40.0)],
)
def test_temperature_is_returned_in_celsius(value, expected_celsius):
    assert to_si(value, "temperature") == pytest.approx(expected_celsius, rel=1e-12)


@pytest.mark.parametrize("value", [3.0, 3, "3", "3.0"])
def test_plain_numbers_pass_through_as_si(value):
    result = to_si(value, "force")
    assert result == 3.0
    assert type(result) is float


def test_wrong_dimension_names_file_field_value_and_expectation():
    with pytest.raises(UnitError) as info:
        to_si("500 rpm", "force", field="components.clutch1.normal_force", file="model.toml")
    message = str(info.value)
    assert message.startswith("model.toml: components.clutch1.normal_force: expected a force")
    assert "'500 rpm'" in message
    assert "1800 N" in message  # an example of a correct unit
    assert info.value.field == "components.clutch1.normal_force"
    assert info.value.file == "model.toml"


def test_wrong_dimension_for_angular_velocity():
    with pytest.raises(UnitError, match=r"speed: expected an angular velocity \[rad/s\]"):
        to_si("500 N", "angular_velocity", field="speed")


def test_unit_error_is_a_model_error():
    assert issubclass(UnitError, ModelError)


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf"), "nan", "inf", "nan N"])
def test_non_finite_values_are_rejected(value):
    with pytest.raises(UnitError, match="force"):
        to_si(value, "force", field="f")


@pytest.mark.parametrize("value", ["500 rmp", "N", "", "5 m/", "1 (", "fast"])
def test_unparsable_strings_are_rejected(value):
    with pytest.raises(UnitError, match="cannot read"):
        to_si(value, "force")


@pytest.mark.parametrize("value", [None, True, [1.0], {"value": 1}])
def test_non_numbers_are_rejected(value):
    with pytest.raises(UnitError):
        to_si(value, "force")


@pytest.mark.parametrize(
    ("value", "dimension"),
    [("9 Hz", "angular_velocity"), ("9 Hz/s", "angular_acceleration"),
     ("500 rpm", "frequency"), ("1 rev/s", "frequency"), ("56 rad/s", "frequency")],
)
def test_cycle_radian_mixups_are_refused(value, dimension):
    # pint reads "9 Hz" as 9 rad/s and "1 rev/s" as 6.28 Hz; both are 2*pi errors.
    with pytest.raises(UnitError, match=DIMENSIONS[dimension].label):
        to_si(value, dimension)


def test_unknown_dimension_is_a_programming_error():
    with pytest.raises(ValueError, match="unknown dimension"):
        to_si(1.0, "speed")


def test_to_si_array_converts_each_element():
    values = to_si_array(["500 rpm", 10, "1 rev/s"], "angular_velocity")
    assert values.dtype == "float64"
    assert values.tolist() == pytest.approx([500 * TWO_PI / 60, 10.0, TWO_PI], rel=1e-12)


def test_to_si_array_names_the_bad_element():
    with pytest.raises(UnitError, match=r"model.toml: speeds\[1\]: expected an angular"):
        to_si_array(["500 rpm", "2 N"], "angular_velocity", field="speeds", file="model.toml")


def test_to_si_array_rejects_a_bare_string():
    with pytest.raises(UnitError, match="list"):
        to_si_array("500 rpm", "angular_velocity")


def test_unit_error_survives_pickling():
    error = UnitError("expected a force", file="model.toml", field="a.b")
    clone = pickle.loads(pickle.dumps(error))
    assert (type(clone), str(clone), clone.file, clone.field) == (
        UnitError, "model.toml: a.b: expected a force", "model.toml", "a.b")


@pytest.mark.parametrize("text", ["1500 1/min", "1500 min^-1", "25 1/s", "25 s^-1"])
def test_an_angular_velocity_without_an_angle_is_refused_as_ambiguous(text):
    """pint takes radians as dimensionless, so "1500 1/min" would be 1500 rad/min (25 rad/s)
    where a test rig's 1/min counts revolutions (157 rad/s): a 2 pi trap, refused; the
    record readers take a channel's 1/min as rpm by name (io.channels.UNIT_ALIASES)."""
    from judderlab.units import to_si

    with pytest.raises(UnitError, match="no angle in its unit") as info:
        to_si(text, "angular_velocity", field="--speed")
    assert info.value.field == "--speed"
    with pytest.raises(UnitError, match="no angle in its unit"):
        to_si("5 1/s^2", "angular_acceleration")
    assert to_si("1500 rpm", "angular_velocity") == pytest.approx(1500 * 2 * math.pi / 60, rel=1e-15)
    assert to_si("2 rev/s", "angular_velocity") == pytest.approx(4 * math.pi, rel=1e-15)
