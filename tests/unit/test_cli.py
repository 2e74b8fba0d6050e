"""Tests for the command line, called in-process through judderlab.cli.main."""

import json
import subprocess
import sys
import textwrap
import types

import pytest

import judderlab
from judderlab.cli import main
from judderlab.errors import ModelError


def test_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"judderlab {judderlab.__version__}"


def test_help_explains_and_shows_examples(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "clutch judder" in out
    assert "judderlab simulate examples/wear_dyno_engagement.toml --out result.csv" in out


def test_simulate_help(capsys):
    assert main(["simulate", "--help"]) == 0
    assert "--solver" in capsys.readouterr().out


def test_importing_the_cli_imports_nothing_heavy():
    # Must run in a fresh interpreter: this test session has numpy loaded already.
    code = textwrap.dedent("""
        import sys
        import judderlab.cli
        heavy = ("numpy", "scipy", "numba", "matplotlib", "pint")
        print(",".join(sorted({m.split(".")[0] for m in sys.modules} & set(heavy))))
    """)
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                               check=True)
    assert completed.stdout.strip() == ""


@pytest.mark.parametrize(
    "argv",
    [["simulate"], ["simulate", "missing.toml", "--out", "r.csv"], ["no-such-command"]],
)
def test_usage_errors_exit_2(argv, capsys):
    assert main(argv) == 2


def test_unknown_solver_exits_2(tmp_path):
    model = tmp_path / "model.toml"
    model.write_text("")
    assert main(["simulate", str(model), "--out", str(tmp_path / "r.csv"),
                 "--solver", "fast"]) == 2


def test_refuses_to_overwrite_the_model(tmp_path, capsys):
    model = tmp_path / "model.toml"
    model.write_text("# the input\n")
    assert main(["simulate", str(model), "--out", str(tmp_path / "." / "model.toml")]) == 2
    assert "never overwrites an input" in capsys.readouterr().err
    assert model.read_text() == "# the input\n"


# --- the simulate command against a stand-in engine -----------------------------------

SUMMARY = {"status": "ok", "events": [{"t": 0.1, "component": "clutch", "kind": "stick"}],
           "dissipated_energy": {"clutch": 1234.5}, "final_speed": {"flywheel": 52.36}}


class _FakeResult:
    def __init__(self):
        self.metadata = {}

    def write_csv(self, path):
        path.write_text("time,flywheel.w\n0,0\n")

    def summary(self):
        return SUMMARY


@pytest.fixture
def fake_engine(monkeypatch):
    """Stand-ins for judderlab.drivetrain.modelfile/simulate; records the calls."""
    calls = {}

    def load_model(path):
        if "bad" in path.name:
            raise ModelError("expected a force, got '500 rpm'", file=path.name,
                             field="components.clutch1.normal_force")
        calls["model"] = path
        return types.SimpleNamespace(network="NETWORK", t_end=2.0, output_interval=1e-3)

    def simulate(network, *, t_end, output_interval, solver, max_work=None):
        calls["simulate"] = (network, t_end, output_interval, solver)
        calls["max_work"] = max_work
        return _FakeResult()

    modelfile = types.ModuleType("judderlab.drivetrain.modelfile")
    modelfile.load_model = load_model
    simulate_module = types.ModuleType("judderlab.drivetrain.simulate")
    simulate_module.simulate = simulate
    monkeypatch.setitem(sys.modules, "judderlab.drivetrain.modelfile", modelfile)
    monkeypatch.setitem(sys.modules, "judderlab.drivetrain.simulate", simulate_module)
    return calls


def test_simulate_json(tmp_path, capsys, fake_engine):
    model = tmp_path / "model.toml"
    model.write_text("")
    out = tmp_path / "sub" / "result.csv"
    assert main(["simulate", str(model), "--out", str(out), "--solver", "batch", "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out) == SUMMARY
    assert str(out) in captured.err
    assert out.read_text().startswith("time,")
    assert fake_engine["simulate"] == ("NETWORK", 2.0, 1e-3, "batch")


def test_simulate_table(tmp_path, capsys, fake_engine):
    model = tmp_path / "model.toml"
    model.write_text("")
    out = tmp_path / "result.csv"
    assert main(["simulate", str(model), "--out", str(out)]) == 0
    captured = capsys.readouterr().out
    assert "dissipated_energy.clutch" in captured
    # people read 4 significant digits (judderlab.numfmt); the JSON keeps 1234.5
    assert "1234" in captured and "1234.5" not in captured
    assert "result written to" in captured
    assert fake_engine["simulate"][3] == "reference"


def test_model_error_exits_2_with_message(tmp_path, capsys, fake_engine):
    model = tmp_path / "bad.toml"
    model.write_text("")
    assert main(["simulate", str(model), "--out", str(tmp_path / "r.csv")]) == 2
    assert capsys.readouterr().err.strip() == (
        "error: bad.toml: components.clutch1.normal_force: expected a force, got '500 rpm'")


def test_a_missing_option_is_named_once(capsys, tmp_path):
    model = tmp_path / "model.toml"
    model.write_text("")
    assert main(["simulate", str(model)]) == 2
    err = capsys.readouterr().err
    assert err.count("Missing option '--out'") == 1, err


def test_a_run_builds_only_the_command_it_names():
    # every command's parameters cost ~0.08 s to build; a run builds its own only, and
    # root help, --version and a mistyped name get the whole application
    from judderlab.cli import _click_command

    every = set(_click_command(["--help"]).commands)
    assert {"map", "bench", "launch-mc", "dyno-synth"} <= every and len(every) >= 15
    assert set(_click_command(["map", "--preset", "bench"]).commands) == {"map"}
    assert set(_click_command(["-q", "--debug", "launch-mc", "-n", "3"]).commands) == {"launch-mc"}
    assert set(_click_command(["--version"]).commands) == every
    assert set(_click_command(["mapp"]).commands) == every  # click's "Did you mean 'map'?"
    assert set(_click_command([]).commands) == every
