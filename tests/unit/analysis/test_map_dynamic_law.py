"""``judderlab map`` on the bench with a LuGre facing (the batch kernel's dynamic-law scheme).

Reference: the linear analysis of every map point, which for a LuGre law uses the
slope of its steady-state (Stribeck) curve at the bench's sliding speed. The bristles
relax at sigma0 v / g ~ 1e4 1/s, far above the 8.5 Hz bar mode, so the simulated
growth must follow that quasi-static slope: mu_S - mu_C = 0.03 and v_s = 6 m/s give
dmu/dv = -0.0043 s/m at v = r_m w_m = 4.4 m/s, i.e. a friction damping of about
-0.06 (1000 N) to -0.11 (2000 N) N m s/rad against machine dampings of 0.02-0.3.
"""

from __future__ import annotations

import json

import pytest

from judderlab.cli import main
from judderlab.errors import ModelError
from judderlab.friction.dynamic import DahlFriction, LuGreFriction
from judderlab.friction.materials import parse_law

LAW = "lugre(sigma0=1e3, coulomb=0.40, static=0.43, stribeck_velocity=6.0)"


def test_lugre_bench_map_runs_through_the_cli_and_agrees_with_the_linear_analysis(capsys):
    args = ["map", "--preset", "bench", "--law", LAW, "--x", "damping=0.02:0.3:8", "--y", "force=1000:2000:3",
            "--json"]
    assert main(args) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["points"] == 24 and rec["status_counts"] == {"ok": 24}
    # both verdicts occur (the boundary crosses the map) and the simulation agrees with
    # the linear analysis point by point (observed: all 24; one point near the boundary
    # may fall either way at the simulation's finite window)
    assert 0 < rec["unstable_sim"] < 24
    assert rec["verdict_agreement"] >= 23 / 24


def test_lugre_axes_replace_the_slope_axis(capsys):
    assert main(["map", "--preset", "bench", "--law", LAW, "--x", "sigma0=500:2000:2", "--y", "damping=0.02:0.3:2",
                 "--json", "--no-linear"]) == 0
    assert json.loads(capsys.readouterr().out)["x"]["path"] == "clutch.friction.sigma0"
    assert main(["map", "--preset", "bench", "--law", LAW, "--x", "slope=-0.01:0.01:2", "--y",
                 "damping=0.02:0.3:2"]) == 2


def test_dynamic_laws_in_the_law_text_form():
    law = parse_law('lugre(sigma0=1e5, sigma1="316.2 s/m", coulomb=1.0, static=1.5, stribeck_velocity="1 mm/s")')
    assert law == LuGreFriction(1e5, 316.2, 0.0, 1.0, 1.5, 1e-3)
    assert parse_law("dahl(500, 0.35)") == DahlFriction(500.0, 0.35, 1.0)
    with pytest.raises(ModelError, match="stribeck_velocity"):
        parse_law("lugre(sigma0=1e5, coulomb=1.0, static=1.5)")
