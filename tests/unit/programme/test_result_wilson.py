"""The Wilson interval always contains the observed share (k = 0 and k = n included)."""

from judderlab.programme.result import wilson_interval


def test_interval_contains_the_share_at_the_ends():
    for n in (1, 3, 7, 60, 4000, 123457):
        for k in (0, 1, n // 2, n - 1, n):
            lo, hi = wilson_interval(k, n)
            assert 0.0 <= lo <= k / n <= hi <= 1.0, (k, n, lo, hi)
    # the known closed form at k = n: upper end 1, lower end n / (n + z^2)
    lo, hi = wilson_interval(60, 60)
    assert hi == 1.0 and abs(lo - 60 / (60 + 1.959964**2)) < 1e-12
