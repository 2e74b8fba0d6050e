"""The shipped thesis materials on the virtual bench (thesis §6.4 Fig. 63, §6.11 Fig. 71).

The findings the published numbers allow (thesis ch. 6): F8 at 60 °C judder-prone; F6 and F9
at 60 °C not; no material judder-prone at 150 °C; F9 after cooling from 250 °C marginal -
below but near 0.10 N m s/rad (inside the 0.05-0.10 N m s/rad damping range of vehicle
drivelines). F6 at 250 °C (a polynomial without published coefficients) and F8 after
cooling (no numbers) cannot be checked and are not shipped.
"""

import pytest

from judderlab.bench import RPM, cases_from_materials, run_bench
from judderlab.friction.materials import shipped_materials


@pytest.fixture(scope="module")
def programme():
    """The default matrix: 3 materials x their conditions x 3 speeds, one batch."""
    return run_bench(cases_from_materials(shipped_materials(), speeds=[200 * RPM, 500 * RPM, 800 * RPM]),
                     traces=False)


def _at(result, material, condition, rpm=500.0):
    return next(c for c in result.cases if (c.material, c.condition, c.speed_rpm) == (material, condition,
                                                                                       pytest.approx(rpm)))


def test_programme_is_one_batch(programme):
    assert len(programme.cases) == 30
    assert programme.metadata["batches"] == [30 * 11]
    assert programme.metadata["kernel_batches"] == 1


def test_f8_at_60c_is_judder_prone(programme):
    c = _at(programme, "F8", "60C")
    assert c.verdict == "judder-prone"
    assert c.R == pytest.approx(0.3342, abs=1e-3)  # -25.7 * (-0.013)
    assert c.escalations == 10 and c.converged  # it needs the last level, 0.363 N m s/rad


@pytest.mark.parametrize("material", ["F6", "F9"])
def test_f6_and_f9_at_60c_are_not(programme, material):
    c = _at(programme, material, "60C")
    assert c.verdict == "low judder sensitivity" and not c.marginal


def test_no_material_is_judder_prone_at_150c(programme):
    at150 = [c for c in programme.cases if c.condition == "150C"]
    assert {c.material for c in at150} == {"F6", "F8", "F9"}
    assert all(c.verdict == "low judder sensitivity" and c.R < 0 for c in at150)


def test_f9_after_cooling_from_250c_is_marginal(programme):
    c = _at(programme, "F9", "after-cooling-250C")
    assert 0.05 <= c.R < 0.10
    assert c.verdict == "low judder sensitivity" and c.marginal
    assert c.margin == pytest.approx(0.10 - 0.0771, abs=1e-3)


def test_every_case_follows_the_linear_prediction(programme):
    for c in programme.cases:
        assert c.converged, (c.material, c.condition, c.speed_rpm)
        assert abs(c.R - c.R_lin) <= max(0.02 * abs(c.R_lin), 0.002)  # issue 3 tolerance
