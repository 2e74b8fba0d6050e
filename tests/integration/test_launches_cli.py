"""judderlab rate on damaged recordings: clear reports, the rest still rated; bad input exits 2."""

import json

import pytest

from judderlab.cli import main
from judderlab.io import write
from judderlab.launches.synth import (
    LaunchSpec,
    cut_record,
    drop_channel,
    remove_span,
    synthetic_launch_record,
)

# the thesis's reported vehicle launches (thesis ch. 8) on launches 1, 3, 5
AMPLITUDES = [2.5, 1.2, 1.5, 0.9, 0.4, 2.0]


@pytest.fixture(scope="module")
def damaged(tmp_path_factory):
    specs = [LaunchSpec(t_start_s=5.0 + 40.0 * k, p2p_ms2=a, frequency_hz=9.5 + 0.5 * k,
                        housing_temp_c=100.0 + 8 * k, slip_s=1.5, phase=float(k)) for k, a in enumerate(AMPLITUDES)]
    record, truth = synthetic_launch_record(specs, seed=4)
    record = drop_channel(record, "longitudinal_acceleration", truth[1]["t_start_s"] + 0.4,
                          truth[1]["t_start_s"] + 0.6)                                   # launch 2
    record = remove_span(record, truth[3]["t_start_s"] + 0.7, truth[3]["t_start_s"] + 0.9)  # launch 4
    record = cut_record(record, truth[5]["t_start_s"] + 0.9)                               # launch 6
    folder = tmp_path_factory.mktemp("damaged")
    return write(folder / "damaged.csv", record), truth


def test_damaged_recording_reports_and_rates_the_rest(damaged, capsys):
    path, _truth = damaged
    capsys.readouterr()
    assert main(["rate", str(path), "--json"]) == 0
    captured = capsys.readouterr()
    rows = json.loads(captured.out)
    assert [r["number"] for r in rows] == [1, 2, 3, 4, 5, 6]
    assert [r["complete"] for r in rows] == [True, False, True, False, True, False]
    assert [r["rated"] for r in rows] == [True, False, True, False, True, False]
    assert [r["kind"] for r in rows] == ["complete", "dropped channel", "complete", "gap", "complete", "cut at end"]
    assert "longitudinal_acceleration without data" in rows[1]["problem"]
    assert "gap in time of 0.2" in rows[3]["problem"]
    assert "ends during slip" in rows[5]["problem"]
    for k in (1, 3, 5):
        assert rows[k]["accel_p2p_ms2"] is None and rows[k]["verdict"] == "not rated"
        assert f"launch {k + 1}:" in captured.err
    # the rest rated, the thesis's launches as the thesis judged them
    assert [rows[k]["verdict"] for k in (0, 2, 4)] == ["not acceptable", "borderline", "acceptable"]
    for k in (0, 2, 4):
        assert rows[k]["accel_p2p_ms2"] == pytest.approx(AMPLITUDES[k], rel=0.05)
        assert rows[k]["problem"] is None


def test_table_output_names_the_problems(damaged, capsys):
    path, _ = damaged
    capsys.readouterr()
    assert main(["rate", str(path)]) == 0
    out = capsys.readouterr().out
    assert "6 launches, 3 rated" in out
    assert "not acceptable" in out and "borderline" in out


def test_channel_map_settings_and_mode(damaged, tmp_path, capsys):
    path, _ = damaged
    map_file = tmp_path / "c180.toml"
    map_file.write_text("[launch]\ngear_ratio = 1.0\ncalibration = 2.0\n", encoding="utf-8")
    capsys.readouterr()
    assert main(["rate", str(path), "--channel-map", str(map_file), "--mode", "10.5 Hz", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows[0]["face_temp_c"] == pytest.approx(2.0 * rows[0]["housing_temp_c"])
    assert rows[0]["band_hz"][0] == pytest.approx(10.5 / 2 ** 0.5)
    assert rows[0]["verdict"] == "not acceptable"


def test_missing_channel_exits_2(tmp_path, capsys):
    path = tmp_path / "no_accel.csv"
    path.write_text("time,engine_speed,gearbox_speed,housing_temperature\n0,80,0,60\n0.001,80,0,60\n",
                    encoding="utf-8")
    assert main(["rate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "error:" in err and "no_accel.csv" in err and "longitudinal_acceleration" in err


@pytest.mark.parametrize("args, match", [
    (["--calibration", "-1"], "--calibration"),
    (["--gear-ratio", "0"], "--gear-ratio"),
    (["--mode", "11 rpm"], "--mode"),
])
def test_bad_options_exit_2(damaged, args, match, capsys):
    path, _ = damaged
    assert main(["rate", str(path), *args]) == 2
    assert match in capsys.readouterr().err


def test_out_refuses_an_input(damaged, capsys):
    path, _ = damaged
    assert main(["rate", str(path), "--out", str(path)]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_cooling_options_and_map_precedence(tmp_path, capsys):
    """--cooling-pause / --cooling-drop win over the map's [launch], which wins over the defaults."""
    from judderlab.launches.synth import LaunchSpec, synthetic_launch_record

    specs = [LaunchSpec(t_start_s=5.0, p2p_ms2=1.0, housing_temp_c=140.0),
             LaunchSpec(t_start_s=5.0 + 7.5 + 300.0, p2p_ms2=1.0, housing_temp_c=120.0)]  # 5 min, 20 K
    path = write(tmp_path / "two.tdms", synthetic_launch_record(specs, seed=1)[0])

    def after(*args):
        capsys.readouterr()
        assert main(["rate", str(path), "--json", *args]) == 0
        return [r["after_cooling"] for r in json.loads(capsys.readouterr().out)]

    assert after() == [False, False]                       # default: 10 min
    assert after("--cooling-pause", "4 min") == [False, True]
    assert after("--cooling-pause", "4 min", "--cooling-drop", "25") == [False, False]
    map_file = tmp_path / "map.toml"
    map_file.write_text("[launch]\ncooling_pause_s = 240\n", encoding="utf-8")
    assert after("--channel-map", str(map_file)) == [False, True]
    assert after("--channel-map", str(map_file), "--cooling-pause", "6 min") == [False, False]


def test_an_unreadable_recording_does_not_cost_the_others_their_results(damaged, tmp_path, capsys):
    # a batch of two: the damaged-but-readable recording is rated and written, the garbage
    # one is named on stderr, and the exit status is 2 (bad input) after the work is kept
    path, _ = damaged
    garbage = tmp_path / "garbage.tdms"
    garbage.write_bytes(b"\x00not a tdms file" * 64)
    out = tmp_path / "out"
    assert main(["rate", str(path), str(garbage), "--out", str(out), "--json"]) == 2
    captured = capsys.readouterr()
    rows = json.loads(captured.out)
    assert rows and all(r["file"] == str(path) for r in rows)
    assert "garbage.tdms" in captured.err and "1 of 2 recordings could not be read" in captured.err
    info = json.loads((out / "launches.json").read_text())
    assert [i["path"] for i in info["inputs"]] == [str(path)]
