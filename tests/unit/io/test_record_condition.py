"""A missing condition label given to ``Record`` (None, NaN, pandas' NA/NaT) is no label
(``""``), as an empty CSV cell and a DataFrame's missing cell are: not a condition named
"None" or "nan" that the identification would then fit as a condition of its own."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from judderlab.io import Record, read, write


@pytest.mark.parametrize("missing", [None, float("nan"), np.float64("nan"), pd.NA, pd.NaT],
                         ids=["None", "nan", "np.nan", "pd.NA", "pd.NaT"])
@pytest.mark.parametrize("container", [list, tuple, lambda v: np.array(v, dtype=object), pd.Series],
                         ids=["list", "tuple", "object-array", "Series"])
def test_a_missing_label_is_stored_as_no_label(missing, container):
    record = Record(time=[0.0, 1.0, 2.0], condition=container(["60C", missing, "150C"]))
    assert record.condition.tolist() == ["60C", "", "150C"]
    assert record.condition.dtype.kind == "U"


def test_labels_that_are_text_or_numbers_are_kept():
    assert Record(time=[0.0, 1.0], condition=np.array(["None", "nan"])).condition.tolist() == ["None", "nan"]
    assert Record(time=[0.0, 1.0], condition=[60, 150.5]).condition.tolist() == ["60", "150.5"]
    assert Record(time=[0.0, 1.0], condition=pd.array(["60C", None], dtype="string")).condition.tolist() == ["60C", ""]


def test_a_label_channel_that_is_not_one_label_per_sample_is_still_refused():
    with pytest.raises(ValueError, match=r"condition: expected a 1-D array"):
        Record(time=[0.0, 1.0], condition=[["a"], ["b"]])
    with pytest.raises(ValueError, match=r"has 1 samples, time has 2"):
        Record(time=[0.0, 1.0], condition=[None])


def test_a_missing_label_groups_no_engagement_and_round_trips_as_an_empty_cell(tmp_path):
    from judderlab.identify import engagement_labels, group_engagements

    record = Record(time=[0.0, 1.0, 2.0, 3.0], motor_speed=[1.0] * 4, disc_speed=[0.0] * 4, torque=[1.0] * 4,
                    condition=["60C", None, np.nan, "60C"])
    labels = engagement_labels(record.condition, [0, 1, 2, 3])
    assert labels == ["60C", None, None, "60C"]
    grouping = group_engagements(labels=labels)
    assert dict(grouping.groups) == {"60C": (0, 3)}  # no condition "None" or "nan"
    path = write(tmp_path / "r.csv", record)
    back, _ = read(path)
    assert back.condition.tolist() == ["60C", "", "", "60C"]


@pytest.mark.parametrize("container", [list, lambda v: np.array(v, dtype=object), np.array],
                         ids=["list", "object-array", "bytes-array"])
def test_bytes_labels_are_decoded_not_written_as_their_repr(container):
    labels = container([b"60C", "\N{DEGREE SIGN}C".encode(), b"150C"])
    assert Record(time=[0.0, 1.0, 2.0], condition=labels).condition.tolist() == ["60C", "\N{DEGREE SIGN}C", "150C"]


def test_bytes_and_missing_labels_mixed():
    labels = np.array([b"60C", None, "\N{DEGREE SIGN}C".encode(), np.nan, "90C"], dtype=object)
    assert Record(time=np.arange(5.0), condition=labels).condition.tolist() == ["60C", "", "\N{DEGREE SIGN}C", "", "90C"]


@pytest.mark.parametrize("nan", [np.float32("nan"), np.float16("nan"), np.longdouble("nan")],
                         ids=["float32", "float16", "longdouble"])
def test_a_nan_of_any_float_type_is_no_label(nan):
    labels = np.array(["60C", nan, "150C"], dtype=object)
    assert Record(time=[0.0, 1.0, 2.0], condition=labels).condition.tolist() == ["60C", "", "150C"]
    floats = np.array([60.0, nan, 150.5], dtype=type(nan))
    assert Record(time=[0.0, 1.0, 2.0], condition=floats).condition.tolist() == ["60.0", "", "150.5"]


def test_the_text_of_a_missing_value_given_as_text_is_a_label():
    # the string "None" is a label of that name (as a CSV cell reading None is): only the value None is missing
    labels = np.array(["None", None, "nan", np.nan, "<NA>", pd.NA, "NaT", pd.NaT], dtype=object)
    assert Record(time=np.arange(8.0), condition=labels).condition.tolist() == ["None", "", "nan", "", "<NA>", "",
                                                                               "NaT", ""]


def test_missing_labels_are_found_without_pandas_loaded(monkeypatch):
    import sys

    monkeypatch.delitem(sys.modules, "pandas")
    labels = np.array(["None", None, "nan", np.float32("nan"), float("nan"), "60C"], dtype=object)
    assert Record(time=np.arange(6.0), condition=labels).condition.tolist() == ["None", "", "nan", "", "", "60C"]


def test_only_the_labels_reading_like_a_missing_value_are_looked_at_one_by_one(monkeypatch):
    # the conversion is vectorised: 10,000 labels with three missing ones check three values, not 10,000
    from judderlab.io import record as record_module

    looked_at = []
    missing = record_module._missing_labels
    monkeypatch.setattr(record_module, "_missing_labels", lambda v: looked_at.append(len(v)) or missing(v))
    labels = np.array(["60C", "150C"] * 5000, dtype=object)
    labels[[7, 70, 700]] = [None, np.nan, pd.NA]
    condition = Record(time=np.arange(10000.0), condition=labels).condition
    assert sum(looked_at) == 3
    assert np.flatnonzero(condition == "").tolist() == [7, 70, 700]


def test_a_label_that_is_a_sequence_among_labels_is_refused():
    with pytest.raises(ValueError, match="inhomogeneous|sequence"):
        Record(time=[0.0, 1.0], condition=[["a"], "b"])
    with pytest.raises(ValueError, match="inhomogeneous|sequence"):
        Record(time=[0.0, 1.0], condition=np.array([("a", "b"), "c"], dtype=object))
    assert Record(time=[0.0, 1.0], condition=["(a)", "[b]"]).condition.tolist() == ["(a)", "[b]"]


@pytest.mark.parametrize("container", [list, np.array], ids=["list", "bytes-array"])
def test_bytes_that_are_not_utf8_text_are_refused_naming_the_channel(container):
    with pytest.raises(ValueError, match=r"condition: a label is not UTF-8 text: b'\\xb0C'"):
        Record(time=[0.0, 1.0], condition=container([b"60C", b"\xb0C"]))
