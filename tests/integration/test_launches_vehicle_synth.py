"""vehicle-synth -> rate: the C180 launch model's campaign recovered from its recording.

The truth is the vehicle model's own clean acceleration (judderlab.vehicle.launch), its
lock-up (the clutch's last stick) and its judder metrics in the rating window every launch
rating uses (judderlab.vehicle.judder_metrics.rating_window: from the car's motion start to
lock-up - 0.1 s), the window ``rate`` applies to the recording too. Material F6 (shipped):
four heating launches 60 -> 140 degC housing (positive gradients, no self-excited judder),
one after 15 min of cooling (after-cooling-250C, mu' = -0.003 s/m: stick-slip judder).

Tolerances: amplitude 10 % and frequency 0.5 Hz (the brief's); rating equal unless the
truth lies within 5 % of a Table 2 edge (then either neighbour; see
test_launches_campaign.py); start (the detector's take-up) 30 ms (take-up on the clean
gearbox speed vs the detector's last at-rest sample with pick-up noise); lock-up 0.1 s
(the detector waits for the slip averaged over 0.2 s to settle within 2 rad/s while the
damper springs still ring after the last stick: measured 25-85 ms late); the measured
window's start 3 ms (the same acceleration threshold on the clean and the noisy trace).
"""

import json
from pathlib import Path

import pytest

import judderlab

from judderlab.cli import main
from judderlab.launches.synth import rating_edges
from judderlab.vehicle.rating import judder_rating

REPO = Path(judderlab.__file__).parents[2]


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    out = tmp_path_factory.mktemp("vsynth") / "f6.mf4"
    assert main(["vehicle-synth", "--launches", "5", "--out", str(out), "--seed", "3"]) == 0
    return out, json.loads(out.with_name("f6.truth.json").read_text())


def test_truth_files_and_provenance(campaign):
    out, info = campaign
    assert out.with_name("f6.truth.csv").read_text().startswith("number,t_start_s,t_lockup_s")
    assert info["inputs"]["material"]["name"] == "F6" and len(info["inputs"]["material"]["sha256"]) == 64
    assert [r["after_cooling"] for r in info["launches"]] == [False] * 4 + [True]
    assert info["launches"][-1]["condition"] == "after-cooling-250C"


def test_rate_recovers_the_vehicle_model_truth(campaign, capsys):
    out, info = campaign
    capsys.readouterr()
    assert main(["rate", str(out), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    truth = info["launches"]
    assert len(rows) == len(truth)
    edges = rating_edges()
    for row, tr in zip(rows, truth):
        assert row["complete"], row["problem"]
        assert row["t_start_s"] == pytest.approx(tr["t_takeup_s"], abs=0.03)
        assert row["t_lockup_s"] == pytest.approx(tr["t_lockup_s"], abs=0.1)
        assert row["accel_p2p_ms2"] == pytest.approx(tr["p2p_ms2"], rel=0.10)
        assert row["frequency_hz"] == pytest.approx(tr["frequency_hz"], abs=0.5)
        assert row["window_rule"] == tr["window_rule"]
        assert row["rating_window_s"][0] == pytest.approx(tr["rating_window_s"][0], abs=0.003)
        expected = judder_rating(tr["p2p_ms2"])
        if all(abs(tr["p2p_ms2"] - e) > 0.05 * e for e in edges):
            assert row["rating_index"] == expected.index and row["verdict"] == expected.verdict
        assert row["after_cooling"] is tr["after_cooling"]
        # the housing temperature is constant over a launch: median of 0.1 K noise, x 2.25
        assert row["face_temp_c"] == pytest.approx(tr["face_temp_c"], abs=0.1)
    assert rows[-1]["verdict"] == "not acceptable"
    assert all(r["verdict"] == "acceptable" for r in rows[:-1])


def test_vehicle_file_and_its_provenance(campaign, tmp_path, capsys):
    # the example vehicle file with its half-shaft damping tripled: every launch's amplitude
    # changes (the judder mode's damping), the truth names the file with its SHA-256
    import hashlib
    import tomllib

    from judderlab.provenance import sha256_of
    from judderlab.units import to_si

    _, nominal = campaign
    example = REPO / "examples" / "vehicles" / "c180_launch.toml"
    text = example.read_text(encoding="utf-8")
    old = next(line for line in text.splitlines() if line.startswith("half_shaft_damping"))
    value = to_si(tomllib.loads(text)["vehicle"]["half_shaft_damping"], "rotational_damping")
    damped = tmp_path / "damped.toml"
    damped.write_text(text.replace(old, f'half_shaft_damping = "{3 * value!r} N*m*s/rad"', 1), encoding="utf-8")
    runs = {}
    for name, extra in (("preset", ["--preset", "c180"]), ("example", ["--vehicle", str(example)]),
                        ("damped", ["--vehicle", str(damped)])):
        # TDMS: only the truth files are read here, and the CSV writer's text took most of the
        # run (the CSV record is written and rated in test_signal_model_campaign below)
        out = tmp_path / f"{name}.tdms"
        assert main(["-q", "vehicle-synth", "--launches", "2", "--seed", "3", "--out", str(out), *extra]) == 0
        runs[name] = json.loads(out.with_name(f"{name}.truth.json").read_text())
    assert runs["damped"]["inputs"]["vehicle"]["path"] == str(damped)
    assert runs["damped"]["inputs"]["vehicle"]["sha256"] == sha256_of(damped) == hashlib.sha256(
        damped.read_bytes()).hexdigest()
    assert runs["preset"]["inputs"]["vehicle"]["preset"] == "c180"
    assert "scenario" in runs["damped"]
    amp = {k: [x["p2p_ms2"] for x in v["launches"]] for k, v in runs.items()}
    # the damping moves every amplitude by far more than the batch kernel's round-off
    for a, b in zip(amp["damped"], amp["example"]):
        assert abs(a - b) > 0.01 * max(a, b), (amp["damped"], amp["example"])


def test_refuses_to_overwrite(campaign, capsys):
    out, _ = campaign
    assert main(["vehicle-synth", "--launches", "2", "--out", str(out)]) == 2
    assert "exists" in capsys.readouterr().err


def test_signal_model_campaign(tmp_path, capsys):
    out = tmp_path / "signal.csv"
    assert main(["vehicle-synth", "--model", "signal", "--launches", "3", "--after-cooling", "0",
                 "--out", str(out), "--json"]) == 0
    truth = json.loads(capsys.readouterr().out)
    assert main(["rate", str(out), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 3
    for r, t in zip(rows, truth):
        assert r["accel_p2p_ms2"] == pytest.approx(t["p2p_ms2"], rel=0.10)
        if all(abs(t["p2p_ms2"] - e) > 0.05 * e for e in rating_edges()):
            assert r["rating_index"] == t["rating_index"]
