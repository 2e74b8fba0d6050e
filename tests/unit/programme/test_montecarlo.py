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

JUDDERING = LinearFriction(0.43, -0.0015)  # thesis Fig. 75: strong judder in the C180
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
    # Figs. 74/75: ~5 m/s^2 against well below 0.5 m/s^2; with 30 % damping scatter most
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
