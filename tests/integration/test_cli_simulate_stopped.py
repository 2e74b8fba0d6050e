"""``judderlab simulate`` on runs that open a clutch smoothly and on runs that cannot go on.

Issue 14: the issue's model (a clutch opened by a cosine clamp load) runs to its end and
writes its result; a run that stops early (here a tie-up: two brakes holding one inertia,
whose torques are indeterminate once both are stuck) exits with status 4 ("the
simulation could not finish", docs/cli.md; 1 is "judder found"), says why on
stderr, and writes no result file unless ``--keep-failed`` is given.
"""

import json
from pathlib import Path

import pytest

from judderlab.cli import main

ISSUE_MODEL = (Path(__file__).resolve().parents[2] / "examples" / "opening_clutch.toml").read_text()

TIE_UP = (Path(__file__).resolve().parents[1] / "models" / "tie_up.toml").read_text()


@pytest.mark.parametrize("solver", ["reference", "batch"])
def test_the_issue_model_runs_to_its_end_and_is_written(tmp_path, capsys, solver):
    model = tmp_path / "issue14.toml"
    model.write_text(ISSUE_MODEL)
    out = tmp_path / "r.csv"
    assert main(["simulate", str(model), "--out", str(out), "--json", "--solver", solver]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["status"] == "ok", summary["message"]
    assert summary["t_end"] == pytest.approx(2.0)
    assert summary["events"][-1]["kind"] == "open" and summary["events"][-1]["mode"] == 2
    assert out.exists()


@pytest.mark.parametrize("solver", ["reference", "batch"])
def test_a_run_that_stops_early_exits_4_and_writes_nothing(tmp_path, capsys, solver):
    model = tmp_path / "tie_up.toml"
    model.write_text(TIE_UP)
    out = tmp_path / "sub" / "r.csv"
    assert main(["simulate", str(model), "--out", str(out), "--json", "--solver", solver]) == 4
    captured = capsys.readouterr()
    summary = json.loads(captured.out)  # the summary still says what happened
    assert summary["status"] == "tie-up"
    # brake1 holds from 0.2 s; brake2 closes stuck on the stopped inertia at 0.5 s
    assert summary["t_end"] == pytest.approx(0.5, abs=2e-3)
    assert "tie-up" in captured.err and "--keep-failed" in captured.err
    assert not out.exists() and not out.parent.exists()


def test_keep_failed_writes_the_series_up_to_the_stop(tmp_path, capsys):
    model = tmp_path / "tie_up.toml"
    model.write_text(TIE_UP)
    out = tmp_path / "r.csv"
    assert main(["simulate", str(model), "--out", str(out), "--keep-failed"]) == 4  # written, still stopped
    captured = capsys.readouterr()
    assert "result written to" in captured.out and "tie-up" in captured.err
    rows = [line for line in out.read_text().splitlines() if not line.startswith("#")][1:]
    last_t = float(rows[-1].split(",")[0])
    assert 0.49 <= last_t <= 0.5  # the series stops where the run stopped
