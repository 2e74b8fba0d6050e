"""Monte Carlo on the vehicle (programme.montecarlo): shares above the Table 2 bands."""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.errors import ModelError
from judderlab.friction.laws import LinearFriction
from judderlab.programme.montecarlo import LaunchScatter, vehicle_monte_carlo
from judderlab.vehicle.launch import simulate_launch
from judderlab.vehicle.preset import c180
from judderlab.vehicle.rating import TABLE2_MAX

JUDDERING = LinearFriction(0.43, -0.004)   # strong judder in the calibrated C180 (4.8 m/s^2, docs/vehicle.md)
SMOOTH = LinearFriction(0.43, 0.013)       # thesis Fig. 74: no judder


def test_without_scatter_every_launch_is_the_nominal_one():
    nominal = simulate_launch(c180(), JUDDERING, solver="batch")
    r = vehicle_monte_carlo(JUDDERING, 3, scatter=LaunchScatter(0.0, 0.0, ()), chunk_size=2)
    amp = nominal.rating.amplitude_ms2
    # the same network on the same kernel: the same number (1e-12 relative: batch
    # composition may change only the last bits of nothing, being element-wise)
    np.testing.assert_allclose(r.launches["amplitude_ms2"], amp, rtol=1e-12)
    for band in r.bands:  # every launch is above a band or none is
        assert band["share_above"] == (1.0 if amp > band["max_ms2"] else 0.0)


def test_negative_gradient_exceeds_more_bands_than_positive():
    bad = vehicle_monte_carlo(JUDDERING, 12, seed=4, chunk_size=6)
    good = vehicle_monte_carlo(SMOOTH, 12, seed=4, chunk_size=6)
    # ~4.8 m/s^2 against well below 0.5 m/s^2 (Fig. 74's law); with 30 % damping scatter most
    # launches of the negative-gradient law stay above the 2.0 m/s^2 of note 3 (borderline)
    share = {b["max_ms2"]: b["share_above"] for b in bad.bands}
    assert share[2.0] > 0.5
    assert all(b["share_above"] == 0.0 for b in good.bands if b["max_ms2"] >= 1.0)
    assert bad.verdicts["not acceptable"] > good.verdicts["not acceptable"]
    # shares above the bands never increase with the band
    s = [b["share_above"] for b in bad.bands]
    assert all(x >= y for x, y in zip(s, s[1:])) and [b["max_ms2"] for b in bad.bands] == list(TABLE2_MAX)
    assert bad.bands[3]["low95"] <= bad.bands[3]["share_above"] <= bad.bands[3]["high95"]


def test_chunking_never_changes_the_launches():
    a = vehicle_monte_carlo(JUDDERING, 6, seed=9, chunk_size=6)
    b = vehicle_monte_carlo(JUDDERING, 6, seed=9, chunk_size=4)
    # the draws are identical; the launch batch kernel's arithmetic depends on the batch's
    # composition in the last bits (measured 1e-14 relative), so 1e-12 relative here, and
    # the same chunking repeats to the last bit
    np.testing.assert_allclose(a.launches["amplitude_ms2"], b.launches["amplitude_ms2"], rtol=1e-12)
    c = vehicle_monte_carlo(JUDDERING, 6, seed=9, chunk_size=4)
    np.testing.assert_array_equal(b.launches["amplitude_ms2"], c.launches["amplitude_ms2"])
    np.testing.assert_array_equal(a.launches["factor_half_shaft_damping"], b.launches["factor_half_shaft_damping"])
    assert a.metadata["chunks"] == 1 and b.metadata["chunks"] == 2


def test_chunks_pickle_for_remote_workers():
    import pickle

    from judderlab.programme.montecarlo import _LaunchChunk, compute_launch_chunk
    from judderlab.vehicle.launch import LaunchScenario

    chunk = _LaunchChunk(JUDDERING, c180(), LaunchScenario(), None, np.zeros(1), np.zeros(1), ("clamp_load",),
                         np.ones((1, 1)))
    again = pickle.loads(pickle.dumps(chunk))  # what Dask sends to a worker
    assert again.key() == chunk.key()
    np.testing.assert_array_equal(compute_launch_chunk(again)["amplitude_ms2"],
                                  compute_launch_chunk(chunk)["amplitude_ms2"])


def test_bad_scatter():
    with pytest.raises(ModelError, match="no parameter 'colour'"):
        vehicle_monte_carlo(SMOOTH, 2, scatter=LaunchScatter(relative=(("colour", 0.1),)))
    with pytest.raises(ModelError, match="launches"):
        vehicle_monte_carlo(SMOOTH, 0)


def test_cli_launch_mc(tmp_path, capsys):
    import json

    from judderlab.cli import main

    status = main(["launch-mc", "--law", "linear(mu0=0.43, slope=0.013)", "-n", "4", "--chunk-size", "2",
                   "--json", "--out", str(tmp_path / "mc")])
    assert status == 0
    data = json.loads(capsys.readouterr().out)
    assert data["metadata"]["launches"] == 4 and len(data["bands"]) == 8
    assert (tmp_path / "mc" / "launches.csv").read_text().count("\n") == 5
    assert len(list((tmp_path / "mc" / "chunks").glob("*.npz"))) == 2
    assert main(["launch-mc", "-n", "4"]) == 2  # neither a material nor --law
    assert "either MATERIAL.toml" in capsys.readouterr().err


def test_cli_launch_mc_at_a_temperature_of_the_friction_map(capsys):
    import json

    from judderlab.cli import main
    from judderlab.friction.materials import shipped_material_paths

    f8 = next(p for p in shipped_material_paths() if p.name.endswith("F8.toml"))
    assert main(["launch-mc", str(f8), "--temperature", "105degC", "-n", "1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    # halfway between 60C (-0.013 s/m) and 150C (+0.01 s/m): -0.0015 s/m, the thesis's Fig. 75 law
    assert data["metadata"]["law"] == "linear(mu0=0.43, gradient=-0.0015)"
    assert data["metadata"]["condition"] == "60C..150C at 105degC"
    assert main(["launch-mc", str(f8), "-n", "1"]) == 2  # neither --condition nor --temperature


def test_shares_account_for_every_launch():
    # a nominal law between a judder-free one and one that runs the constant-torque engine
    # away, with a wide gradient scatter (sigma 0.01 s/m): some launches are rated, some
    # diverge; none may be left out of the shares
    law = LinearFriction(0.43, -0.004)
    r = vehicle_monte_carlo(law, 12, scatter=LaunchScatter(gradient=0.01), seed=3, chunk_size=6)
    m, n = r.metadata, 12
    diverged = int(np.sum(r.launches["status"] != "ok"))
    rated = int(np.sum(r.launches["rated"]))
    assert diverged > 0 and rated > 0, m["statuses"]  # the case the shares must hold together
    rows = {row["class"]: row for row in r.shares}
    assert rows["diverged"]["launches"] == m["diverged"] == diverged
    assert rows["unrated"]["launches"] == m["unrated"] == n - rated - diverged
    assert m["rated"] + m["diverged"] + m["unrated"] == m["launches"] == n
    assert sum(row["launches"] for row in r.shares) == n  # counts: exactly n
    assert sum(row["share"] for row in r.shares) == pytest.approx(1.0, abs=1e-12)  # n floats of k/n
    for row in r.shares[:-2]:  # each note's launches are the rated launches at that note
        assert row["launches"] == int(np.sum(r.launches["rated"] & (r.launches["note"] == row["note"])))
    for band in r.bands:  # the upper bound counts every launch not rated as above
        assert band["share_above_upper"] == pytest.approx((band["above"] + n - rated) / n, abs=1e-15)
    assert all(np.isnan(r.launches["rating_window_start_s"][r.launches["status"] != "ok"]))
    assert m["window_rule"].startswith("from the car's motion start")


def test_partition_counts_unrated_launches_apart():
    from judderlab.programme.montecarlo import _partition_rows

    note = np.array([1.0, 4.5, np.nan, np.nan, 2.5])
    diverged = np.array([False, False, True, False, False])
    unrated = np.array([False, False, False, True, False])
    rows = {row["class"]: row["launches"] for row in _partition_rows(note, diverged, unrated)}
    assert rows == {"note 1": 1, "note 1.5": 0, "note 2": 0, "note 2.5": 1, "note 3": 0, "note 3.5": 0,
                    "note 4": 0, "note 4.5": 1, "diverged": 1, "unrated": 1}


def test_cli_launch_mc_prints_and_writes_every_share(tmp_path, capsys):
    import json

    from judderlab.cli import main

    # mu' = -0.013 s/m (F8 at 60 degC) runs the constant-torque engine away in every launch
    argv = ["launch-mc", "--law", "linear(mu0=0.43, slope=-0.013)", "-n", "3", "--chunk-size", "3"]
    assert main(argv + ["--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    shares = {row["class"]: row for row in data["shares"]}
    assert shares["diverged"]["launches"] == data["metadata"]["diverged"] == 3
    assert shares["diverged"]["share"] == 1.0
    assert sum(row["launches"] for row in data["shares"]) == data["metadata"]["launches"] == 3
    assert main(argv) == 0
    assert "launches: 3 = 0 rated + 3 diverged (100.0 %) + 0 unrated (0.0 %)" in capsys.readouterr().out
    # --fail-on-judder: a diverged launch is never counted as acceptable
    assert main(argv + ["--fail-on-judder"]) == 1
    assert "3 of 3 launches diverged" in capsys.readouterr().err


def test_cli_launch_mc_with_a_vehicle_file(tmp_path, capsys):
    import json
    from pathlib import Path

    import judderlab
    from judderlab.cli import main
    from judderlab.provenance import sha256_of

    example = Path(judderlab.__file__).parents[2] / "examples" / "vehicles" / "c180_launch.toml"
    argv = ["launch-mc", "--law", "linear(mu0=0.43, slope=0.013)", "-n", "2", "--json"]
    assert main(argv + ["--vehicle", str(example), "--out", str(tmp_path / "mc")]) == 0
    data = json.loads(capsys.readouterr().out)
    from judderlab.vehicle.preset import load_vehicle

    assert data["metadata"]["vehicle"] == load_vehicle(example).name
    assert data["metadata"]["vehicle_input"]["path"] == str(example)
    assert {"kind": "vehicle", "path": str(example), "sha256": sha256_of(example)} in data["metadata"]["inputs"]
    run = json.loads((tmp_path / "mc" / "run.json").read_text())
    assert run["vehicle_input"]["sha256"] == sha256_of(example)
    assert main(argv + ["--preset", "c180"]) == 0
    assert json.loads(capsys.readouterr().out)["metadata"]["vehicle_input"]["preset"] == "c180"
