"""Thesis Table 2 reproduced at every band's edges and midpoint, and the thesis's
worded ratings (thesis ch. 7-8). Exact comparisons: the rating is a lookup."""

import math

import numpy as np
import pytest

from judderlab.vehicle.rating import (
    TABLE2_MAX,
    TABLE2_MIN,
    TABLE2_NOTES,
    judder_index,
    judder_note,
    judder_rating,
)

# (note, min, max, index at the lower part, index at the upper part, verdict)
ROWS = [
    (1.0, 0.2, 0.4, 10, 10, "acceptable"),
    (1.5, 0.5, 0.7, 9, 9, "acceptable"),
    (2.0, 0.8, 1.0, 8, 8, "acceptable"),
    (2.5, 1.1, 1.4, 7, 6, "acceptable"),
    (3.0, 1.5, 2.0, 5, 5, "borderline"),
    (3.5, 2.1, 2.7, 4, 3, "not acceptable"),
    (4.0, 2.8, 3.5, 2, 2, "not acceptable"),
    (4.5, 3.6, 4.5, 1, 1, "not acceptable"),
]


def test_table_constants_match_the_thesis():
    assert TABLE2_NOTES == tuple(r[0] for r in ROWS)
    assert TABLE2_MIN == tuple(r[1] for r in ROWS)
    assert TABLE2_MAX == tuple(r[2] for r in ROWS)


@pytest.mark.parametrize("note, lo, hi, idx_lo, idx_hi, verdict", ROWS)
def test_every_row_at_its_edges_and_midpoint(note, lo, hi, idx_lo, idx_hi, verdict):
    for a, idx in ((lo, idx_lo), ((lo + hi) / 2 - 1e-9, idx_lo), (hi, idx_hi)):
        r = judder_rating(a)
        assert r.note == note, a
        assert r.index == idx, a
        assert r.verdict == verdict, a
        assert r.within_table


def test_gaps_go_to_the_nearer_band_and_the_midpoint_to_the_worse():
    for k in range(len(ROWS) - 1):
        hi, lo_next = TABLE2_MAX[k], TABLE2_MIN[k + 1]
        mid = (hi + lo_next) / 2
        assert judder_rating(hi + 0.2 * (lo_next - hi)).note == TABLE2_NOTES[k]
        assert judder_rating(mid).note == TABLE2_NOTES[k + 1]
        assert judder_rating(lo_next - 0.2 * (lo_next - hi)).note == TABLE2_NOTES[k + 1]


def test_outside_the_table():
    low, high = judder_rating(0.05), judder_rating(7.0)
    assert (low.note, low.index, low.within_table) == (1.0, 10, False)
    assert (high.note, high.index, high.within_table) == (4.5, 1, False)
    assert judder_rating(0.0).verdict == "acceptable"


def test_the_thesis_worded_ratings():
    # thesis Table 2 and ch. 8: 2.5 m/s^2 critical, noticed by most users, not acceptable;
    # 1.5 m/s^2 the critical limit (borderline); about 2 m/s^2 borderline; < 0.5 none.
    r = judder_rating(2.5)
    assert r.verdict == "not acceptable" and r.noticed_by == "most users"
    assert judder_rating(1.5).verdict == "borderline"
    assert judder_rating(2.0).verdict == "borderline"
    assert judder_rating(0.49).verdict == "acceptable"
    assert judder_rating(0.3).noticed_by == "no user"
    assert judder_rating(5.0).verdict == "not acceptable"


def test_vectorised_forms_agree_with_the_scalar_one():
    a = np.linspace(0.0, 5.0, 501)
    notes, idx = judder_note(a), judder_index(a)
    for x, n, i in zip(a, notes, idx):
        r = judder_rating(float(x))
        assert (r.note, r.index) == (n, i)
    assert math.isnan(judder_note([np.nan])[0]) and judder_index([np.nan])[0] == -1


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_bad_amplitude_is_refused(bad):
    with pytest.raises(ValueError, match="peak-to-peak"):
        judder_rating(bad)
