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
    with pytest.raises(ValueError, match=r"Record.condition must be 1-D"):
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
