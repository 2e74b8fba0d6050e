"""envelope_growth on synthetic decaying/growing sines with an offset.

For x = c + A exp(sigma t) sin(2 pi f t) sampled at 1 ms, the per-period RMS about the
period mean is A exp(sigma t) / sqrt(2) times (1 + O(sigma / f)), so ln(RMS) has slope
sigma exactly up to the small modulation within a period: rtol 1e-3 (sigma/f <= 0.05
here changes the per-period factor, not its trend).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from judderlab.analysis.timedomain import envelope_growth
from judderlab.errors import ModelError


def test_growth_rate_and_amplitude_of_synthetic_sines():
    t = np.arange(0, 3.0 + 1e-9, 1e-3)
    f = 10.0
    sig = np.array([-0.5, 0.0, 0.3])
    x = 1.7 + 0.2 * np.exp(sig[:, None] * t) * np.sin(2 * math.pi * f * t)
    g, a = envelope_growth(t, x, 1 / f, (0.5, 3.0))
    np.testing.assert_allclose(g, sig, atol=1e-3)
    # amplitude of the last whole period (centre near 2.95 s), within 2 % (sigma * T / 2)
    np.testing.assert_allclose(a, 0.2 * np.exp(sig * 2.95), rtol=0.02)


def test_members_stopped_early_use_their_valid_part_or_report_inf():
    t = np.arange(0, 2.0 + 1e-9, 1e-3)
    x = np.vstack([np.exp(0.4 * t) * np.sin(2 * math.pi * 8 * t)] * 2)
    g, _ = envelope_growth(t, x, 1 / 8, (0.2, 2.0), n_valid=np.array([1200, 300]))
    assert g[0] == pytest.approx(0.4, abs=2e-3)
    assert g[1] == math.inf  # fewer than two whole periods were valid


def test_too_coarse_sampling_is_an_error():
    t = np.arange(0, 1, 0.05)
    with pytest.raises(ModelError, match="fewer than 4 samples"):
        envelope_growth(t, np.sin(t)[None, :], 0.1, (0, 1))


def test_one_period_per_member():
    t = np.arange(0, 3.0 + 1e-9, 1e-3)
    f = np.array([6.0, 13.0])
    sig = np.array([-0.4, 0.25])
    x = 0.5 + np.exp(sig[:, None] * t) * np.sin(2 * math.pi * f[:, None] * t)
    g, _ = envelope_growth(t, x, 1 / f, (0.3, 3.0))
    np.testing.assert_allclose(g, sig, atol=2e-3)  # 1 ms rounding of the 77 ms period: < 0.7 %
