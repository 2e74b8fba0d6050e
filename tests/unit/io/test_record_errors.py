"""Wrongly shaped channels given to :class:`Record` raise :class:`RecordDataError` - an
InputFileError (the CLI's exit status 2, ``file: channel: message``) and a ValueError (what
Record raised before) - naming the channel and the shape or length expected and got; a
reader's record names the file and the native channel too. Record raised a plain
ValueError, which the CLI reports as an internal error (exit status 3)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from judderlab.errors import InputFileError, RecordDataError
from judderlab.io import Record
from judderlab.io.record import build


@pytest.mark.parametrize("columns, channel, message", [
    ({"time": None}, "time", "a Record needs a time channel"),
    ({"time": [[0.0, 1.0]]}, "time", "expected a 1-D array (one value per sample), got shape (1, 2)"),
    ({"time": [0.0, 1.0], "torque": np.ones((2, 3))}, "torque",
     "expected a 1-D array (one value per sample), got shape (2, 3)"),
    ({"time": [0.0, 1.0], "torque": 5.0}, "torque", "expected a 1-D array (one value per sample), got shape ()"),
    ({"time": [0.0, 1.0], "disc_speed": [1.0, 2.0, 3.0]}, "disc_speed",
     "has 3 samples, time has 2; expected one value per time sample"),
    ({"time": [0.0, 1.0], "torque": ["a", "b"]}, "torque",
     "expected a 1-D array of numbers; the list given: could not convert string to float: 'a'"),
    ({"time": [0.0, 1.0], "torque": [[1.0], 2.0]}, "torque", "expected a 1-D array of numbers; the list given: "),
    ({"time": [0.0, 1.0], "condition": [["a"], ["b"]]}, "condition", "expected a 1-D array (one value per sample)"),
    ({"time": [0.0, 1.0], "condition": [b"60C", b"\xb0C"]}, "condition", "a label is not UTF-8 text: b'\\xb0C'"),
])
def test_a_wrongly_shaped_channel_is_an_input_error_naming_it(columns, channel, message):
    with pytest.raises(RecordDataError) as info:
        Record(**columns)
    error = info.value
    assert isinstance(error, InputFileError) and isinstance(error, ValueError)
    assert error.channel == channel and error.file is None
    assert str(error).startswith(f"{channel}: {message}")
    again = pickle.loads(pickle.dumps(error))  # through a process pool: the same error
    assert type(again) is RecordDataError and str(again) == str(error)


def test_a_reader_s_record_names_the_file_and_the_native_channel():
    columns = {"time": np.arange(3.0), "motor_speed": np.ones(3), "torque": np.ones((3, 2))}
    with pytest.raises(RecordDataError) as info:
        build(columns, file="run3.mf4", fmt="mdf4", channels={"time": "t", "motor_speed": "n_motor",
                                                              "torque": "M_Welle"}, units={})
    assert (info.value.file, info.value.channel) == ("run3.mf4", "M_Welle")
    assert str(info.value) == ("run3.mf4: M_Welle: expected a 1-D array (one value per sample), got shape (3, 2) "
                               "(read as torque)")
