"""A synthetic 30-launch campaign through file and CLI: every launch found and rated right.

The campaign (judderlab.launches.synth.heating_campaign): 29 launches every 40 s heating
the clutch housing from 60 to 140 degC, then one after a 15 min pause at 100 degC;
judder p2p drawn from 0.3-3.2 m/s^2 at 8.5-13 Hz, slips of 1.2-2.0 s; 16 % grade,
accelerometer offset 0.05 m/s^2 and noise 0.03 m/s^2, pick-up noise, gear ratio 3.9
(gearbox pick-up on a gear wheel, estimated from the locked phases), written as TDMS.

Tolerances (the brief's): amplitude 10 %, frequency 0.5 Hz, rating equal.
Band edges: the analysis reads 1-4 % high on these recordings (measured; noise and the
band-pass's overshoot as judder builds up), so a truth within a few % of a Table 2 edge
could rate one step apart. The campaign therefore draws amplitudes at least 6 % from
every edge (``edge_margin=0.06``; edges: gap midpoints 0.45 ... 3.55 and the index splits
1.25, 2.4 m/s^2), and ratings must then be equal for all 30. The near-edge case is
checked separately: a truth 1 % below an edge rates as the truth or one step worse,
never better (the amplitude errs high, i.e. on the conservative side).
"""

import json

import pytest

from judderlab.cli import main
from judderlab.io import write
from judderlab.launches.campaign import rate_record
from judderlab.launches.synth import (
    LaunchSpec,
    SyntheticSettings,
    heating_campaign,
    rating_edges,
    synthetic_launch_record,
)
from judderlab.vehicle.rating import judder_rating


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    specs = heating_campaign(30, seed=2010, edge_margin=0.06)
    record, truth = synthetic_launch_record(specs, SyntheticSettings(gear_ratio=3.9), seed=11)
    path = write(tmp_path_factory.mktemp("campaign") / "campaign.tdms", record)
    return path, truth


def test_thirty_launches_found_and_rated_as_the_truth(campaign, capsys):
    path, truth = campaign
    capsys.readouterr()
    assert main(["rate", str(path), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == len(truth) == 30
    for row, tr in zip(rows, truth):
        assert row["complete"] is True and row["problem"] is None
        assert row["t_start_s"] == pytest.approx(tr["t_start_s"], abs=0.03)
        assert row["t_lockup_s"] == pytest.approx(tr["t_lockup_s"], abs=0.03)
        assert row["accel_p2p_ms2"] == pytest.approx(tr["p2p_ms2"], rel=0.10)
        assert row["frequency_hz"] == pytest.approx(tr["frequency_hz"], abs=0.5)
        expected = judder_rating(tr["p2p_ms2"])
        assert (row["rating_note"], row["rating_index"], row["verdict"]) == \
            (expected.note, expected.index, expected.verdict), row
        assert row["housing_temp_c"] == pytest.approx(tr["housing_temp_c"], abs=0.1)
        assert row["face_temp_c"] == pytest.approx(2.25 * row["housing_temp_c"])
        assert row["after_cooling"] is tr["after_cooling"]
    # the measured accuracy actually reached (documented in docs/launches.md): within 5 %, 0.05 Hz
    assert max(abs(r["accel_p2p_ms2"] / t["p2p_ms2"] - 1) for r, t in zip(rows, truth)) < 0.05
    assert max(abs(r["frequency_hz"] - t["frequency_hz"]) for r, t in zip(rows, truth)) < 0.05


def test_out_dir_has_rows_version_inputs_and_plots(campaign, tmp_path, capsys):
    path, _truth = campaign
    out = tmp_path / "rate-out"
    assert main(["rate", str(path), "--out", str(out), "--calibration", "2.1"]) == 0
    info = json.loads((out / "launches.json").read_text())
    from judderlab import __version__

    assert info["judderlab"] == __version__
    assert info["inputs"][0]["path"] == str(path) and len(info["inputs"][0]["sha256"]) == 64
    assert info["settings"]["calibration"] == 2.1
    assert info["recordings"][0]["gear_ratio"] == pytest.approx(3.9, rel=1e-3)
    assert len(info["launches"]) == 30
    assert all(r["face_temp_c"] == pytest.approx(2.1 * r["housing_temp_c"]) for r in info["launches"])
    lines = (out / "launches.csv").read_text().splitlines()
    assert len(lines) == 31 and lines[0].startswith("file,number,t_start_s,t_lockup_s")
    for png in ("amplitude_vs_temperature.png", "worst_launch_campaign.png"):
        data = (out / "plots" / png).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


@pytest.mark.parametrize("edge", rating_edges())
def test_truth_just_below_an_edge_rates_same_or_one_worse(edge):
    record, truth = synthetic_launch_record([LaunchSpec(t_start_s=5.0, p2p_ms2=0.99 * edge, frequency_hz=10.5)],
                                            seed=5)
    x = rate_record(record).launches[0]
    true_rating, upper = judder_rating(truth[0]["p2p_ms2"]), judder_rating(1.001 * edge)
    assert x.rating_index in (true_rating.index, upper.index)
    assert x.accel_p2p_ms2 == pytest.approx(truth[0]["p2p_ms2"], rel=0.05)
