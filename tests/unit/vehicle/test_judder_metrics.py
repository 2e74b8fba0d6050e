"""judder_metrics against synthetic sinusoids of known amplitude and frequency.

Every trace is sampled at 1 kHz like the thesis's logger (thesis annex). Tolerances:

* clean sinusoid: the band is centred on the oscillation (spectral peak within 0.5 %),
  where the 4-pole Butterworth band-pass (applied twice by filtfilt) has gain 1 to
  better than 1e-4; the filter's ringing where the sine is switched on and off at the
  window edges is below 5e-4 two periods in (the default edge trim); sampling the
  peaks of an 18 Hz sine at 1 kHz loses at most 1 - cos(pi*18/1000) = 1.6e-3 of the
  amplitude. rtol 0.5 % covers these with margin.
* white noise sigma = 0.05 m/s^2: the part in a half-octave band around 10 Hz (7 Hz
  wide) has sigma = 0.05 * sqrt(2 * 7 / 1000) = 0.006 m/s^2; the largest of ~20 cycle
  peak-to-peaks adds at most ~6 sigma = 0.036 m/s^2, 3 % of 1.2 m/s^2: rtol 5 %.
* frequency from zero crossings: exact for a sinusoid up to the linear interpolation
  of the crossing (error << 1e-3 Hz over 20 cycles); 0.01 Hz clean, 0.05 Hz with noise.
"""

import itertools
import math

import numpy as np
import pytest

from judderlab.vehicle.judder_metrics import (
    band_pass,
    dominant_frequency,
    judder_metrics,
)
from judderlab.vehicle.rating import judder_rating

FS = 1000.0
GRAVITY_16PC = 9.80665 * math.sin(math.atan(0.16))  # 1.549 m/s^2 on a 16 % grade


def _launch(f_hz, amplitude, *, noise=0.0, offset=0.2, seed=0, duration=6.0, slip=(1.0, 3.0)):
    """Raw accelerometer: gravity on grade + offset + launch ramp + sinusoid during slip."""
    t = np.arange(0.0, duration, 1.0 / FS)
    in_slip = (t >= slip[0]) & (t < slip[1])
    ramp = np.clip(t - slip[0], 0.0, slip[1] - slip[0]) * 1.0  # 0 -> 2 m/s^2 over the slip
    accel = GRAVITY_16PC + offset + ramp + np.where(in_slip, amplitude * np.sin(2 * np.pi * f_hz * t), 0.0)
    if noise:
        accel = accel + np.random.default_rng(seed).normal(0.0, noise, t.size)
    return t, accel


@pytest.mark.parametrize("f_hz", [6.0, 8.0, 10.3, 12.0, 14.0, 18.0])
@pytest.mark.parametrize("amplitude", [0.2, 0.75, 2.5])
def test_clean_sinusoid_on_grade_amplitude_and_frequency(f_hz, amplitude):
    t, accel = _launch(f_hz, amplitude)
    m = judder_metrics(t, accel, window=(1.0, 3.0))
    assert m.p2p_ms2 == pytest.approx(2 * amplitude, rel=5e-3)
    assert m.p2p_median_ms2 == pytest.approx(2 * amplitude, rel=5e-3)
    assert m.frequency_hz == pytest.approx(f_hz, abs=0.01)
    # spectral peak: Hann + 8x zero padding + parabolic interpolation, 2 s window: 0.05 Hz
    assert m.frequency_spectral_hz == pytest.approx(f_hz, abs=0.05)
    assert m.band_hz[0] < f_hz < m.band_hz[1]
    assert m.band_source == "spectral peak"
    assert m.status == "ok"
    # the static part: gravity + offset + the ramp's mean (1 m/s^2) over the window;
    # the sine's mean over 2 s is at most A/(pi f * 2 s) < 0.07 A
    assert m.static_ms2 == pytest.approx(GRAVITY_16PC + 0.2 + 1.0, abs=0.07 * amplitude + 1e-3)


@pytest.mark.parametrize("seed", range(5))
def test_noise_offset_ramp(seed):
    t, accel = _launch(10.0, 0.6, noise=0.05, seed=seed)
    m = judder_metrics(t, accel, window=(1.0, 3.0))
    assert m.p2p_ms2 == pytest.approx(1.2, rel=0.05)
    assert m.frequency_hz == pytest.approx(10.0, abs=0.05)
    assert m.n_cycles >= 14  # 2 s at 10 Hz less two periods each end: 15-16 full cycles


def test_no_judder_gives_small_amplitude():
    """Noise alone (sigma 0.05) on a launch ramp: p2p far below Table 2's 0.2 m/s^2."""
    t, accel = _launch(10.0, 0.0, noise=0.05)
    m = judder_metrics(t, accel, window=(1.0, 3.0))
    assert m.p2p_ms2 < 0.1
    assert judder_rating(m.p2p_ms2).verdict == "acceptable"


def test_growing_oscillation_takes_the_largest_cycle():
    """Self-excited judder grows: the amplitude is the largest cycle, not the median."""
    t = np.arange(0.0, 4.0, 1.0 / FS)
    envelope = np.where((t >= 1) & (t < 3), 0.1 * np.exp(1.5 * (t - 1)), 0.0)  # 0.1 -> 2.0
    accel = 1.55 + envelope * np.sin(2 * np.pi * 11.0 * t)
    m = judder_metrics(t, accel, window=(1.0, 3.0))
    # independent reference: the largest cycle peak-to-peak of the raw sine (less the
    # static 1.55) over the same measured span, cycles cut at its upward zero crossings.
    # The filter's gain for a sine growing at 1.5 1/s (slow against the 7.8 Hz
    # bandwidth) differs from 1 by < 1 %; the cycle boundaries of the filtered and raw
    # signals agree to a sample: rtol 2 %.
    span = (t >= m.measured_s[0]) & (t <= m.measured_s[1])
    raw = (accel - 1.55)[span]
    up = np.flatnonzero((raw[:-1] < 0) & (raw[1:] >= 0))
    reference = max(raw[a + 1:b + 1].max() - raw[a + 1:b + 1].min() for a, b in itertools.pairwise(up))
    assert m.p2p_ms2 == pytest.approx(reference, rel=0.02)
    assert m.p2p_ms2 > 1.5  # the envelope reaches 2.0 * 2 at the end of slip
    assert m.p2p_median_ms2 < 0.6 * m.p2p_ms2


def test_window_excludes_larger_oscillation_after_lockup():
    """A 4x larger ringing after lock-up stays out: the edge trim absorbs filter leakage."""
    t = np.arange(0.0, 5.0, 1.0 / FS)
    accel = 1.55 + np.where(t < 3, 0.5, 2.0 * np.exp(-(t - 3) * 2.0)) * np.sin(2 * np.pi * 10 * t)
    m = judder_metrics(t, accel, window=(1.0, 3.0))
    # leakage of the zero-phase filter's impulse response across one trimmed period:
    # measured < 3 %, allow 5 %
    assert m.p2p_ms2 == pytest.approx(1.0, rel=0.05)


def test_given_mode_and_given_band():
    t, accel = _launch(9.0, 0.5)
    by_mode = judder_metrics(t, accel, window=(1.0, 3.0), mode_hz=9.5)
    assert by_mode.band_source == "mode"
    assert by_mode.band_hz == pytest.approx((9.5 / math.sqrt(2), 9.5 * math.sqrt(2)))
    # 9 Hz sits 5 % off the band centre: the gain there is 1 within 2e-4, but the
    # filter's ringing where the sine is switched on/off no longer matches the sine's
    # phase and reads ~1.1 % high two periods from the edge (0.1 % at three): rtol 2 %
    assert by_mode.p2p_ms2 == pytest.approx(1.0, rel=0.02)
    assert judder_metrics(t, accel, window=(1.0, 3.0), mode_hz=9.5,
                          edge_periods=3).p2p_ms2 == pytest.approx(1.0, rel=5e-3)
    by_band = judder_metrics(t, accel, window=(1.0, 3.0), band=(5.0, 16.0))
    assert by_band.band_source == "given" and by_band.band_hz == (5.0, 16.0)
    assert by_band.p2p_ms2 == pytest.approx(1.0, rel=5e-3)
    assert by_band.frequency_hz == pytest.approx(9.0, abs=0.01)


def test_fixed_band_edge_attenuates_as_documented():
    """At a Butterworth corner the filtfilt gain is 1/2: why the default band is centred."""
    t = np.arange(0.0, 4.0, 1.0 / FS)
    y = band_pass(np.sin(2 * np.pi * 8.0 * t), FS, (8.0, 14.0))
    middle = y[(t > 1) & (t < 3)]
    assert (middle.max() - middle.min()) / 2 == pytest.approx(0.5, abs=0.01)


def test_dominant_frequency_picks_the_strongest_peak_in_range():
    t = np.arange(0.0, 2.0, 1.0 / FS)
    x = 0.3 * np.sin(2 * np.pi * 7.3 * t) + 1.0 * np.sin(2 * np.pi * 12.6 * t) + 3 * np.sin(2 * np.pi * 40 * t)
    assert dominant_frequency(x, FS, (5.0, 20.0)) == pytest.approx(12.6, abs=0.05)
    assert math.isnan(dominant_frequency(np.zeros(100), FS))


def test_short_window_reports_status():
    t, accel = _launch(10.0, 0.5)
    m = judder_metrics(t, accel, window=(1.0, 1.12), mode_hz=10.0)
    assert m.n_cycles <= 1
    assert m.status != "ok"
    assert math.isfinite(m.p2p_ms2)


@pytest.mark.parametrize("kwargs, match", [
    ({"window": (3.0, 1.0)}, "empty or outside"),
    ({"window": (10.0, 12.0)}, "empty or outside"),
    ({"band": (0.0, 10.0)}, "Nyquist"),
    ({"band": (5.0, 600.0)}, "Nyquist"),
])
def test_bad_arguments(kwargs, match):
    t, accel = _launch(10.0, 0.5)
    with pytest.raises(ValueError, match=match):
        judder_metrics(t, accel, **kwargs)


def test_non_uniform_and_nonfinite_refused():
    t, accel = _launch(10.0, 0.5)
    gap = np.concatenate([t[:2000], t[2100:]])
    with pytest.raises(ValueError, match="not uniformly sampled"):
        judder_metrics(gap, np.concatenate([accel[:2000], accel[2100:]]))
    bad = accel.copy()
    bad[10] = np.nan
    with pytest.raises(ValueError, match="finite"):
        judder_metrics(t, bad)
    with pytest.raises(ValueError, match="equal length"):
        judder_metrics(t, accel[:-1])


def test_no_peak_in_the_search_range_centres_the_band_on_the_range():
    # a smooth 0.1 s bump of the launch acceleration (e.g. the tyres spinning up and
    # gripping again), no judder: its (Gaussian) spectrum falls through 5 Hz, so the 5-20 Hz
    # search range's largest value is its edge, not a peak; parabolic interpolation there
    # used to put the "peak" outside the range (1.7 Hz on a judder-free C180 launch)
    t = np.arange(0.0, 3.0, 1.0 / FS)
    accel = GRAVITY_16PC + 2.0 * np.exp(-(((t - 1.5) / 0.1) ** 2))
    assert math.isnan(dominant_frequency(accel, FS, (5.0, 20.0)))
    m = judder_metrics(t, accel)
    assert m.band_source == "search centre"
    assert m.band_hz == pytest.approx((10.0 / math.sqrt(2), 10.0 * math.sqrt(2)), rel=1e-12)
    # a true peak at the range's edge stays a peak
    assert dominant_frequency(np.sin(2 * np.pi * 5.0 * t), FS, (5.0, 20.0)) == pytest.approx(5.0, abs=0.01)
