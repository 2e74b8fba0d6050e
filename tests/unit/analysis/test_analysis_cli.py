"""``judderlab stability`` and ``judderlab map``, called in-process through judderlab.cli.main."""

from __future__ import annotations

import csv
import json

import pytest

from judderlab.cli import main


def test_stability_bench_json_gives_the_closed_form(capsys):
    assert main(["stability", "--preset", "bench", "--law", "linear(mu0=0.5, slope=-0.003)", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    factor = 2 * 1800.0 * 0.0845**2  # i F_n r_m^2 of the thesis bench
    assert rec["critical_slope_s_per_m"] == pytest.approx(-0.033 / factor, rel=1e-6)
    assert rec["margin_Nms"] == pytest.approx(0.033 - 0.003 * factor, rel=1e-6)
    assert rec["stable"] is False
    assert rec["modes"][0]["frequency_hz"] == pytest.approx(8.507, abs=1e-3)
    assert rec["judderlab"] and rec["source"] == "preset bench"


def test_stability_table_and_help(capsys):
    assert main(["stability"]) == 0
    out = capsys.readouterr().out
    assert "critical gradient" in out and "stability margin" in out and "8.507" in out
    assert main(["stability", "--help"]) == 0
    assert "judderlab stability --preset bench" in capsys.readouterr().out


def test_stability_bad_input_is_exit_2(capsys, tmp_path):
    assert main(["stability", "--law", "linear(mu0=0.5, slope=oops)"]) == 2
    assert "error:" in capsys.readouterr().err
    assert main(["stability", "--clutch", "nope"]) == 2
    assert "nope" in capsys.readouterr().err


@pytest.mark.parametrize("axis", ["gradient", "slope"])  # the glossary's word and its alias
def test_map_writes_csv_json_png_and_matches_linear_verdicts(capsys, tmp_path, axis):
    out = tmp_path / "map"
    argv = ["map", "--preset", "bench", "--x", "damping=0.02:0.3:4", "--y", f"{axis}=-0.015:0.01:5",
            "--out", str(out), "--json"]
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["points"] == 20
    assert summary["y"]["name"] == axis and summary["y"]["path"] == "clutch.friction.gradient"
    # away from the boundary, the simulated and linear verdicts agree on every point of
    # this coarse grid (no grid point lies within 5 % of the boundary)
    assert summary["verdict_agreement"] == 1.0
    for name in ("map.csv", "map.json", "map.png", "map_amplitude.png"):
        assert (out / name).stat().st_size > 0
    lines = (out / "map.csv").read_text().splitlines()
    assert lines[0].startswith("# judderlab")
    assert lines[1].startswith(f"damping,{axis},")  # the axes under the names given
    rows = list(csv.DictReader(lines[1:]))
    assert len(rows) == 20 and {"damping", axis, "growth_sim_per_s", "growth_linear_per_s"} <= set(rows[0])
    # the linear growth is -(C + i F r^2 mu') / (2 J) on the bench
    for r in rows:
        c, s = float(r["damping"]), float(r[axis])
        expected = -(c + 2 * 1800.0 * 0.0845**2 * s) / (2 * 0.035)
        assert float(r["growth_linear_per_s"]) == pytest.approx(expected, rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("axis, match", [
    ("damping=0.1:0.2", "NAME=START:STOP:COUNT"),
    ("warp=0:1:3", "unknown axis"),
    ("damping=0.1:0.2:1", "at least 2"),
])
def test_map_bad_axis_is_exit_2(capsys, axis, match):
    assert main(["map", "--x", axis, "--y", "gradient=-0.01:0.01:3"]) == 2
    assert match in capsys.readouterr().err


def test_stability_of_a_model_file(capsys):
    # examples/judder_bench.toml: the bench with C = 0.066 N m s/rad, 1800 N, mu = 0.5 - 0.003 v
    assert main(["stability", "examples/judder_bench.toml", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["source"] == "examples/judder_bench.toml"
    assert rec["critical_slope_s_per_m"] == pytest.approx(-0.066 / (2 * 1800.0 * 0.0845**2), rel=1e-6)
    assert main(["stability", "examples/judder_bench.toml", "--preset", "bench"]) == 2
    assert "not both" in capsys.readouterr().err
    # no oscillating mode: JSON stays valid (no -Infinity)
    assert main(["stability", "examples/three_clutches.toml", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["critical_slope_s_per_m"] is None and rec["growth_rate_per_s"] is None and rec["message"]


def test_pca_groups_bench_and_simulation_per_material(capsys, tmp_path):
    # bench "measurements": the virtual bench's own R at 500 rpm plus a small offset per
    # row (0.01 N m s/rad, a tenth of the threshold); the PCA must then put each
    # material's bench point nearer its simulation point than any other material's
    # (the thesis's Fig. 64 reading), and write the three files
    import numpy as np

    from judderlab.analysis.pca import virtual_bench_r_values

    sim = virtual_bench_r_values()
    rng = np.random.default_rng(3)
    lines = ["material,condition,R_Nms,source"]
    lines += [f"{v.material},{v.condition},{v.R + rng.uniform(-0.01, 0.01):.6f},bench" for v in sim]
    csv_path = tmp_path / "bench.csv"
    csv_path.write_text("\n".join(lines) + "\n")
    out = tmp_path / "pca-out"
    assert main(["pca", str(csv_path), "--out", str(out), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert abs(sum(rec["explained_variance_ratio"]) - 1) < 1e-12
    scores = {k: np.array(v) for k, v in rec["scores"].items()}
    for m in ("F6", "F8", "F9"):
        own = np.linalg.norm(scores[f"{m} (bench)"] - scores[f"{m} (simulation)"])
        others = min(np.linalg.norm(scores[f"{m} (bench)"] - scores[f"{o} (simulation)"])
                     for o in ("F6", "F8", "F9") if o != m)
        assert own < others, m
    assert {p.name for p in out.iterdir()} == {"pca.json", "scores.csv", "pca.png"}


def test_pca_without_values_is_exit_2(capsys):
    assert main(["pca", "--no-simulation"]) == 2
    assert "no R values" in capsys.readouterr().err
