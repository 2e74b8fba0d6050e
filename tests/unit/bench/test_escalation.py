"""The bench's damping escalation and the definition of divergence (thesis §5.2, §5.4)."""

import numpy as np
import pytest

from judderlab.bench import DampingEscalation, choose_levels, engagement_diverged
from judderlab.errors import ModelError


def test_thesis_levels():
    levels = DampingEscalation().levels
    assert len(levels) == 11
    np.testing.assert_allclose(levels, 0.033 * np.arange(1, 12), rtol=0, atol=1e-12)
    assert DampingEscalation().limit == pytest.approx(0.363, abs=1e-12)


@pytest.mark.parametrize("kwargs", [dict(start=-0.1), dict(step=float("nan")), dict(count=0),
                                    dict(count=2.5), dict(step=0.0, count=3)])
def test_bad_escalations(kwargs):
    with pytest.raises(ModelError):
        DampingEscalation(**kwargs)


def test_single_level_may_have_zero_step():
    assert DampingEscalation(start=0.1, step=0.0, count=1).levels == (0.1,)


def test_divergence_criteria():
    assert engagement_diverged(0.01, None) == (False, "")
    assert engagement_diverged(0.0, None) == (False, "")           # neutral is not growing
    d, why = engagement_diverged(-0.011, None)                     # Fig. 49: growing envelope
    assert d and "grows" in why
    d, why = engagement_diverged(0.2, 0.52)                        # caught the motor
    assert d and "stuck at t = 0.520 s" in why
    d, why = engagement_diverged(float("nan"), None, "diverged")   # engine stopped
    assert d and "diverged" in why
    assert engagement_diverged(float("nan"), None) == (False, "")  # not measurable is not divergence


def test_choose_levels_takes_the_first_converged_level():
    diverged = np.array([
        [False, False, False],  # converges at once
        [True, True, False],    # two escalations
        [True, True, True],     # did not converge at the design limit
        [True, False, True],    # first converged level wins, as on the bench
    ])
    level, converged = choose_levels(diverged)
    assert level.tolist() == [0, 2, 2, 1]
    assert converged.tolist() == [True, True, False, True]
