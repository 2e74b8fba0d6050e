"""mu(v, T) from a material's conditions, and the after-cooling rule (friction.thermal_map)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from judderlab.errors import ModelError
from judderlab.friction.laws import (
    LinearFriction,
    PolynomialFriction,
    StribeckFriction,
    TableFriction,
)
from judderlab.friction.materials import parse_material, shipped_materials
from judderlab.friction.thermal_map import (
    STATE_MAP,
    ExtrapolationWarning,
    blend_laws,
    condition_temperature,
    facing_states,
    friction_map,
)


def _material(conditions):
    return parse_material({"name": "X", "conditions": conditions})


THREE = _material({
    "60C": {"law": "linear", "mu0": 0.40, "gradient": 0.004},
    "150C": {"law": "linear", "mu0": 0.44, "gradient": 0.0, "temperature": 150},
    "hot_250C": {"law": "polynomial", "coefficients": [0.46, -0.01, 0.001]},
    "after-cooling-250C": {"law": "linear", "mu0": 0.43, "gradient": -0.003, "after_cooling": True},
})


def test_temperatures_from_names_and_fields():
    temps = [condition_temperature(c) for c in THREE.conditions]
    assert temps == [60.0, 150.0, 250.0, 250.0]
    fmap = friction_map(THREE)
    assert fmap.temperatures == (60.0, 150.0, 250.0)
    assert [x for x, _, _ in fmap.after_cooling] == [250.0]


def test_linear_interpolation_of_values_and_slopes():
    fmap = friction_map(THREE)
    v = np.linspace(0.0, 8.0, 17)
    for T in (60.0, 87.5, 105.0, 149.0, 150.0, 200.0, 249.0):
        law, _, clamped = fmap.law_at(T)
        assert not clamped
        # independent check: at each v, the straight line in T through the two neighbouring
        # conditions' values (and, separately, slopes); exact arithmetic up to rounding (1e-12)
        k = 0 if T < 150 else 1
        ta, tb = fmap.temperatures[k], fmap.temperatures[k + 1]
        la, lb = fmap.laws[k], fmap.laws[k + 1]
        w = (T - ta) / (tb - ta)
        np.testing.assert_allclose(law.mu(v), (1 - w) * la.mu(v) + w * lb.mu(v), rtol=0, atol=1e-12)
        np.testing.assert_allclose(law.dmu_dv(v), (1 - w) * la.dmu_dv(v) + w * lb.dmu_dv(v), rtol=0, atol=1e-12)
    assert isinstance(fmap.law_at(100.0)[0], LinearFriction)  # two lines give a line
    assert isinstance(fmap.law_at(200.0)[0], PolynomialFriction)


def test_no_extrapolation_outside_the_range_warns():
    fmap = friction_map(THREE)
    law, name, clamped = fmap.law_at(20.0)
    assert clamped and name == "60C" and law == fmap.laws[0]
    law, name, clamped = fmap.law_at(300.0)
    assert clamped and name == "hot_250C"
    with pytest.warns(ExtrapolationWarning, match="2 temperature"):
        _, _, flags = fmap.laws_at([20.0, 100.0, 300.0])
    assert flags.tolist() == [True, False, True]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fmap.laws_at([60.0, 250.0])  # the range's ends are inside


def test_blend_of_other_laws_is_a_table_exact_at_its_nodes():
    a = StribeckFriction(0.40, 0.46, 0.5)
    b = TableFriction((0.0, 4.0, 12.0), (0.42, 0.40, 0.41))
    law = blend_laws(a, b, 0.25)
    assert isinstance(law, TableFriction)
    v = np.asarray(law.speeds)
    np.testing.assert_allclose(law.mu(v), 0.75 * a.mu(v) + 0.25 * b.mu(v), rtol=0, atol=1e-12)


def test_bad_maps():
    with pytest.raises(ModelError, match="no temperature"):
        friction_map(_material({"warm": {"law": "linear", "mu0": 0.4, "gradient": 0.0}}))
    with pytest.raises(ModelError, match="two temperature conditions at 60"):
        friction_map(_material({"60C": {"law": "linear", "mu0": 0.4, "gradient": 0.0},
                                "cold": {"law": "linear", "mu0": 0.4, "gradient": 0.0, "temperature": 60}}))
    with pytest.raises(ModelError, match="at least one temperature condition"):
        friction_map(_material({"after-cooling-150C": {"law": "linear", "mu0": 0.4, "gradient": 0.0,
                                                       "after_cooling": True}}))


def test_after_cooling_rule():
    X = [150.0, 250.0]
    # fresh facing, hot to 152 (>= 150 - 10), cooled to 95 (< 100), hot to 245, cooled, warm again
    T = np.array([60, 100, 138, 152, 120, 99, 95, 200, 241, 180, 99.9, 100.0, 60])
    applies, level = facing_states(T, X, cooled_below=100.0, stress_margin=10.0)
    assert level.tolist() == [-1, -1, -1, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1]
    assert applies.tolist() == [-1, -1, -1, -1, -1, 0, 0, -1, -1, -1, 1, -1, 1]
    # without after-cooling conditions the map always applies
    a, lv = facing_states(T, [])
    assert (a == STATE_MAP).all() and (lv == STATE_MAP).all()
    # a history can be continued from a stressed state
    a, lv = facing_states([50.0], X, initial=1)
    assert a.tolist() == [1]


def test_shipped_materials_build_maps():
    maps = {m.name: friction_map(m) for m in shipped_materials()}
    assert maps["F6"].temperatures == (60.0, 150.0)  # 250C omitted in the thesis
    assert [x for x, _, _ in maps["F6"].after_cooling] == [150.0, 250.0]
    assert maps["F8"].after_cooling == ()
    assert maps["F8"].temperatures == (60.0, 150.0, 250.0)


def _reference_states(T, X, cooled_below, margin):
    """The rule of the module docstring, engagement by engagement (a plain loop)."""
    level, applies, levels = -1, [], []
    for t in T:
        for k, x in enumerate(X):
            if t >= x - margin and k > level:
                level = k
        levels.append(level)
        applies.append(level if (level >= 0 and t < cooled_below) else -1)
    return applies, levels


def test_facing_states_equal_a_plain_loop_of_the_rule():
    rng = np.random.default_rng(3)
    for _ in range(50):
        # random walks over 20..300 degC, with one to three stress levels
        T = np.clip(np.cumsum(rng.normal(0.0, 40.0, 60)) + 100.0, 20.0, 300.0)
        X = np.sort(rng.choice([150.0, 200.0, 250.0], size=rng.integers(1, 4), replace=False))
        applies, level = facing_states(T, X, cooled_below=100.0, stress_margin=10.0)
        ref_a, ref_l = _reference_states(T, X, 100.0, 10.0)
        assert applies.tolist() == ref_a and level.tolist() == ref_l
