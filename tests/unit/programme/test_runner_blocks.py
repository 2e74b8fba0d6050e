"""The element-wise work of a whole programme block by block (programme.runner._BLOCK).

The labels of the engagements (condition, between two conditions, after-cooling) and the
check mu > 0 over the bench's sliding speeds are made in blocks of ``_BLOCK`` engagements,
to bound their temporaries. ``_BLOCK`` (65,536) is larger than every programme the other
tests run (the thesis's 60,000 engagements included), so here it is made small, 97 (a block
boundary inside every stage, not a divisor of any stage's size), and the run must be the one
of a single block exactly: every engagement column and stage record equal, no tolerance
(the same element-wise operations on the same values).
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from judderlab.errors import ModelError
from judderlab.friction.materials import parse_material
from judderlab.programme import parse_programme, run_programme, runner

MATERIAL = parse_material({"name": "M", "conditions": {
    "60C": {"law": "linear", "mu0": 0.42, "gradient": 0.004},
    "150C": {"law": "linear", "mu0": 0.44, "gradient": 0.002},
    "250C": {"law": "linear", "mu0": 0.40, "gradient": -0.006},
    "after-cooling-250C": {"law": "linear", "mu0": 0.43, "gradient": -0.003, "after_cooling": True},
}})
BLOCK = 97


def _programme(**extra):
    # warm-ups, plate temperatures between the conditions and after-cooling engagements: every label kind
    return parse_programme({"stages": [
        {"speed": "800 rpm", "temperature": "150 degC", "engagements": 300, "pause": "1 s", "tolerance": 5,
         "cool_to": "50 degC"},
        {"speed": "500 rpm", "temperature": "250 degC", "engagements": 200, "cool_to": "40 degC"},
        {"speed": "200 rpm", "temperature": "60 degC", "engagements": 100, "pause": "1 s", "cool_for": "30 s"},
        {"speed": "500 rpm", "temperature": "60 degC", "engagements": 100}], "seed": 7, **extra})


def test_a_programme_run_in_many_blocks_is_the_run_in_one(monkeypatch):
    one = run_programme(MATERIAL, _programme())
    assert one.metadata["engagements"] == 700 > 7 * BLOCK  # eight blocks below
    monkeypatch.setattr(runner, "_BLOCK", BLOCK)
    many = run_programme(MATERIAL, _programme())
    assert sorted(many.engagements) == sorted(one.engagements)
    for key, column in one.engagements.items():
        np.testing.assert_array_equal(many.engagements[key], column, err_msg=key)
    assert many.stage_records() == one.stage_records()
    # the labels did cover every kind, across the block boundaries
    conditions = ";".join(r["conditions"] for r in one.stage_records())
    assert "after-cooling-250C" in conditions and ".." in conditions


def test_the_friction_check_names_the_same_engagements_in_many_blocks(monkeypatch):
    # a scatter wide enough that some engagements get mu <= 0 at the sliding speeds: the count
    # and the first of them (in a later block: its index counted from the programme's start,
    # not from its block's) must be those of the one-block check
    prog = _programme(scatter={"mu0": 0.2, "gradient": "0.001 s/m"})
    with pytest.raises(ModelError) as one:
        run_programme(MATERIAL, prog)
    message = re.search(r"(\d+) engagement\(s\) get a friction coefficient <= 0 .* \(first: engagement (\d+)\)",
                        str(one.value))
    count, first = int(message[1]), int(message[2])
    block = 16  # the first offender in a later block than the first, and others in further blocks
    assert count > 1 and first >= block
    monkeypatch.setattr(runner, "_BLOCK", block)
    with pytest.raises(ModelError) as many:
        run_programme(MATERIAL, prog)
    assert str(many.value) == str(one.value)
