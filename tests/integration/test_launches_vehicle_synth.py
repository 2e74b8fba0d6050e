"""vehicle-synth -> rate: the C180 launch model's campaign recovered from its recording.

The truth is the vehicle model's own clean acceleration (judderlab.vehicle.launch), its
lock-up (the clutch's last stick) and the slip-phase metrics from clutch take-up
(``p2p_slip_ms2``, see judderlab.launches.vehicle_synth._slip_phase_metrics). Material
F6 (shipped): four heating launches 60 -> 140 degC housing (positive gradients, no
self-excited judder: the take-up ring-down, ~1.1 m/s^2), one after 15 min of cooling
(after-cooling-250C, mu' = -0.003 s/m: stick-slip judder, ~12.7 m/s^2).

Tolerances: amplitude 10 % and frequency 0.5 Hz (the brief's); rating equal unless the
truth lies within 5 % of a Table 2 edge (then either neighbour; see
test_launches_campaign.py); start 30 ms (take-up on the clean gearbox speed vs the
detector's last at-rest sample with pick-up noise); lock-up 0.1 s (the detector waits
for the slip averaged over 0.2 s to settle within 2 rad/s while the damper springs still
ring after the last stick: measured 25-85 ms late).
"""

import json

import pytest

from judderlab.cli import main
from judderlab.launches.synth import rating_edges
from judderlab.vehicle.rating import judder_rating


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
        assert row["accel_p2p_ms2"] == pytest.approx(tr["p2p_slip_ms2"], rel=0.10)
        assert row["frequency_hz"] == pytest.approx(tr["frequency_slip_hz"], abs=0.5)
        expected = judder_rating(tr["p2p_slip_ms2"])
        if all(abs(tr["p2p_slip_ms2"] - e) > 0.05 * e for e in edges):
            assert row["rating_index"] == expected.index and row["verdict"] == expected.verdict
        assert row["after_cooling"] is tr["after_cooling"]
        # the housing temperature is constant over a launch: median of 0.1 K noise, x 2.25
        assert row["face_temp_c"] == pytest.approx(tr["face_temp_c"], abs=0.1)
    assert rows[-1]["verdict"] == "not acceptable"
    assert all(r["verdict"] == "acceptable" for r in rows[:-1])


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
