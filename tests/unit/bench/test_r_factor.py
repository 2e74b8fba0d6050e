"""R factor (Eq. 5.8), its linearised prediction and the verdict (thesis §5.2)."""

import math

import numpy as np
import pytest

from judderlab.bench import BenchParameters, clutch_damping_factor
from judderlab.bench.r_factor import R_THRESHOLD, r_factor, r_factor_linearised, verdict


def test_r_is_the_damping_the_clutch_removes():
    # coupled damping below the free one: the clutch removed damping, R > 0
    assert r_factor(0.066 - 0.0771, 0.066) == pytest.approx(0.0771, abs=1e-15)
    assert r_factor(0.3, 0.2) == pytest.approx(-0.1, abs=1e-15)
    np.testing.assert_allclose(r_factor([0.1, 0.2], [0.2, 0.2]), [0.1, 0.0], atol=1e-15)


def test_linearised_r_of_the_thesis_bench():
    # i F_n r_m^2 = 2 * 1800 N * (0.0845 m)^2 = 25.7049 N m^2 (docs/thesis.md, the judder bench)
    assert clutch_damping_factor(BenchParameters()) == pytest.approx(25.7049, rel=1e-12)
    # mu = 0.50 - 0.003 v: R_lin = 0.0771 N m s/rad, between 0.066 (diverges) and 0.231
    assert r_factor_linearised(-0.003, 1800.0, 0.0845, 2) == pytest.approx(0.0771147, rel=1e-6)
    assert r_factor_linearised(0.01, 1800.0, 0.0845) == pytest.approx(-0.257049, rel=1e-6)
    np.testing.assert_allclose(r_factor_linearised(np.array([-0.013, 0.0]), 1800.0, 0.0845),
                               [0.3341637, 0.0], rtol=1e-6)


@pytest.mark.parametrize("R, text, marginal", [
    (-0.2, "low judder sensitivity", False),
    (0.0, "low judder sensitivity", False),
    (0.049, "low judder sensitivity", False),
    (0.05, "low judder sensitivity", True),     # inside the vehicle damping range 0.05-0.10
    (0.0771, "low judder sensitivity", True),   # F9 after cooling from 250 C, thesis "marginal"
    (0.10, "judder-prone", False),              # R >= 0.10: may excite a driveline
    (0.334, "judder-prone", False),
])
def test_verdict(R, text, marginal):
    v, margin, m = verdict(R)
    assert v == text
    assert margin == pytest.approx(R_THRESHOLD - R, abs=1e-15)
    assert m is marginal


def test_verdict_of_a_missing_r():
    v, margin, m = verdict(float("nan"))
    assert v == "not measurable"
    assert math.isnan(margin)
    assert m is False


def test_verdict_with_another_threshold():
    assert verdict(0.12, threshold=0.15)[0] == "low judder sensitivity"
