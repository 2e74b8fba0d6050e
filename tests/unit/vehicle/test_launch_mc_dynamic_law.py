"""``judderlab launch-mc`` with a LuGre facing: the launches run on the batch kernel.

The law's per-launch scatter shifts both LuGre levels and its viscous term (exact for
its steady state, as for Stribeck); a LuGre facing with a gently falling steady state
(dmu/dv about -0.004 s/m at the launch's slip) on the calibrated C180 rates like a
smooth launch: every launch rated, none diverged.
"""

from __future__ import annotations

import json

import pytest

from judderlab.cli import main
from judderlab.errors import ModelError
from judderlab.friction.dynamic import DahlFriction, LuGreFriction
from judderlab.programme.schedule import scatter_law


def test_launch_mc_runs_a_lugre_law(capsys):
    law = "lugre(sigma0=1e3, sigma2=0.01, coulomb=0.40, static=0.43, stribeck_velocity=6.0)"
    assert main(["launch-mc", "--law", law, "-n", "4", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    shares = {s["class"]: s["launches"] for s in rec["shares"]}
    assert shares["diverged"] == 0 and shares["unrated"] == 0
    assert sum(shares.values()) == 4


def test_scatter_of_dynamic_laws():
    law = LuGreFriction(1e3, 0.0, 0.01, 0.40, 0.43, 6.0)
    s = scatter_law(law, 0.02, -0.004)
    assert (s.coulomb, s.static, s.sigma2) == pytest.approx((0.42, 0.45, 0.006))
    with pytest.raises(ModelError, match="sigma2"):
        scatter_law(law, 0.0, -0.02)
    assert scatter_law(DahlFriction(500.0, 0.35), 0.01, 0.0).coulomb == pytest.approx(0.36)
    with pytest.raises(ModelError, match="Coulomb"):
        scatter_law(DahlFriction(500.0, 0.35), 0.0, 0.001)
