"""Segmentation on hand-built 50 Hz records: constant-torque engagements (disc speed
rising linearly to the motor speed), hold, run-down, pause."""

import numpy as np
import pytest

from judderlab.errors import IdentificationError
from judderlab.identify import segment_engagements

DT, W = 0.02, 157.08


def _engagement(slip=2.0, hold=0.5, torque=100.0, lock=True):
    n = int(round(slip / DT))
    disc = np.linspace(0.0, W, n + 1)[:-1] if lock else np.linspace(0.0, 0.5 * W, n)
    tq = np.full(n, torque)
    tq[:5] = torque * np.arange(1, 6) / 6  # ramp-in
    if lock:
        disc = np.concatenate([disc, np.full(int(hold / DT), W)])
        tq = np.concatenate([tq, np.zeros(int(hold / DT))])
    gap_disc = np.concatenate([np.linspace(disc[-1], 0.0, 50), np.zeros(25)])
    return np.concatenate([disc, gap_disc]), np.concatenate([tq, np.zeros(gap_disc.size)])


def _record(*parts):
    disc = np.concatenate([np.zeros(10)] + [p[0] for p in parts])
    tq = np.concatenate([np.zeros(10)] + [p[1] for p in parts])
    t = np.arange(disc.size) * DT
    return t, np.full(t.size, W), disc, tq


def test_finds_every_engagement_with_times():
    rec = _record(_engagement(), _engagement(slip=1.5), _engagement(slip=3.0))
    seg = segment_engagements(*rec)
    assert len(seg) == 3 and seg.incomplete == ()
    # slip times to one sample, plus one more where the last slipping sample is already
    # within the 1 % sync tolerance (3 s slip: W / 150 = 1.05 rad/s < 1.57): atol = 2 DT
    assert [e.slip_time for e in seg] == pytest.approx([2.0, 1.5, 3.0], abs=2 * DT)
    assert seg.engagements[0].start_time == pytest.approx(10 * DT)


def test_cut_record_is_reported():
    t, wm, wd, tq = _record(_engagement(), _engagement())
    m = 10 + 100 + 25 + 75 + 50  # half-way into the second slip
    seg = segment_engagements(t[:m], wm[:m], wd[:m], tq[:m])
    assert len(seg) == 1
    assert [i.reason for i in seg.incomplete] == ["record ends before lock-up"]
    assert seg.incomplete[0].start_time == pytest.approx(t[10 + 100 + 25 + 75])


def test_opened_before_lock_up_is_reported():
    seg = segment_engagements(*_record(_engagement(), _engagement(lock=False), _engagement()))
    assert len(seg) == 2
    assert [i.reason for i in seg.incomplete] == ["clutch opened before lock-up"]


def test_record_starting_mid_engagement_is_reported():
    t, wm, wd, tq = _record(_engagement(), _engagement())
    s = 10 + 50  # inside the first slip
    seg = segment_engagements(t[s:], wm[s:], wd[s:], tq[s:])
    assert len(seg) == 1
    assert seg.incomplete[0].reason == "record starts during an engagement"


def test_non_finite_samples_are_reported():
    t, wm, wd, tq = _record(_engagement(), _engagement())
    tq = tq.copy()
    tq[10 + 30] = np.nan
    seg = segment_engagements(t, wm, wd, tq)
    assert len(seg) == 1
    assert "non-finite samples" in [i.reason for i in seg.incomplete]


def test_thresholds_are_stated():
    seg = segment_engagements(*_record(_engagement()))
    assert seg.torque_threshold == pytest.approx(10.0)  # 10 % of the 99th percentile of |T|
    assert seg.sync_tolerance == pytest.approx(0.01 * W)


def test_bad_input_raises():
    with pytest.raises(IdentificationError, match="disc_speed"):
        segment_engagements(np.arange(10.0), np.ones(10), np.ones(9), np.ones(10))
    with pytest.raises(IdentificationError, match="threshold"):
        segment_engagements(np.arange(10.0), np.ones(10), np.ones(10), np.zeros(10))


def test_noise_spikes_are_not_closings():
    t, wm, wd, tq = _record(_engagement(), _engagement())
    tq = tq.copy()
    gap = 10 + 100 + 25 + 20  # during the first run-down: slip large, clutch open
    tq[gap] = 50.0
    tq[gap + 10:gap + 12] = 50.0  # two samples: still below min_samples = 3
    seg = segment_engagements(t, wm, wd, tq)
    assert len(seg) == 2 and seg.incomplete == ()
    seg1 = segment_engagements(t, wm, wd, tq, min_samples=1)
    assert [i.reason for i in seg1.incomplete] == ["clutch opened before lock-up"] * 2
