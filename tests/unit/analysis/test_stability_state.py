"""Issue 18: ``judderlab stability`` says where it linearised and warns when the clutch is not slipping there.

The wear-dynamometer example's clutch slips from the start and locks after about 2 s
(the motor side runs down to the disc's speed); its clamp load is at its maximum from
t = 0.05 s, the default linearisation time. At 1 s it slips, at 3 s it is stuck.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from judderlab.cli import main

MODEL = Path(__file__).resolve().parents[3] / "examples" / "wear_dyno_engagement.toml"


@pytest.mark.parametrize("time_s, state, warned", [(1.0, "slipping", False), (3.0, "stuck", True)])
def test_stability_names_the_clutch_state_at_the_linearisation_time(time_s, state, warned, capsys):
    assert main(["stability", str(MODEL), "--time", str(time_s), "--json"]) == 0
    captured = capsys.readouterr()
    lin = json.loads(captured.out)["linearisation"]
    assert lin["time_s"] == time_s and lin["assumed_state"] == "slipping"
    assert lin["simulated_state"] == state
    assert bool(lin["warning"]) is warned
    assert ("warning: clutch 'clutch' is stuck at t = 3 s" in captured.err) is warned


def test_stability_table_states_the_linearisation(capsys):
    assert main(["stability", str(MODEL), "--time", "3"]) == 0
    captured = capsys.readouterr()
    assert "clutch assumed slipping (simulated: stuck)" in captured.out
    assert "give --time SECONDS during the slip" in captured.err
