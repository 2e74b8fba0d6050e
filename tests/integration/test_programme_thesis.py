"""The thesis-like default programme on the shipped thesis materials, and escalation."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from judderlab.friction.materials import parse_material, shipped_materials
from judderlab.friction.thermal_map import ExtrapolationWarning
from judderlab.programme import default_programme, parse_programme, run_programme

FACTOR = 2 * 1800.0 * 0.0845**2  # i F_n r_m^2 [N m^2]


@pytest.fixture(scope="module")
def results():
    mats = {m.name: m for m in shipped_materials()}
    out = {}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ExtrapolationWarning)
        for name in ("F6", "F8", "F9"):
            out[name] = run_programme(mats[name], default_programme(), engagements=1500)  # 100 per stage
    out["warnings"] = [str(w.message) for w in caught]
    return out


def _share(result, prefix):
    return np.array([s.share_judder_prone for s in result.stages if s.stage.startswith(prefix)])


def test_F8_judders_cold_and_not_hot(results):
    r = results["F8"]
    # 60C: mu' = -0.013 s/m, R_lin = 0.334 N m s/rad (docs/bench.md), far above 0.10 even
    # with 0.001 s/m scatter (0.026 N m s/rad): every engagement judder-prone
    assert np.all(_share(r, "60C") == 1.0)
    assert np.all(_share(r, "150C") == 0.0) and np.all(_share(r, "250C") == 0.0)
    # F8 has no after-cooling numbers: the cold map applies after cooling (docs/programme.md)
    assert np.all(_share(r, "after-cooling") == 1.0)
    assert all(s.after_cooling_share == 0.0 for s in r.stages)


@pytest.mark.parametrize("name", ["F6", "F9"])
def test_after_cooling_from_250C_turns_the_facing_marginal(name, results):
    r = results[name]
    # after cooling from 250 degC mu' = -0.003 s/m: R_lin = 0.077 (marginal, thesis §6.11);
    # with a gradient spread of 0.001 s/m (R spread 0.026) some engagements exceed 0.10:
    # P(R >= 0.10) = P(z >= 0.9) = 0.18, well inside 0.05..0.40 for 100 engagements
    ac = [s for s in r.stages if s.stage.startswith("after-cooling-250C")]
    assert all(s.after_cooling_share == 1.0 for s in ac)
    assert all(0.05 < s.share_judder_prone < 0.40 for s in ac)
    assert all(abs(s.R_median_Nms - FACTOR * 0.003) < 0.01 for s in ac)
    assert np.all(_share(r, "60C") <= 0.02) and np.all(_share(r, "150C") == 0.0)


def test_F6_hot_stages_use_the_150C_law_with_a_warning(results):
    r = results["F6"]
    hot = [s for s in r.stages if s.stage.startswith("250C")]
    assert all(s.clamped == s.engagements and s.conditions == "150C x100" for s in hot)
    assert any(w.startswith("F6: 300 engagement(s)") for w in results["warnings"])
    assert not any(w.startswith("F8") for w in results["warnings"])  # 60..250 degC covered


def test_temperatures_follow_the_stage_targets(results):
    for name in ("F6", "F8", "F9"):
        for s in results[name].stages:
            assert s.target_degC - 5.0 <= s.plate_min_degC and s.plate_max_degC <= s.target_degC + 5.0
    assert results["F6"].metadata["programme_hours"] > 20.0


def test_escalation_gives_the_same_R_for_linear_laws():
    material = parse_material({"name": "hot-judder", "conditions": {
        "60C": {"law": "linear", "mu0": 0.42, "gradient": 0.004},
        "250C": {"law": "linear", "mu0": 0.40, "gradient": -0.006}}})
    stages = [{"speed": "500 rpm", "temperature": f"{t} degC", "engagements": 8} for t in (60, 150, 250)]
    fixed = run_programme(material, parse_programme({"stages": stages, "seed": 3,
                                                     "scatter": {"gradient": 0.001}}))
    escalated = run_programme(material, parse_programme({"stages": stages, "seed": 3, "scatter": {"gradient": 0.001},
                                                         "bench": {"damping": "escalate"}}))
    # R of a linear law does not depend on C_maq (docs/thesis.md, the judder bench); measured at different
    # levels it agrees within the estimator's error at dt = 5 ms (~1e-4 N m s/rad)
    np.testing.assert_allclose(escalated.engagements["R_Nms"], fixed.engagements["R_Nms"], rtol=0, atol=2e-4)
    R = escalated.engagements["R_Nms"]
    level = escalated.engagements["level"]
    assert np.all(level[R < 0.033 - 1e-3] == 1) and np.all(level[R > 0.066 + 1e-3] >= 3)
