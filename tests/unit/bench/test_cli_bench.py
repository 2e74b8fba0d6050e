"""The ``judderlab bench`` command, called in-process through judderlab.cli.main."""

import json

import pytest

from judderlab.cli import main

REQUIRED = {"material", "condition", "speed_rpm", "R_Nms", "R_lin_Nms", "C_coupled_Nms", "C_free_Nms",
            "damping_Nms", "escalations", "diverged", "converged", "verdict"}


def test_help_shows_examples(capsys):
    assert main(["bench", "--help"]) == 0
    out = capsys.readouterr().out
    assert 'judderlab bench --law "linear(mu0=0.5, gradient=-0.003)" --damping 0.066 --json' in out
    assert "--condition" in out and "--speed" in out and "--out" in out
    assert main(["--help"]) == 0
    assert "judderlab bench" in capsys.readouterr().out


def test_default_run_is_the_shipped_materials_at_500_rpm(capsys):
    assert main(["bench", "--json"]) == 0
    captured = capsys.readouterr()
    records = json.loads(captured.out)
    assert {(r["material"], r["condition"]) for r in records} >= {("F6", "60C"), ("F8", "60C"), ("F9", "60C")}
    assert len(records) == 10  # F6: 4, F8: 3, F9: 3 conditions with numbers in the thesis
    assert all(r["speed_rpm"] == pytest.approx(500.0) for r in records)
    for r in records:
        assert REQUIRED <= set(r)
    f8 = next(r for r in records if (r["material"], r["condition"]) == ("F8", "60C"))
    assert f8["verdict"] == "judder-prone" and f8["escalations"] == 10 and f8["converged"]
    # conditions without numbers are reported, on stderr so that stdout stays JSON
    assert "not simulated: F6 250C" in captured.err


def test_fixed_damping_reports_divergence(capsys):
    argv = ["bench", "--law", "linear(mu0=0.5, slope=-0.003)", "--damping", "0.066", "--json"]
    assert main(argv) == 0
    (rec,) = json.loads(capsys.readouterr().out)
    assert rec["diverged"] is True and rec["converged"] is False
    assert rec["damping_Nms"] == 0.066 and rec["escalations"] == 0
    # R from the growth rate, within 2 % of -i F r_m^2 mu' = 0.0771 N m s/rad
    assert rec["R_Nms"] == pytest.approx(0.0771147, rel=0.02)
    assert "diverged at the fixed damping" in rec["flag"]


def test_table_output_with_conditions_and_speeds(capsys):
    argv = ["bench", "--condition", "60C", "--speed", "200rpm", "--speed", "800 rpm"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "F8" in out and "judder-prone" in out and "200" in out and "800" in out
    assert "0.3342" in out  # R of F8 at 60 C: -25.7 * (-0.013)


def test_out_writes_records_traces_and_plots(tmp_path, capsys):
    out = tmp_path / "res"
    argv = ["bench", "--law", "linear(mu0=0.5, slope=-0.003)", "--condition", "60C", "--out", str(out)]
    # --condition without material files is an error (it selects material conditions)
    assert main(argv) == 2
    assert "--condition" in capsys.readouterr().err
    argv = ["bench", "--law", "linear(mu0=0.5, slope=-0.003)", "--out", str(out)]
    assert main(argv) == 0
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    stem = "01_law_linear_mu0_0.5_slope_-0.003_500rpm"
    assert files == ["bench_cases.csv", "bench_cases.json", f"plots/engagement_{stem}.png", "plots/r_factor.png",
                     "run.json", f"traces/{stem}.csv"]
    assert (out / "bench_cases.csv").read_text().splitlines()[0].startswith("material,condition,speed_rpm,R_Nms")
    assert (out / "plots" / "r_factor.png").read_bytes()[:4] == b"\x89PNG"
    trace = (out / "traces" / f"{stem}.csv").read_text().splitlines()
    assert trace[2] == "t,angle,speed,clutch_torque,normal_force,sliding_speed,mode"
    assert len(trace) == 3 + 4311  # 4.31 s at 1 ms
    assert not list(out.rglob("*.tmp"))  # atomic writes leave no temporary files


def test_never_overwrites_an_input(tmp_path, capsys):
    from judderlab.friction.materials import shipped_material_paths

    material = tmp_path / "bench_cases.csv"  # a material file that happens to bear an output name
    material.write_text(shipped_material_paths()[2].read_text())
    before = material.read_text()
    assert main(["bench", str(material), "--condition", "60C", "--out", str(tmp_path)]) == 2
    assert "never overwrites an input" in capsys.readouterr().err
    assert material.read_text() == before
    assert not (tmp_path / "plots").exists()  # nothing written before the check


@pytest.mark.parametrize("argv, message", [
    (["bench", "--speed", "500"], "give the motor speed with its unit"),
    (["bench", "--speed", "9 Hz"], "ambiguous"),
    (["bench", "--condition", "70C"], "no material has the condition(s) 70C"),
    (["bench", "--law", "linear(mu0=0.5)"], "required key 'gradient' is missing"),
    (["bench", "--law", "linear(mu0=-0.5, slope=0)"], "must stay > 0"),
    (["bench", "--damping", "-0.1"], "machine damping"),
    (["bench", "--damping", "fast"], "--damping"),
    (["bench", "missing.toml"], "missing.toml"),
])
def test_bad_input_exits_2_with_a_message(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_bad_material_file_exits_2(tmp_path, capsys):
    bad = tmp_path / "m.toml"
    bad.write_text("name = 'm'\n[conditions.c]\nlaw = 'linear'\nmu0 = 0.4\ngradient = '1 rpm'\n")
    assert main(["bench", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"error: {bad}: conditions.c.gradient: expected a friction gradient [s/m], "
                   "e.g. '0.02 s/m', got '1 rpm'")


def test_out_records_the_version_and_inputs(tmp_path, capsys):
    import hashlib

    from judderlab import __version__
    from judderlab.friction.materials import shipped_material_paths

    f9 = next(p for p in shipped_material_paths() if p.stem == "gregori2010_F9")
    out = tmp_path / "o"
    assert main(["bench", str(f9), "--condition", "60C", "--damping", "0.2", "--out", str(out), "--json"]) == 0
    info = json.loads((out / "run.json").read_text())
    assert info["judderlab"] == __version__
    assert info["material_files"] == [{"path": str(f9), "sha256": hashlib.sha256(f9.read_bytes()).hexdigest()}]
    assert info["conditions"] == ["60C"] and info["damping_Nms"] == pytest.approx(0.2) and not info["escalated"]
