"""dyno-synth -> identify -> bench reproduces the source material's R factors (issue 4).

Source: the shipped gregori2010_F8.toml (thesis ch. 6: mu' = -0.013, +0.01, +0.013 s/m).
Tolerance 0.01 Nms (the issue's): R of a linear law is set by the clutch damping
i F_n r_m^2 dmu/dv = 25.7 N*m*s * dmu/dv on the bench (thesis §5.2), so an identification
error of 1e-4 s/m (about one standard error with 10 engagements at 2 % torque noise) moves
R by 0.0026 Nms.
"""

import json

import pytest

from judderlab.cli import main
from judderlab.friction.materials import shipped_material_paths

F8 = next(p for p in shipped_material_paths() if p.stem == "gregori2010_F8")


def _bench(capsys, *materials):
    capsys.readouterr()
    assert main(["bench", *map(str, materials), "--json"]) == 0
    return {r["condition"]: r["R_Nms"] for r in json.loads(capsys.readouterr().out)}


def test_synth_identify_bench_reproduces_r_factors(tmp_path, capsys):
    record = tmp_path / "F8.tdms"
    identified = tmp_path / "F8_identified.toml"
    assert main(["dyno-synth", "--material", str(F8), "--engagements", "10", "--out", str(record),
                 "--seed", "2010"]) == 0
    assert main(["identify", str(record), "--out", str(identified)]) == 0
    source = _bench(capsys, F8)
    again = _bench(capsys, identified)
    assert set(again) == set(source) == {"60C", "150C", "250C"}
    for name in source:
        assert again[name] == pytest.approx(source[name], abs=0.01), name
