"""judderlab launch / judderlab modes, called in-process."""

import json

import pytest

from judderlab.cli import main


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_launch_json_keys_and_thesis_verdicts(capsys):
    # the thesis's simulated cases (Figs. 74/75) on the preset that reproduces them
    records = _json(capsys, ["launch", "--preset", "c180-thesis-sim", "--law", "linear(mu0=0.43, slope=0.013)",
                             "--law", "linear(mu0=0.43, slope=-0.0015)", "--json"])
    assert len(records) == 2
    for r in records:
        for key in ("lockup_time_s", "accel_p2p_ms2", "judder_frequency_hz", "rating_note", "rating_index",
                    "verdict"):
            assert key in r
    assert [r["verdict"] for r in records] == ["acceptable", "not acceptable"]


def test_launch_from_material_conditions(capsys):
    from judderlab.friction.materials import shipped_material_paths

    f8 = next(p for p in shipped_material_paths() if "F8" in p.name)
    records = _json(capsys, ["launch", "--material", str(f8), "--condition", "250C", "--json"])
    assert [r["label"] for r in records] == ["F8_250C"]
    assert records[0]["law"].startswith("linear(mu0=0.43, gradient=0.013")


def test_a_flaring_engine_is_a_status_not_a_rating(capsys):
    # mu' = -0.013 (F8 at 60 C): the clutch torque falls below the constant engine torque,
    # the engine runs away; reported as diverged, not rated
    (r,) = _json(capsys, ["launch", "--law", "linear(0.43, -0.013)", "--json"])
    assert r["status"] == "diverged" and r["verdict"] is None and r["message"]


def test_modes_json(capsys):
    modes = _json(capsys, ["modes", "--preset", "c180", "--json"])
    phases = {m["phase"] for m in modes}
    assert phases == {"slipping", "locked"}
    first = min((m for m in modes if m["phase"] == "slipping"), key=lambda m: m["frequency_hz"])
    assert 8.0 <= first["frequency_hz"] <= 12.0
    assert all({"frequency_hz", "damping_ratio", "phase"} <= set(m) for m in modes)


def test_launch_out_writes_series_plots_and_run_info(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["launch", "--preset", "c180", "--law", "linear(0.43, -0.0015)", "--out", str(out)]) == 0
    info = json.loads((out / "run.json").read_text())
    assert info["judderlab"] and info["preset"] == "c180" and info["laws"] == ["linear(0.43, -0.0015)"]
    assert (out / "launches.json").exists()
    csv = (out / "series" / "01_law.csv").read_text().splitlines()
    assert csv[2].split(",")[:3] == ["t", "engine_speed", "disc_speed"]
    assert (out / "plots" / "01_law.png").stat().st_size > 1000


@pytest.mark.parametrize("argv, message", [
    (["launch", "--preset", "c181", "--law", "linear(0.43)"], "unknown vehicle preset"),
    (["launch", "--preset", "c180"], "give a friction law"),
    (["launch", "--law", "linear(mu0=0.43, slop=1)"], "--law"),
    (["modes", "--preset", "truck"], "unknown vehicle preset"),
])
def test_bad_input_exits_2_with_a_message(capsys, argv, message):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_vehicle_file_and_preset_are_exclusive(tmp_path, capsys):
    from importlib import resources

    path = tmp_path / "car.toml"
    path.write_text((resources.files("judderlab.vehicle") / "data" / "c180.toml").read_text())
    assert main(["modes", str(path), "--preset", "c180"]) == 2
    assert "not both" in capsys.readouterr().err
    assert main(["modes", str(path), "--json"]) == 0


def test_launch_reads_the_files_launch_table(tmp_path, capsys):
    from importlib import resources

    text = (resources.files("judderlab.vehicle") / "data" / "c180.toml").read_text()
    path = tmp_path / "car.toml"
    path.write_text(text + '\n[launch]\nengine_torque = "95 N*m"\nt_end = "3 s"\n')
    (r,) = _json(capsys, ["launch", str(path), "--law", "linear(0.43, 0.013)", "--json"])
    assert r["metadata"]["scenario"]["engine"]["torque"] == 95.0
    assert r["metadata"]["t_end"] == 3.0


def test_engine_option_replaces_the_engine_model(capsys):
    # F8 at 60 degC (mu' = -0.013 s/m): the thesis's constant torque runs away (a status,
    # with its reason, not a rating); the idle governor completes and the negative gradient
    # judders (the first slipping mode is linearly unstable there, docs/stability.md)
    law = "linear(mu0=0.43, slope=-0.013)"
    assert main(["launch", "--preset", "c180", "--law", law, "--engine", "constant", "--json"]) == 0
    constant = json.loads(capsys.readouterr().out)[0]
    assert constant["status"] == "diverged" and "ran away" in constant["message"]
    assert constant["verdict"] is None
    assert main(["launch", "--preset", "c180", "--law", law, "--engine", "idle", "--json"]) == 0
    idle = json.loads(capsys.readouterr().out)[0]
    assert idle["status"] == "ok" and idle["verdict"] == "not acceptable"
    assert idle["metadata"]["scenario"]["engine"]["kind"] == "IdleController"
    # the starting engine speed is kept (2000 rpm, the preset's)
    assert idle["metadata"]["scenario"]["engine"]["initial_speed"] == constant["metadata"]["scenario"]["engine"]["initial_speed"]
