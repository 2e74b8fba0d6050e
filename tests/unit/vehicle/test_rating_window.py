"""The rating window every launch rating uses (judder_metrics.rating_window): its ends on
constructed traces whose motion start and lock-up are known to the sample.

A trace: the car held on a 16 % grade (raw accelerometer reading gravity + offset) from
take-up at 0.5 s, a step to the launch acceleration at the motion start 0.62 s, a 10 Hz
judder of known amplitude during slip, lock-up at 2.5 s. Times are asserted to one
sample (1 ms, ``abs=1e-9`` beyond it: the window ends are sample times or given times).
"""

import math

import numpy as np
import pytest

from judderlab.vehicle.judder_metrics import (
    RATING_LOCKUP_MARGIN_S,
    RATING_MOTION_ACCEL,
    RATING_WINDOW_RULE,
    judder_metrics,
    rated_judder_metrics,
    rating_window,
    takeup_time,
)

FS = 1000.0
REST = 9.80665 * math.sin(math.atan(0.16)) + 0.05  # gravity on 16 % + offset [m/s^2]
TAKEUP, MOTION, LOCKUP = 0.5, 0.62, 2.5


def _trace(p2p=1.0, launch_accel=2.0, noise=0.0, seed=0):
    t = np.arange(0.0, 4.0, 1.0 / FS)
    moving = t >= MOTION
    slip = moving & (t < LOCKUP)
    a = REST + np.where(moving, launch_accel, 0.0) + np.where(slip, p2p / 2 * np.sin(2 * np.pi * 10 * (t - MOTION)), 0.0)
    gearbox = np.where(t > TAKEUP, 40.0 * (t - TAKEUP), 0.0)
    return t, a + np.random.default_rng(seed).normal(0.0, noise, t.size), gearbox


def test_window_from_motion_start_to_lockup_less_the_margin():
    t, a, gearbox = _trace()
    assert takeup_time(t, gearbox) == pytest.approx(0.512, abs=1e-9)  # last sample <= 0.5 rad/s (40 rad/s^2)
    w = rating_window(t, a, takeup_s=takeup_time(t, gearbox), lockup_s=LOCKUP)
    assert w.motion_s == pytest.approx(MOTION, abs=1e-9) and w.start_s == w.motion_s
    assert w.end_s == pytest.approx(LOCKUP - RATING_LOCKUP_MARGIN_S, abs=1e-12)
    assert w.rest_ms2 == pytest.approx(REST, abs=1e-12)
    assert w.rule == RATING_WINDOW_RULE


def test_noise_moves_the_start_by_at_most_a_sample():
    # 0.03 m/s^2 noise: the threshold 0.3 m/s^2 is 10 sigma, never crossed at rest
    t, a, gearbox = _trace(noise=0.03, seed=5)
    w = rating_window(t, a, takeup_s=takeup_time(t, gearbox), lockup_s=LOCKUP)
    assert w.motion_s == pytest.approx(MOTION, abs=1.0 / FS + 1e-9)


def test_a_slow_rise_starts_where_it_passes_the_threshold():
    # the acceleration ramps up from the motion start at 10 m/s^3: 0.3 m/s^2 after 30 ms
    t, a, gearbox = _trace(launch_accel=0.0, p2p=0.0)
    a = a + np.clip(t - MOTION, 0.0, None) * 10.0
    w = rating_window(t, a, takeup_s=TAKEUP, lockup_s=LOCKUP)
    assert w.start_s == pytest.approx(MOTION + RATING_MOTION_ACCEL / 10.0 + 1.0 / FS, abs=1.0 / FS + 1e-9)


def test_fallbacks_are_stated_in_the_rule():
    t, a, _ = _trace()
    moving = rating_window(t, a, takeup_s=TAKEUP, lockup_s=LOCKUP, moving_at_start=True)
    assert moving.start_s == TAKEUP and moving.motion_s is None and "car moving" in moving.rule
    flat = rating_window(t, np.full_like(t, REST), takeup_s=TAKEUP, lockup_s=LOCKUP)
    assert flat.start_s == TAKEUP and "never left its take-up level" in flat.rule
    open_end = rating_window(t, a, takeup_s=TAKEUP, lockup_s=None)
    assert open_end.end_s == t[-1] and "no lock-up" in open_end.rule


def test_the_step_at_motion_start_stays_out_of_the_amplitude():
    # no judder, only the 2 m/s^2 step at motion start: from take-up (the step 0.12 s in,
    # 0.08 s before the 2-period edge trim ends) the band-pass still rings on the step (a
    # jerk, no oscillation) and reads 0.080 m/s^2; from the motion start the ring has
    # decayed for 0.2 s: 0.020 m/s^2 (1 % of the step). Bounds: 1.5 % of the step, and at
    # least 3 x less than from take-up.
    t, a, gearbox = _trace(p2p=0.0)
    rated = rated_judder_metrics(t, a, takeup_s=takeup_time(t, gearbox), lockup_s=LOCKUP, mode_hz=10.0)
    from_takeup = judder_metrics(t[t <= LOCKUP - 0.1], a[t <= LOCKUP - 0.1], window=(TAKEUP, LOCKUP - 0.1),
                                 mode_hz=10.0)
    assert rated.p2p_ms2 < 0.03
    assert from_takeup.p2p_ms2 > 3 * rated.p2p_ms2
    assert rated.window_s == pytest.approx((MOTION, LOCKUP - RATING_LOCKUP_MARGIN_S), abs=1e-9)
    assert rated.window_rule == RATING_WINDOW_RULE


def test_judder_in_the_window_is_measured_whole():
    # 1.2 m/s^2 at 10 Hz: the band is centred on it (gain 1 within 1e-4), peaks sampled at
    # 1 kHz lose < 5e-4: rtol 0.5 % as in test_judder_metrics.py
    t, a, gearbox = _trace(p2p=1.2)
    m = rated_judder_metrics(t, a, takeup_s=takeup_time(t, gearbox), lockup_s=LOCKUP, mode_hz=10.0)
    assert m.p2p_ms2 == pytest.approx(1.2, rel=0.005)
    # measured part: the window less two band-centre periods (0.2 s at 10 Hz) at each end
    assert m.measured_s[0] == pytest.approx(MOTION + 0.2, abs=2.0 / FS)
    assert m.measured_s[1] == pytest.approx(LOCKUP - RATING_LOCKUP_MARGIN_S - 0.2, abs=2.0 / FS)
