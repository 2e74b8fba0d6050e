"""Condition grouping by label and by temperature band with after-cooling phases."""

import numpy as np
import pytest

from judderlab.errors import IdentificationError
from judderlab.identify.grouping import condition_metadata, engagement_labels, group_engagements


def _programme(seed=0):
    # the thesis's order (thesis §5.3): 60, 150, 250 degC, cool-down, after cooling, with
    # +-8 K scatter of the start temperature (inside the +-15 K band)
    rng = np.random.default_rng(seed)
    phases = [(60, "60C"), (150, "150C"), (250, "250C"), (55, "after-cooling-250C")]
    temps, truth = [], []
    for target, name in phases:
        temps += list(target + rng.uniform(-8, 8, 10))
        truth += [name] * 10
    return np.array(temps), truth


def test_temperature_bands_and_after_cooling():
    temps, truth = _programme()
    g = group_engagements(temps)
    assert g.rule == "temperature"
    assert list(g.labels) == truth
    assert g.counts() == {"60C": 10, "150C": 10, "250C": 10, "after-cooling-250C": 10}
    assert g.unassigned == ()


def test_after_cooling_from_the_most_recent_hot_phase():
    # 60 -> 150 -> cool (after-cooling-150C) -> 250 -> cool, colder than the lowest band
    temps = [60, 62, 150, 148, 61, 58, 252, 249, 40, 35]
    g = group_engagements(temps)
    assert list(g.labels) == ["60C", "60C", "150C", "150C", "after-cooling-150C", "after-cooling-150C",
                              "250C", "250C", "after-cooling-250C", "after-cooling-250C"]


def test_between_bands_and_before_any_hot_phase_unassigned():
    temps = [30, 60, 100, 200, 60, float("nan")]
    g = group_engagements(temps)
    # 200 degC is in no band but is above 150 - 15: a hot phase of 150 degC
    assert list(g.labels) == [None, "60C", None, None, "after-cooling-150C", None]
    reasons = dict(g.unassigned)
    assert set(reasons) == {0, 2, 3, 5}
    assert "30.0 °C is in no band" in reasons[0] and reasons[5] == "non-finite start temperature"


def test_after_cooling_off_and_custom_band():
    g = group_engagements([60, 150, 60], after_cooling=False)
    assert list(g.labels) == ["60C", "150C", "60C"]
    g = group_engagements([60, 80, 150], band=25.0)
    assert list(g.labels) == ["60C", "60C", "150C"]
    with pytest.raises(IdentificationError, match="overlap"):
        group_engagements([60], targets=(60, 100), band=25)
    with pytest.raises(IdentificationError, match="band must be > 0"):
        group_engagements([60], band=0)
    with pytest.raises(IdentificationError, match="neither"):
        group_engagements()


def test_labels_win_over_temperature():
    g = group_engagements([60, 250, 60], labels=["A", "", "A"])
    assert g.rule == "label" and g.groups == {"A": (0, 2)} and g.unassigned == ((1, "no condition label"),)


def test_engagement_labels_and_metadata():
    cond = np.array(["60C"] * 5 + ["after-cooling-250C"] * 5)
    assert engagement_labels(cond, [1, 7]) == ["60C", "after-cooling-250C"]
    assert condition_metadata("60C") == (60.0, False)
    assert condition_metadata("after-cooling-250C") == (250.0, True)
    assert condition_metadata("wet") == (None, False)
