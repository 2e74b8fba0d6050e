"""The library names its parameters; the command line names its flags (judderlab.cli._common.flags)."""

import pytest

from judderlab.cli import main
from judderlab.cli._common import flags
from judderlab.errors import ModelError, OutputError


@pytest.mark.parametrize("field, expected", [
    ("law", "--law"),
    ("parameter tyre_damping", "--parameter tyre_damping"),  # the flag and the entry it names
])
def test_a_parameter_field_becomes_the_flag(field, expected):
    with pytest.raises(ModelError) as err, flags(law="--law", parameter="--parameter"):
        raise ModelError("bad", file="f.toml", field=field)
    assert (err.value.field, err.value.file, err.value.message) == (expected, "f.toml", "bad")


def test_output_errors_are_mapped_and_other_fields_pass_unchanged():
    with pytest.raises(OutputError) as err, flags(out="--out"):
        raise OutputError("exists", file="dir", field="out")
    assert err.value.field == "--out"
    with pytest.raises(ModelError) as err, flags(out="--out"):
        raise ModelError("bad", field="outer_radius")  # a prefix of the field is not the parameter
    assert err.value.field == "outer_radius"


def test_the_library_names_the_parameter_and_the_command_the_flag(capsys):
    from judderlab.friction.laws import PolynomialFriction
    from judderlab.vehicle.stability import map_preset

    with pytest.raises(ModelError) as err:
        map_preset("bench", PolynomialFriction((0.45, -0.02, 0.002)))
    assert err.value.field == "law" and err.value.message.startswith("maps vary the friction gradient")
    assert main(["map", "--preset", "bench", "--law", "polynomial(coefficients=[0.45, -0.02, 0.002])",
                 "--x", "damping=0.01:0.4:3", "--y", "force=500:3000:3"]) == 2
    assert "error: --law: maps vary the friction gradient" in capsys.readouterr().err
