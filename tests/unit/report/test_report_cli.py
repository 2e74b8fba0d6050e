"""``judderlab report`` in-process: exit codes (0 / 1 with --fail-on-judder / 2), --json, --quiet.

These use hand-written saved bench runs and --no-bench, so nothing is simulated.
"""

import json

import pytest

from judderlab.cli import main


def _bench_dir(path, verdict, R):
    path.mkdir()
    rec = {"material": "M1", "condition": "60C", "speed_rpm": 500.0, "R_Nms": R, "R_lin_Nms": R,
           "C_coupled_Nms": 0.033 - R, "C_free_Nms": 0.033, "damping_Nms": 0.033, "verdict": verdict,
           "margin_Nms": 0.10 - R, "marginal": False, "flag": "", "note": ""}
    (path / "bench_cases.json").write_text(json.dumps([rec]))
    (path / "run.json").write_text(json.dumps({"judderlab": "test", "command": "judderlab bench"}))
    return path


@pytest.mark.parametrize("verdict, R, flag, status", [
    ("judder-prone", 0.33, True, 1),
    ("judder-prone", 0.33, False, 0),
    ("low judder sensitivity", -0.2, True, 0),
])
def test_fail_on_judder_exit_status(tmp_path, capsys, verdict, R, flag, status):
    run = _bench_dir(tmp_path / "bench", verdict, R)
    args = ["report", str(run), "--no-bench", "--out", str(tmp_path / "out")] + (["--fail-on-judder"] if flag else [])
    assert main(args) == status
    assert (tmp_path / "out" / "report.html").is_file()  # written in every case
    assert "report written to" in capsys.readouterr().out


def test_json_lists_sections_and_judder_prone_cases(tmp_path, capsys):
    run = _bench_dir(tmp_path / "bench", "judder-prone", 0.33)
    assert main(["report", str(run), "--no-bench", "--json", "--out", str(tmp_path / "out")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["sections"]["summary"] == "present"
    assert doc["sections"]["vehicle"] == "absent"
    assert doc["absent"]["friction"].startswith("not computed: ")
    assert doc["judder_prone"] == ["bench M1 60C 500 rpm: judder-prone"]
    # the verdict per material (judderlab.report.verdict), with its conditions
    (v,) = doc["verdicts"]
    assert (v["material"], v["verdict"]) == ("M1", "judder-prone")
    assert v["conditions"][0]["condition"] == "60C" and v["conditions"][0]["verdict"] == "judder-prone"


def test_text_output_starts_with_the_verdict_per_material(tmp_path, capsys):
    run = _bench_dir(tmp_path / "bench", "judder-prone", 0.33)
    assert main(["report", str(run), "--no-bench", "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0] == "M1: judder-prone. Judder-prone at 60C."


@pytest.mark.parametrize("make_input, message", [
    (lambda p: (p / "notes.txt").write_text("x") and p / "notes.txt", "unknown input kind"),
    (lambda p: p, "saved by a judderlab command"),
])
def test_bad_input_is_status_2_naming_the_file(tmp_path, capsys, make_input, message):
    bad = make_input(tmp_path)
    assert main(["report", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and str(bad) in err
    assert not (tmp_path / "out").exists()


def test_speed_without_unit_is_status_2(tmp_path, capsys):
    run = _bench_dir(tmp_path / "bench", "judder-prone", 0.33)
    assert main(["report", str(run), "--speed", "500", "--out", str(tmp_path / "out")]) == 2
    assert "--speed" in capsys.readouterr().err


@pytest.mark.parametrize("quiet", [False, True])
def test_quiet_silences_informational_stderr(tmp_path, capsys, quiet):
    run = _bench_dir(tmp_path / "bench", "low judder sensitivity", -0.2)
    args = (["--quiet"] if quiet else []) + ["report", str(run), "--no-bench", "--out", str(tmp_path / "out")]
    assert main(args) == 0
    err = capsys.readouterr().err
    assert ("reading 1 input(s)" in err) is not quiet
    from judderlab.progress import is_quiet

    assert not is_quiet()  # reset after the command


def test_help_shows_a_real_example(capsys):
    assert main(["report", "--help"]) == 0
    out = capsys.readouterr().out
    assert "judderlab report bench-out F8_identified.toml F8.tdms --out report-out" in out
    assert "--fail-on-judder" in out
