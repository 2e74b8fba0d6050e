"""CLI consistency across the subcommands: --fail-on-judder, --quiet, the recorded call, help examples.

Every command that produces verdicts exits 0 when all is well or the flag is absent, 1 with
``--fail-on-judder`` when a result is judder-prone or failed (outputs still written, one
line on stderr saying why), 2 on bad input. The inputs are chosen on the two sides of each
command's criterion by physics the library computes independently (the bench's
R = -i F_n r_m^2 mu', the synthetic campaign's truth, the sign of the friction gradient),
not by hard-coded results of the command under test. Small batches: seconds per test.
"""

import json
import re
import shlex
import sys
from pathlib import Path

import pytest

from judderlab.cli import main

ROOT = Path(__file__).resolve().parents[2]
F8 = ROOT / "src" / "judderlab" / "friction" / "data" / "gregori2010_F8.toml"
# On the bench, R = -i F_n r_m^2 mu' = -25.7 N m s * mu' (thesis Eq. 5.9; R = 0.3342 Nms for
# F8 60C's -0.013 s/m): +0.003 s/m gives R < 0 (low judder sensitivity), -0.013 s/m R > 0.10
# (judder-prone), both far from the 0.10 Nms threshold.
STABLE = "linear(mu0=0.5, slope=0.003)"
PRONE = "linear(mu0=0.5, slope=-0.013)"


def _run(argv, capsys):
    status = main(argv)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


# --- --fail-on-judder ------------------------------------------------------------------------

def test_bench_fail_on_judder(tmp_path, capsys):
    status, _, err = _run(["bench", "--law", STABLE, "--fail-on-judder", "--json"], capsys)
    assert status == 0 and "--fail-on-judder" not in err
    out = tmp_path / "b"
    argv = ["bench", "--law", STABLE, "--law", PRONE, "--json", "--out", str(out)]
    status, stdout, err = _run(argv, capsys)
    assert status == 0  # judder-prone, but the flag was not given
    status, stdout, err = _run(argv + ["--fail-on-judder", "--overwrite"], capsys)  # the same folder again
    assert status == 1
    assert "1 of 2 cases judder-prone (--fail-on-judder)" in err
    assert [r["verdict"] for r in json.loads(stdout)] == ["low judder sensitivity", "judder-prone"]
    # the outputs are written in full all the same
    assert len(json.loads((out / "bench_cases.json").read_text())) == 2
    assert (out / "plots" / "r_factor.png").is_file()


def test_launch_fail_on_judder(tmp_path, capsys):
    # C180 on the 16 % grade: a rising law damps the judder mode (acceptable), the falling
    # after-cooling law of F6/F9 excites it (not acceptable, 2.2 m/s^2), the launch's own
    # Table 2 rating says which
    status, stdout, err = _run(["launch", "--preset", "c180", "--law", "linear(mu0=0.43, slope=0.013)",
                                "--law", "linear(mu0=0.43, slope=-0.003)", "--json", "--out", str(tmp_path / "l"),
                                "--fail-on-judder"], capsys)
    records = json.loads(stdout)
    bad = [r for r in records if r["status"] != "ok" or r["verdict"] != "acceptable"]
    assert len(records) == 2 and 0 < len(bad) < 2
    assert status == 1 and f"{len(bad)} of 2 launches not rated acceptable (--fail-on-judder)" in err
    assert (tmp_path / "l" / "launches.json").is_file()
    status, stdout, err = _run(["launch", "--preset", "c180", "--law", "linear(mu0=0.43, slope=0.013)", "--json",
                                "--fail-on-judder"], capsys)
    assert json.loads(stdout)[0]["verdict"] == "acceptable" and status == 0


def test_rate_fail_on_judder(tmp_path, capsys):
    # two heating launches of the C180 model on F6 (acceptable) and three of the signal
    # model with prescribed judder (2-2.7 m/s^2, borderline or worse); their truth decides
    calm, judder = tmp_path / "calm.csv", tmp_path / "judder.csv"
    assert main(["--quiet", "vehicle-synth", "--launches", "2", "--after-cooling", "0", "--out", str(calm)]) == 0
    assert main(["--quiet", "vehicle-synth", "--model", "signal", "--launches", "3", "--after-cooling", "0",
                 "--out", str(judder)]) == 0
    capsys.readouterr()
    for path in (calm, judder):
        truth = json.loads(path.with_name(path.stem + ".truth.json").read_text())["launches"]
        expected = int(any(t["verdict"] != "acceptable" for t in truth))
        status, stdout, err = _run(["rate", str(path), "--json", "--fail-on-judder"], capsys)
        rated = [r for r in json.loads(stdout) if r["rated"]]
        assert len(rated) == len(truth)
        assert status == expected == int(any(r["verdict"] != "acceptable" for r in rated))
        assert ("rated launches not acceptable" in err) == bool(expected)
    assert expected == 1  # the signal campaign is the failing one


def test_programme_fail_on_judder(tmp_path, capsys):
    # F8 at 60 degC (-0.013 s/m, R ~ 0.33 Nms) judders; a facing rising at +0.01 s/m at every
    # temperature gives R ~ -0.26 Nms, which the law scatter cannot lift to 0.10 Nms
    status, _, err = _run(["programme", str(F8), "-n", "60", "--json", "--fail-on-judder"], capsys)
    assert status == 1 and re.search(r"\d+ of \d+ stages with judder-prone engagements", err)
    rising = tmp_path / "rising.toml"
    rising.write_text('name = "rising"\n' + "".join(
        f'[conditions.{t}C]\nlaw = "linear"\nmu0 = 0.43\ngradient = "0.01 s/m"\ntemperature = "{t} degC"\n'
        for t in (60, 150, 250)))
    status, stdout, err = _run(["programme", str(rising), "-n", "60", "--json", "--fail-on-judder"], capsys)
    assert status == 0, err
    assert all(s["judder_prone"] == 0 for s in json.loads(stdout)["stages"])


def test_launch_mc_fail_on_judder(capsys):
    base = ["launch-mc", "-n", "4", "--chunk-size", "4", "--json", "--fail-on-judder"]
    status, stdout, err = _run(base + ["--law", "linear(mu0=0.43, slope=-0.003)"], capsys)
    above = next(b for b in json.loads(stdout)["bands"] if b["note"] == 2.5)["above"]
    assert status == int(above > 0) == 1
    assert "rated launches above the acceptable band (Table 2 note 2.5" in err
    status, stdout, err = _run(base + ["--law", "linear(mu0=0.43, slope=0.013)"], capsys)
    above = next(b for b in json.loads(stdout)["bands"] if b["note"] == 2.5)["above"]
    assert status == int(above > 0) == 0


@pytest.mark.parametrize(("slope", "status"), [("0.003", 0), ("-0.02", 1)])
def test_stability_fail_on_judder(slope, status, capsys):
    # bench preset, mu'_crit = -C_maq / (i F_n r_m^2) < 0: a rising law has a positive margin,
    # -0.02 s/m (R = 0.51 Nms) far past it a negative one
    code, stdout, err = _run(["stability", "--preset", "bench", "--law", f"linear(mu0=0.5, slope={slope})",
                              "--json", "--fail-on-judder"], capsys)
    margin = json.loads(stdout)["margin_Nms"]
    assert code == status == int(margin < 0)
    assert ("stability margin" in err) == bool(status)
    assert main(["stability", "--preset", "bench", "--law", f"linear(mu0=0.5, slope={slope})", "--json"]) == 0


def test_bad_input_stays_2_with_the_flag(tmp_path, capsys):
    status, _, err = _run(["bench", "--law", "linear(mu0=0.5, slope=oops)", "--fail-on-judder"], capsys)
    assert status == 2 and "error:" in err


# --- --quiet ---------------------------------------------------------------------------------

def test_quiet_silences_written_lines_not_problems(tmp_path, capsys):
    argv = ["bench", "--law", STABLE, "--json", "--out", str(tmp_path / "b")]
    status, stdout, err = _run(argv, capsys)
    assert status == 0 and "results written to" in err
    status, stdout, err = _run(["--quiet", *argv, "--overwrite"], capsys)
    assert status == 0 and err == "" and json.loads(stdout)
    # data problems stay visible: F6 250C is not simulated (no numbers in the thesis)
    status, _, err = _run(["--quiet", "bench", "--json", "--condition", "250C"], capsys)
    assert "not simulated: F6 250C" in err
    # the reason for status 1 is not informational
    status, _, err = _run(["--quiet", "bench", "--law", PRONE, "--json", "--fail-on-judder"], capsys)
    assert status == 1 and "judder-prone (--fail-on-judder)" in err


def test_quiet_on_launch_mc_and_dyno_synth(tmp_path, capsys):
    argv = ["launch-mc", "--law", "linear(mu0=0.43, slope=0.013)", "-n", "2", "--json", "--out", str(tmp_path / "m")]
    assert _run(argv, capsys)[2].count("results written to") == 1
    assert _run(["--quiet", *argv, "--overwrite"], capsys)[2] == ""
    argv = ["dyno-synth", "--material", str(F8), "--condition", "60C", "-n", "2", "--json",
            "--out", str(tmp_path / "r.csv")]
    assert "record written to" in _run(argv, capsys)[2]
    status, stdout, err = _run(["--quiet", *argv, "--overwrite"], capsys)
    assert status == 0 and err == "" and json.loads(stdout)["conditions"]["60C"]["n_engagements"] == 2


# --- the recorded call -----------------------------------------------------------------------

def test_run_json_records_the_call_not_sys_argv(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["pytest", "-k", "something else"])
    out = tmp_path / "b"
    argv = ["bench", "--law", STABLE, "--speed", "500rpm", "--json", "--out", str(out)]
    assert main(argv) == 0
    info = json.loads((out / "run.json").read_text())
    assert info["command"] == "judderlab bench"  # what the report recognises the directory by
    assert shlex.split(info["command_line"]) == ["judderlab", *argv]
    # rate's launches.json (it used to record sys.argv)
    rec = tmp_path / "s.csv"
    assert main(["--quiet", "vehicle-synth", "--model", "signal", "--launches", "2", "--after-cooling", "0",
                 "--out", str(rec)]) == 0
    assert main(["rate", str(rec), "--calibration", "2.1", "--out", str(tmp_path / "r")]) == 0
    command = json.loads((tmp_path / "r" / "launches.json").read_text())["command"]
    assert shlex.split(command) == ["judderlab", "rate", str(rec), "--calibration", "2.1", "--out",
                                    str(tmp_path / "r")]
    capsys.readouterr()


# --- progress --------------------------------------------------------------------------------

def test_progress_callbacks_of_identify_and_dyno_synth(tmp_path):
    from judderlab.friction.materials import load_material
    from judderlab.identify.pipeline import identify_records, synthesize_material_record
    from judderlab.io import write

    calls = []
    material = load_material(F8)
    record, _ = synthesize_material_record(material, ["60C", "250C"], 3, progress=lambda d, n: calls.append((d, n)))
    assert calls == [(1, 2), (2, 2)]
    path = tmp_path / "r.csv"
    write(path, record)
    calls.clear()
    identify_records([path], progress=lambda d, n: calls.append((d, n)))
    # one record read, then two conditions bootstrapped: done counts up to the total
    assert calls[-1] == (3, 3) and [d for d, _ in calls] == sorted(d for d, _ in calls)


# --- help examples ---------------------------------------------------------------------------

COMMANDS = ["simulate", "bench", "identify", "dyno-synth", "programme", "launch-mc", "launch", "modes", "rate",
            "vehicle-synth", "stability", "map", "report"]


@pytest.mark.parametrize("command", COMMANDS)
def test_help_has_examples_whose_files_exist(command, capsys):
    assert main([command, "--help"]) == 0
    text = capsys.readouterr().out
    examples = [line.strip() for line in text.split("Example", 1)[1].splitlines()
                if line.strip().startswith("judderlab ")]
    assert any(e.startswith(f"judderlab {command}") for e in examples), text
    # every shipped file an example names is where it says (run from the repository root)
    for e in examples:
        for word in shlex.split(e):
            if word.startswith(("examples/", "src/")):
                assert (ROOT / word).is_file(), f"{command} --help: {word} does not exist"
    if command in ("bench", "programme", "launch-mc", "launch", "rate", "stability", "report"):
        assert "--fail-on-judder" in text
