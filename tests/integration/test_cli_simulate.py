"""End-to-end: ``judderlab simulate`` on the examples and on bad model files, in-process."""

import json
import math
from pathlib import Path

import pytest

from judderlab.cli import main
from judderlab.drivetrain import mean_radius_uniform_wear

EXAMPLES_DIR = Path(__file__).parents[2] / "examples"
EXAMPLES = sorted(EXAMPLES_DIR.glob("*.toml"))
SOLVERS = ["reference", "batch"]


def run_json(model, out, solver, capsys):
    status = main(["simulate", str(model), "--out", str(out), "--json", "--solver", solver])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    return json.loads(captured.out), captured.err


def read_csv(path):
    lines = path.read_text().splitlines()
    assert lines[0].startswith("# {") and lines[1].startswith("# units: ")
    header = lines[2].split(",")
    rows = [[float(x) for x in line.split(",")] for line in lines[3:]]
    return header, rows


# The reference solver on these examples (2-5 s of CPU each) repeats runs `make test` does
# elsewhere, so these cases are `make test-slow`: wear_dyno_engagement's is the very run
# of test_wear_dyno_engagement_matches_the_analytic_solution[reference] below (same command);
# three_clutches, breakaway_chain (whole) and judder_bench (its first 2.5 s: the closing and
# the opening) are run on the reference in-process and compared with the batch kernel by
# tests/integration/test_engine_event_location.py; lugre_stick_slip (21 s of its 15) by
# tests/unit/drivetrain/test_dynamic_friction_batch.py. gear_train and
# opening_clutch stay here.
REFERENCE_ELSEWHERE = {"wear_dyno_engagement", "three_clutches", "judder_bench", "breakaway_chain",
                       "lugre_stick_slip"}


def _example_cases():
    return [pytest.param(m, solver, id=f"{m.stem}-{solver}",
                         marks=[pytest.mark.slow] if solver == "reference" and m.stem in REFERENCE_ELSEWHERE else [])
            for m in EXAMPLES for solver in SOLVERS]


@pytest.mark.parametrize(("model", "solver"), _example_cases())
def test_every_example_simulates(model, solver, tmp_path, capsys):
    out = tmp_path / "out" / f"{model.stem}.csv"
    summary, err = run_json(model, out, solver, capsys)
    assert summary["status"] == "ok", summary["message"]
    assert summary["metadata"]["solver"] == solver
    assert summary["events"], "every example switches a clutch at least once"
    assert {"time", "component", "kind", "mode"} <= set(summary["events"][0])
    assert f"result written to {out}" in err
    header, rows = read_csv(out)
    assert header[0] == "t" and any(name.endswith(".mode") for name in header)
    t_end = summary["metadata"]["t_end"]
    assert rows[-1][0] == pytest.approx(t_end, abs=1e-9)
    assert len(rows) == round(t_end / summary["metadata"]["output_interval"]) + 1


@pytest.mark.parametrize(("solver", "rel_energy", "abs_time"), [
    # the reference integrator locates the lock-up event (rtol = atol = 1e-10); so does
    # the batch kernel, inside its 1 ms step, and RK4 is exact on this piecewise-linear
    # speed: the time to the bracket (1e-13 s) and rounding (observed 2.5e-12 s), the
    # energy to rounding (observed 4e-14); a switch at the step end would be up to 1 ms
    # late and the energy ~1e-3 off
    ("reference", 1e-8, 1e-6),
    ("batch", 1e-9, 1e-9),
])
def test_wear_dyno_engagement_matches_the_analytic_solution(solver, rel_energy, abs_time,
                                                            tmp_path, capsys):
    # Constant slipping torque T = i F r_m mu after the 50 ms ramp (mean torque T/2 during
    # it), so the flywheel (J = 2.0) reaches the motor speed w at t = J w / T + 0.025 s;
    # the source does work J w^2 and the clutch dissipates half of it, J w^2 / 2.
    w = 1500 * 2 * math.pi / 60
    torque = 2 * 1800 * mean_radius_uniform_wear(0.100, 0.067) * 0.35
    summary, _ = run_json(EXAMPLES_DIR / "wear_dyno_engagement.toml", tmp_path / "r.csv",
                          solver, capsys)
    stick = [e for e in summary["events"] if e["kind"] == "stick"]
    assert len(stick) == 1
    assert stick[0]["time"] == pytest.approx(2.0 * w / torque + 0.025, abs=abs_time)
    assert summary["dissipated_energy_J"]["clutch"] == pytest.approx(2.0 * w**2 / 2, rel=rel_energy)
    assert summary["final_speeds_rad_s"]["flywheel.w"] == pytest.approx(w, rel=1e-9)


def test_table_output_without_json(tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert main(["simulate", str(EXAMPLES_DIR / "judder_bench.toml"), "--out", str(out)]) == 0
    captured = capsys.readouterr().out
    assert "dissipated_energy_J.clutch" in captured and f"result written to {out}" in captured
    assert out.exists()


# --- bad model files --------------------------------------------------------------------------

GOOD = """\
[model]
name = "bad-file test"

[simulation]
t_end = "0.2 s"
output_interval = "1 ms"

[components.motor]
type = "speed_source"
speed = "1500 rpm"

[components.flywheel]
type = "inertia"
J = "2.0 kg*m^2"

[components.clutch]
type = "clutch"
a = "motor"
b = "flywheel"
mean_radius = "84.5 mm"
normal_force = { type = "ramp", height = "1800 N", duration = "50 ms" }
friction = { law = "linear", mu0 = 0.3, gradient = "-0.003 s/m" }
"""

BAD_FILES = {
    # name: (old text, new text, field, substring of the message)
    "unknown-type": ('type = "inertia"', 'type = "flywheel"', "components.flywheel.type",
                     "unknown component type 'flywheel'"),
    "unknown-key": ('J = "2.0 kg*m^2"', 'J = "2.0 kg*m^2"\ncolour = "red"',
                    "components.flywheel.colour", "unknown key; expected one of: J, phi0, w0"),
    "missing-key": ('mean_radius = "84.5 mm"\n', "", "components.clutch",
                    "give mean_radius, or outer_radius and inner_radius"),
    "missing-signal-key": ('height = "1800 N", ', "", "components.clutch.normal_force.height",
                           "missing required key"),
    "wrong-dimension": ('speed = "1500 rpm"', 'speed = "500 N"', "components.motor.speed",
                        "expected an angular velocity"),
    "nan": ('mu0 = 0.3', "mu0 = nan", "components.clutch.friction.mu0", "finite"),
    "negative-inertia": ('J = "2.0 kg*m^2"', 'J = "-2.0 kg*m^2"', "components.flywheel.J",
                         "expected a moment of inertia > 0"),
    "non-monotonic-table": (
        'normal_force = { type = "ramp", height = "1800 N", duration = "50 ms" }',
        'normal_force = { type = "table", times = [0, 0.2, 0.1], values = [0, 1, 2] }',
        "components.clutch.normal_force.times", "strictly increasing"),
    "unknown-node": ('b = "flywheel"', 'b = "flywhel"', "components.clutch.b",
                     "unknown node 'flywhel'"),
    "disconnected": ("[components.clutch]", '[components.spare]\ntype = "inertia"\nJ = 1\n\n'
                     "[components.clutch]", "components", "network is disconnected"),
    "over-constrained": ("[components.clutch]", '[components.motor2]\ntype = "speed_source"\n'
                         'node = "flywheel"\nspeed = 0\n\n[components.clutch]',
                         "components.clutch", "can never move"),
    "toml-syntax": ('J = "2.0 kg*m^2"', "J = 2.0 kg*m^2", None, "invalid TOML"),
}


@pytest.mark.parametrize("case", BAD_FILES)
def test_bad_model_file_exits_2_and_writes_nothing(case, tmp_path, capsys):
    old, new, field, text = BAD_FILES[case]
    assert old in GOOD
    model = tmp_path / f"{case}.toml"
    model.write_text(GOOD.replace(old, new, 1))
    out = tmp_path / "out" / "result.csv"
    assert main(["simulate", str(model), "--out", str(out), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith(f"error: {model}: ")
    if field is not None:
        assert f"{model}: {field}: " in captured.err
    assert text in captured.err
    assert "pydantic" not in captured.err and "Traceback" not in captured.err
    assert not out.exists() and not out.parent.exists()


def test_toml_syntax_error_names_the_line(tmp_path, capsys):
    model = tmp_path / "broken.toml"
    model.write_text(GOOD.replace('J = "2.0 kg*m^2"', "J = 2.0 kg*m^2"))
    assert main(["simulate", str(model), "--out", str(tmp_path / "r.csv")]) == 2
    line = GOOD.splitlines().index('J = "2.0 kg*m^2"') + 1
    assert f"(at line {line}," in capsys.readouterr().err


def test_missing_model_file_exits_2(tmp_path, capsys):
    model = tmp_path / "nowhere.toml"
    out = tmp_path / "r.csv"
    assert main(["simulate", str(model), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "nowhere.toml" in err and "does not exist" in err
    assert not out.exists()


def test_the_good_file_runs(tmp_path, capsys):
    model = tmp_path / "good.toml"
    model.write_text(GOOD)
    summary, _ = run_json(model, tmp_path / "r.csv", "reference", capsys)
    assert summary["status"] == "ok"
    assert [e["kind"] for e in summary["events"]] == ["close"]


def test_results_carry_the_model_file_and_its_hash(tmp_path, capsys):
    import hashlib

    model = Path(__file__).resolve().parents[2] / "examples" / "wear_dyno_engagement.toml"
    out = tmp_path / "r.csv"
    assert main(["simulate", str(model), "--out", str(out), "--json"]) == 0
    meta = json.loads(capsys.readouterr().out)["metadata"]
    assert meta["model_sha256"] == hashlib.sha256(model.read_bytes()).hexdigest()
    assert meta["model_file"] == str(model) and meta["judderlab"]
    assert json.loads(out.read_text().splitlines()[0][2:])["model_sha256"] == meta["model_sha256"]
