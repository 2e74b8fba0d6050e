"""Tests for judderlab.errors: the hierarchy and the located messages."""

import pytest

from judderlab.errors import (IdentificationError, InputFileError, JudderlabError, ModelError,
                              SimulationError, UnitError)


@pytest.mark.parametrize(
    ("kwargs", "expected"),
    [
        ({"file": "model.toml", "field": "components.clutch1.normal_force"},
         "model.toml: components.clutch1.normal_force: expected a force, got '500 rpm'"),
        ({"field": "components.clutch1.normal_force"},
         "components.clutch1.normal_force: expected a force, got '500 rpm'"),
        ({"file": "model.toml"}, "model.toml: expected a force, got '500 rpm'"),
        ({}, "expected a force, got '500 rpm'"),
    ],
)
def test_model_error_message_leaves_out_missing_parts(kwargs, expected):
    assert str(ModelError("expected a force, got '500 rpm'", **kwargs)) == expected


def test_input_file_error_names_file_and_channel():
    error = InputFileError("channel not found", file="run3.tdms", channel="clutch_torque")
    assert (str(error), error.file, error.channel) == (
        "run3.tdms: clutch_torque: channel not found", "run3.tdms", "clutch_torque")


@pytest.mark.parametrize(
    "cls", [ModelError, UnitError, InputFileError, IdentificationError, SimulationError])
def test_all_errors_derive_from_judderlab_error(cls):
    assert issubclass(cls, JudderlabError)
