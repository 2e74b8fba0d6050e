"""Judder metrics of a longitudinal acceleration trace: peak-to-peak and frequency.

One plain function, :func:`judder_metrics`, serves simulated launches (:mod:`judderlab.vehicle`) and
measured recordings (:mod:`judderlab.launches`). It turns the accelerometer
signal of one launch into the two numbers the thesis reads off its plots (thesis ch. 7-8, Table 2):
the peak-to-peak longitudinal acceleration in the judder band during slip, which goes
into the Table 2 rating (:func:`judderlab.vehicle.rating.judder_rating`), and the
dominant (judder) frequency.

Processing, in order (every choice is a keyword argument):

1. **Segment.** The analysis window ``window = (t0, t1)`` [s] is the slip phase (default:
   the whole trace). The filter runs over the window extended by ``pad_s`` on each side
   where the trace has samples, so that the filter's start-up transient falls outside it.
2. **Static part.** ``static_ms2`` is the mean acceleration over the window: the vehicle's
   launch acceleration plus gravity on a grade (16 % grade: g·sin(atan 0.16) = 1.55
   m/s^2) plus the sensor offset. The static part is removed by subtracting the
   least-squares straight line over the filtered segment (which also removes a slow
   launch ramp), then by the band-pass filter's high-pass half.
3. **Band.** ``band = (lo, hi)`` [Hz] when given. Otherwise centred on a frequency ``fc``
   one half-octave each side, ``(fc/sqrt 2, fc*sqrt 2)``: ``fc`` is the driveline's first
   mode ``mode_hz`` when given, else the dominant spectral peak in ``search_hz``
   (default 5-20 Hz, which holds the passenger-car judder band 8-14 Hz of Albers & Herbst
   and Drexl, thesis ch. 4 and §4.3). A band centred on the oscillation keeps the filter's gain at
   an oscillation within 5 % of the centre within 0.1 % of 1 (Butterworth, maximally
   flat; gain 1 at the geometric centre; 0.5 % low at 10 % off centre), where the fixed 8-14 Hz band would halve an 8 Hz judder
   (filtfilt squares the -3 dB edge gain).
4. **Filter.** Butterworth band-pass of order ``order`` (default 2, so 4 poles), run
   forward and backward (the arithmetic of ``scipy.signal.sosfiltfilt``: zero phase,
   squared magnitude, so 8 poles' worth of roll-off), so peaks stay where they are in time and the
   band-passed trace can be overlaid on the raw one. Order 2 rather than 4: a higher
   order is flatter at the centre but rings longer after the judder starts or stops
   at the window's edges (measured on a gated sine: order 4 still reads 0.4 % high two
   periods from the edge, order 2 less than 0.05 %).
5. **Peak-to-peak.** The band-passed signal inside the window, less ``edge_periods``
   (default 2) periods of the band centre at each end (where a lock-up shock or the
   start of slip leaks into the zero-phase filter), is cut into cycles at its upward
   zero crossings; each full cycle's ``max - min`` is a cycle peak-to-peak.
   ``p2p_ms2`` is the **largest** cycle peak-to-peak, ``p2p_median_ms2`` the median.
   The largest cycle is what the thesis reads by eye from the trace ("about 2.5 m/s^2",
   thesis ch. 8) and what the passenger feels at its worst; self-excited judder grows
   during slip, so a median would under-rate it. Taking max - min per cycle (rather than
   over the whole window) keeps a slowly drifting residue from adding to the amplitude.
   With fewer than one full cycle, ``p2p_ms2`` is ``max - min`` over the trimmed window
   and ``status`` says so.
6. **Frequency.** ``frequency_hz`` from the upward zero crossings of the band-passed
   signal (crossing times interpolated linearly between samples; mean period over all
   full cycles); ``frequency_spectral_hz`` from the peak of the Hann-windowed, 8x
   zero-padded spectrum of the detrended window with parabolic interpolation of the log
   magnitude. Zero crossings are exact for a sinusoid of any length; the spectral peak
   is what chooses the band.

Units: t [s], accel [m/s^2], frequencies [Hz]. The trace must be sampled uniformly
(within 1 % of the median step).

**The rating window** (:func:`rating_window`, :func:`rated_judder_metrics`) is the one
window every Table 2 rating of a launch uses: ``judderlab launch`` and ``launch-mc`` (the
model's clean acceleration), the truth of ``vehicle-synth`` and ``judderlab rate`` (a
recording). It is built only from what a recording shows as well as the model, the
thesis's instrumentation (ch. 8: a seat accelerometer, pick-ups on the flywheel ring gear
and the gearbox): it starts at the **car's motion start**, the first sample after clutch
take-up (the gearbox starts to turn) at which the longitudinal acceleration departs by
more than :data:`RATING_MOTION_ACCEL` (0.3 m/s^2) from its level at take-up (median
over the :data:`RATING_REST_S` before it), and it ends :data:`RATING_LOCKUP_MARGIN_S`
(0.1 s) before **lock-up** (the model's last clutch stick, the recording's detected
lock-up). Why these ends:

* not from take-up: between take-up and the car's motion the shafts wind up with the
  car held, and the car's acceleration then steps from 0 to the launch acceleration
  (1.5-3 m/s^2 in the C180 on 16 %) within a few ms; a band-pass rings on that step
  (a non-oscillating jerk) and 2 band-centre periods of edge trim do not let it decay
  when the step lies inside the window. Measured on the c180 preset before its tyre-road
  contact, one launch simulated and recorded (``vehicle-synth``, seed 0, rated with the
  mode's band): mu = 0.43 + 0.005 v (F6 at 150 degC) read 0.665 m/s^2 (note 1.5) in the
  model and 1.073 (note 2.5) from take-up in the recording, 0.664 in this window;
  mu = 0.43 + 0.013 v: 0.222 against 0.711, 0.217 in this window;
* not from the model's road-breakaway event: a recording has no such event, and its
  gearbox speed cannot show it (the gearbox turns while the shafts wind up, before the
  car moves); the acceleration shows it in both, and 0.3 m/s^2 is 10 standard deviations
  of the synthetic accelerometer noise (0.03 m/s^2) and below the smallest launch
  acceleration of a hill start;
* 0.1 s before lock-up: the lock-up shock (a step of the launch acceleration) would ring
  into the last cycles through the zero-phase filter, and a detected lock-up is 25-85 ms
  later than the last stick while the damper springs still swing; on the synthetic
  campaigns a window to the lock-up read up to 17 % high on small amplitudes. The filter
  sees samples up to the window's end only, none after it.

When the trace starts with the car already moving (a recording cut at the start) or the
acceleration never departs from its take-up level, the window starts at take-up, and the
window's ``rule`` says so (:func:`window_rule`). Every launch record carries ``judder_window_s`` (the part the
amplitude is measured on: the window less ``edge_periods`` at each end) and
``window_rule``.

References
----------
[1] I. R. S. Gregori, MSc thesis, FEI, 2010, ch. 7-8 and Table 2.
[2] A. Albers, D. Herbst, "Compensation of clutch judder vibrations", VDI (cited in thesis ch. 4).
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass

import numpy as np

__all__ = [
    "DEFAULT_SEARCH_HZ",
    "JUDDER_BAND_HZ",
    "RATING_LOCKUP_MARGIN_S",
    "RATING_MOTION_ACCEL",
    "RATING_REST_S",
    "RATING_REST_SPEED",
    "RATING_WINDOW_RULE",
    "JudderMetrics",
    "RatingWindow",
    "band_pass",
    "dominant_frequency",
    "judder_metrics",
    "rated_judder_metrics",
    "rating_window",
    "takeup_time",
    "window_rule",
]

DEFAULT_SEARCH_HZ = (5.0, 20.0)
"""Search range of the dominant frequency when no band and no mode is given. [Hz]"""
JUDDER_BAND_HZ = (8.0, 14.0)
"""Passenger-car judder band of the brief (Albers & Herbst 8-12 Hz, Drexl ~14 Hz). [Hz]"""
_HALF_OCTAVE = math.sqrt(2.0)

RATING_REST_SPEED = 0.5
"""Gearbox speed at or below which the gearbox stands: clutch take-up is the last sample
at or below it before the gearbox turns (the launch detector's ``rest_speed``,
:func:`judderlab.launches.detect.detect_launches`). [rad/s]"""
RATING_MOTION_ACCEL = 0.3
"""Departure of the longitudinal acceleration from its take-up level that marks the car's
motion start (10 x the synthetic accelerometer noise, 0.03 m/s^2; below the launch
acceleration of any hill start). [m/s^2]"""
RATING_REST_S = 0.2
"""The acceleration's take-up level is its median over this long before take-up. [s]"""
RATING_LOCKUP_MARGIN_S = 0.1
"""The rating window ends this long before lock-up (lock-up shock, detection delay). [s]"""
RATING_WINDOW_RULE = (
    f"from the car's motion start (the longitudinal acceleration {RATING_MOTION_ACCEL:g} m/s^2 away from its "
    f"level at clutch take-up) to lock-up - {RATING_LOCKUP_MARGIN_S:g} s; amplitude over the window less "
    "2 band-centre periods at each end")
"""The rating window's rule in words, as launch records state it (``window_rule``)."""


@dataclass(frozen=True)
class JudderMetrics:
    """Judder metrics of one acceleration trace.

    Attributes
    ----------
    p2p_ms2 : float
        largest cycle peak-to-peak of the band-passed acceleration in the window. [m/s^2]
    p2p_median_ms2 : float
        median cycle peak-to-peak (NaN with no full cycle). [m/s^2]
    frequency_hz : float
        dominant frequency from zero crossings of the band-passed signal (NaN with fewer
        than two upward crossings). [Hz]
    frequency_spectral_hz : float
        spectral peak of the window in the search range (NaN if not searched). [Hz]
    band_hz : tuple of float
        band-pass corner frequencies (lo, hi). [Hz]
    band_source : str
        ``given``, ``mode`` or ``spectral peak``.
    static_ms2 : float
        mean acceleration over the window (launch + gravity on grade + offset). [m/s^2]
    window_s : tuple of float
        analysis window (t0, t1) actually used. [s]
    measured_s : tuple of float
        part of the window the peak-to-peak is measured on (edges trimmed). [s]
    n_cycles : int
        full cycles measured.
    sample_rate_hz : float
        median sample rate. [Hz]
    status : str
        ``ok``; or what limited the result (``no full cycle``, ...).
    window_rule : str
        how the window was chosen (:func:`rated_judder_metrics`: the rating window's
        rule; empty when the caller gave the window).
    """

    p2p_ms2: float
    p2p_median_ms2: float
    frequency_hz: float
    frequency_spectral_hz: float
    band_hz: tuple[float, float]
    band_source: str
    static_ms2: float
    window_s: tuple[float, float]
    measured_s: tuple[float, float]
    n_cycles: int
    sample_rate_hz: float
    status: str
    window_rule: str = ""

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class RatingWindow:
    """The rating window of one launch (see the module docstring).

    Attributes
    ----------
    start_s, end_s : float
        the window: motion start (or take-up) to lock-up less the margin. [s]
    takeup_s : float
        clutch take-up, where the search for the motion start begins. [s]
    motion_s : float or None
        the car's motion start from the acceleration (None: not found). [s]
    rest_ms2 : float
        the acceleration's take-up level (NaN when the trace starts moving). [m/s^2]
    rule : str
        the rule applied, in words (:data:`RATING_WINDOW_RULE` or why not).
    """

    start_s: float
    end_s: float
    takeup_s: float
    motion_s: float | None
    rest_ms2: float
    rule: str

    @property
    def span_s(self) -> tuple[float, float]:
        return (self.start_s, self.end_s)


def takeup_time(t, gearbox_speed, rest_speed: float = RATING_REST_SPEED) -> float | None:
    """Clutch take-up: the last sample with the gearbox at rest before it first turns. [s]

    Parameters
    ----------
    t : array_like, shape (n,)
        time. [s]
    gearbox_speed : array_like, shape (n,)
        gearbox (input-shaft) speed. [rad/s]
    rest_speed : float
        speed at or below which the gearbox stands. [rad/s]

    Returns
    -------
    float or None
        None when the gearbox never turns.
    """
    t = np.asarray(t, dtype=float)
    turning = np.flatnonzero(np.asarray(gearbox_speed, dtype=float) > rest_speed)
    if turning.size == 0:
        return None
    return float(t[max(int(turning[0]) - 1, 0)])


def rating_window(t, accel, *, takeup_s: float | None = None, lockup_s: float | None = None,
                  moving_at_start: bool = False) -> RatingWindow:
    """The rating window of a launch's acceleration trace (see the module docstring).

    Parameters
    ----------
    t : array_like, shape (n,)
        time. [s]
    accel : array_like, shape (n,)
        longitudinal acceleration, kinematic (model) or raw (recording: with gravity on
        the grade and offset; the take-up level removes both). [m/s^2]
    takeup_s : float, optional
        clutch take-up (:func:`takeup_time` of the gearbox speed, or the launch detector's
        start). Default: the first sample. [s]
    lockup_s : float, optional
        lock-up (the clutch's last stick, or the detected lock-up). None: the launch did
        not lock up, the window ends at the last sample. [s]
    moving_at_start : bool
        the trace starts with the car already moving (no take-up level): the window
        starts at ``takeup_s``.

    Returns
    -------
    RatingWindow
        ``end_s`` may not exceed ``start_s`` for a slip shorter than the margin; the
        caller's measurement refuses such a window.
    """
    t = np.asarray(t, dtype=float)
    a = np.asarray(accel, dtype=float)
    take = float(t[0]) if takeup_s is None else float(takeup_s)
    locked = lockup_s is not None
    end = float(lockup_s) - RATING_LOCKUP_MARGIN_S if locked else float(t[-1])
    if moving_at_start:
        return RatingWindow(take, end, take, None, math.nan, window_rule(moved=False, locked=locked, moving=True))
    before = (t >= take - RATING_REST_S) & (t <= take) & np.isfinite(a)
    rest = float(np.median(a[before])) if before.any() else float(a[np.argmin(np.abs(t - take))])
    search = np.flatnonzero((t >= take) & (t <= end))
    away = search[np.abs(a[search] - rest) > RATING_MOTION_ACCEL] if search.size else search
    if away.size == 0:
        return RatingWindow(take, end, take, None, rest, window_rule(moved=False, locked=locked))
    motion = float(t[away[0]])
    return RatingWindow(motion, end, take, motion, rest, window_rule(moved=True, locked=locked))


def window_rule(*, moved: bool, locked: bool, moving: bool = False) -> str:
    """The rule of a rating window in words (:func:`rating_window`): from the car's motion
    start (``moved``) or from clutch take-up, to lock-up less the margin (``locked``) or
    to the end of the trace; ``moving``: the trace starts with the car moving."""
    end_rule = f"to lock-up - {RATING_LOCKUP_MARGIN_S:g} s" if locked else "to the end of the trace (no lock-up)"
    tail = "; amplitude over the window less 2 band-centre periods at each end"
    if moving:
        return f"from clutch take-up (the trace starts with the car moving) {end_rule}{tail}"
    if not moved:
        return (f"from clutch take-up (the acceleration never left its take-up level by "
                f"{RATING_MOTION_ACCEL:g} m/s^2) {end_rule}{tail}")
    if locked:
        return RATING_WINDOW_RULE
    return (f"from the car's motion start (the longitudinal acceleration {RATING_MOTION_ACCEL:g} m/s^2 away from its "
            f"level at clutch take-up) {end_rule}{tail}")


def rated_judder_metrics(t, accel, *, takeup_s: float | None = None, lockup_s: float | None = None,
                         moving_at_start: bool = False, **options) -> JudderMetrics:
    """:func:`judder_metrics` over the launch's rating window (:func:`rating_window`).

    The filter sees the samples from ``pad_s`` before the window to its end, none after
    (the lock-up shock stays out). ``options`` go to :func:`judder_metrics` (``band``,
    ``mode_hz``, ``search_hz``, ``order``, ``pad_s``, ``edge_periods``). The result's
    ``window_s`` is the rating window, ``measured_s`` the part measured and
    ``window_rule`` the rule.

    Raises
    ------
    ValueError
        as :func:`judder_metrics` (e.g. a window shorter than 8 samples).
    """
    from dataclasses import replace

    t = np.asarray(t, dtype=float)
    a = np.asarray(accel, dtype=float)
    window = rating_window(t, a, takeup_s=takeup_s, lockup_s=lockup_s, moving_at_start=moving_at_start)
    keep = t <= window.end_s
    metrics = judder_metrics(t[keep], a[keep], window=window.span_s, **options)
    return replace(metrics, window_rule=window.rule)


def _sample_rate(t: np.ndarray) -> float:
    dt = np.diff(t)
    step = float(np.median(dt))
    if not step > 0:
        raise ValueError("t must strictly increase")
    if np.any(np.abs(dt - step) > 0.01 * step):
        worst = int(np.argmax(np.abs(dt - step)))
        raise ValueError(f"t is not uniformly sampled: step {dt[worst]!r} s at sample "
                         f"{worst + 1}, median step {step!r} s (tolerance 1 %); split the "
                         "trace at gaps first")
    return 1.0 / step


def band_pass(accel, sample_rate_hz: float, band_hz: tuple[float, float], *,
              order: int = 2, detrend: bool = True) -> np.ndarray:
    """Zero-phase Butterworth band-pass of an acceleration trace.

    Parameters
    ----------
    accel : array_like
        acceleration, uniformly sampled. [m/s^2]
    sample_rate_hz : float
        sample rate. [Hz]
    band_hz : (float, float)
        corner frequencies lo < hi < Nyquist. [Hz]
    order : int
        Butterworth order of each half (the band-pass has 2*order poles).
    detrend : bool
        subtract the least-squares straight line first (static part and slow ramp).

    Returns
    -------
    ndarray
        the band-passed acceleration, same length. [m/s^2]

    Notes
    -----
    ``scipy.signal.sosfiltfilt`` (forward-backward, zero phase, magnitude squared) with
    odd padding; second-order sections for numerical robustness at low lo/fs. The order-2
    detrended filter of the ratings runs on the compiled pass ``launch-mc`` rates its
    launches with (:mod:`judderlab.vehicle._rating_kernel`: scipy's design and
    ``sosfiltfilt`` written out, the line removed in closed form), so that a launch rated
    alone and in a Monte Carlo give the same bits, and rating starts without importing
    ``scipy.signal`` (about 1 s); it agrees with scipy's ``sosfiltfilt`` to about 1e-13
    of the largest value at the ratings' lo/fs (about 5e-3; tested to 1e-11), less closely
    at lower lo/fs, where the poles crowd z = 1 and both round-offs grow (measured on a
    random walk: 3e-12 at lo/fs = 5e-4, 3e-11 at 1e-4, 7e-9 at 1e-5). A trace that is not
    a writable C-contiguous float64 array is copied into one first (the compiled filter's
    cached type).
    """
    x = np.asarray(accel, dtype=float)
    lo, hi = float(band_hz[0]), float(band_hz[1])
    nyquist = sample_rate_hz / 2.0
    if not 0 < lo < hi < nyquist:
        raise ValueError(f"band_hz must satisfy 0 < lo < hi < Nyquist ({nyquist:g} Hz), "
                         f"got ({lo:g}, {hi:g})")
    if int(order) == 2 and detrend and x.ndim == 1 and x.size >= 1:
        from judderlab.vehicle._rating_kernel import _band_pass

        # a writable C-contiguous copy when x is not one: the compiled filter is cached for
        # that array type only (a read-only trace, e.g. a frozen result's, would compile anew)
        x = np.require(x, dtype=float, requirements=["C", "W"])
        return _band_pass(x, float(sample_rate_hz), lo, hi)
    from scipy import signal

    if detrend and x.size >= 2:
        n = np.arange(x.size, dtype=float)
        slope, intercept = np.polyfit(n, x, 1)
        x = x - (slope * n + intercept)
    sos = _butter_band_sos(int(order), lo, hi, float(sample_rate_hz)).copy()  # scipy wants it writable
    padlen = min(x.size - 1, 3 * math.ceil(sample_rate_hz / lo))
    return signal.sosfiltfilt(sos, x, padlen=max(padlen, 0))


@functools.lru_cache(maxsize=256)
def _butter_band_sos(order: int, lo: float, hi: float, sample_rate_hz: float) -> np.ndarray:
    """The Butterworth band-pass of :func:`band_pass` as second-order sections, designed
    once per (order, band, sample rate): a launch rates its trace and band-passes the
    series shown with the same filter. Read-only (the cached array is shared)."""
    from scipy import signal

    sos = signal.butter(order, [lo, hi], btype="bandpass", fs=sample_rate_hz, output="sos")
    sos.setflags(write=False)
    return sos


def dominant_frequency(accel, sample_rate_hz: float,
                       search_hz: tuple[float, float] = DEFAULT_SEARCH_HZ) -> float:
    """Frequency of the largest spectral peak in ``search_hz``. [Hz]

    Linear detrend, Hann window, zero padding to 8x the next power of two, parabolic
    interpolation of the log magnitude around the peak bin. NaN when the search range
    holds no bin, the signal is flat, or the range holds no peak (its largest value lies
    at an edge of the range with the spectrum rising beyond it; :func:`judder_metrics`
    then centres the band on the range's geometric centre).
    """
    x = np.asarray(accel, dtype=float)
    if x.size < 4:
        return math.nan
    n = np.arange(x.size, dtype=float)
    x = x - np.polyval(np.polyfit(n, x, 1), n)
    nfft = 8 * (1 << math.ceil(math.log2(x.size)))
    spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size), nfft))
    freqs = np.fft.rfftfreq(nfft, 1.0 / sample_rate_hz)
    inside = np.flatnonzero((freqs >= search_hz[0]) & (freqs <= search_hz[1]))
    if inside.size == 0 or not np.any(spectrum[inside] > 0):
        return math.nan
    k = int(inside[np.argmax(spectrum[inside])])
    # the largest value at an edge of the range with the spectrum still rising beyond it is
    # no peak in the range (e.g. a launch without judder: the spectrum falls from the launch's
    # slow components through 5 Hz); the parabola's vertex would lie outside the range
    if (k == inside[0] and k > 0 and spectrum[k - 1] > spectrum[k]) or (
            k == inside[-1] and k < spectrum.size - 1 and spectrum[k + 1] > spectrum[k]):
        return math.nan
    if 0 < k < spectrum.size - 1 and np.all(spectrum[k - 1:k + 2] > 0):
        a, b, c = np.log(spectrum[k - 1:k + 2])
        denominator = a - 2 * b + c
        shift = 0.5 * (a - c) / denominator if denominator != 0 else 0.0
        return float(freqs[k] + shift * (freqs[1] - freqs[0]))
    return float(freqs[k])


def _upward_crossings(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(indices i with y[i] < 0 <= y[i+1], interpolated crossing times)."""
    i = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    frac = -y[i] / (y[i + 1] - y[i])
    return i, t[i] + frac * (t[i + 1] - t[i])


def judder_metrics(t, accel, *, window: tuple[float, float] | None = None,
                   band: tuple[float, float] | None = None, mode_hz: float | None = None,
                   search_hz: tuple[float, float] = DEFAULT_SEARCH_HZ, order: int = 2,
                   pad_s: float = 1.0, edge_periods: float = 2.0) -> JudderMetrics:
    """Peak-to-peak and dominant frequency of the judder in an acceleration trace.

    Parameters
    ----------
    t : array_like, shape (n,)
        sample times, uniform. [s]
    accel : array_like, shape (n,)
        longitudinal vehicle acceleration (raw: with gravity, offset and launch
        acceleration). [m/s^2]
    window : (float, float), optional
        analysis window, the slip phase (t_start, t_lockup). Default: the whole trace. [s]
    band : (float, float), optional
        band-pass corners. Default: half an octave each side of ``mode_hz`` or of the
        spectral peak in ``search_hz``. [Hz]
    mode_hz : float, optional
        the driveline's first natural frequency, to centre the band on. [Hz]
    search_hz : (float, float)
        where to look for the spectral peak (default 5-20 Hz). [Hz]
    order : int
        Butterworth order of each half of the band-pass (default 2).
    pad_s : float
        samples outside the window taken into the filter on each side, where present. [s]
    edge_periods : float
        band-centre periods left out at each end of the window when measuring (default 2). [-]

    Returns
    -------
    JudderMetrics

    Raises
    ------
    ValueError
        for traces of different length, fewer than 8 samples in the window, non-uniform
        sampling, a window outside the trace, or a band outside (0, Nyquist).

    Notes
    -----
    See the module docstring for the processing and why the largest cycle peak-to-peak
    is the amplitude. For a pure sinusoid ``A sin(2 pi f t)`` with f inside the band,
    ``p2p_ms2`` is ``2 A`` (to the sampling of the peaks: relative error below
    1 - cos(pi f / fs), 5e-4 at 10 Hz and 1 kHz) and ``frequency_hz`` is f.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 2, 1e-3)
    >>> m = judder_metrics(t, 1.55 + 0.75 * np.sin(2 * np.pi * 10 * t))
    >>> round(m.p2p_ms2, 2), round(m.frequency_hz, 2), round(m.static_ms2, 2)
    (1.5, 10.0, 1.55)
    """
    t = np.asarray(t, dtype=float)
    a = np.asarray(accel, dtype=float)
    if t.ndim != 1 or t.shape != a.shape:
        raise ValueError(f"t and accel must be 1-D of equal length, got {t.shape} and {a.shape}")
    if t.size < 8:
        raise ValueError(f"need at least 8 samples, got {t.size}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
        raise ValueError("t and accel must be finite (cut NaN runs out first)")
    if window is None:
        window = (float(t[0]), float(t[-1]))
    t0, t1 = float(window[0]), float(window[1])
    if not t1 > t0 or t1 < t[0] or t0 > t[-1]:
        raise ValueError(f"window ({t0!r}, {t1!r}) s is empty or outside the trace "
                         f"({t[0]!r} ... {t[-1]!r} s)")
    t0, t1 = max(t0, float(t[0])), min(t1, float(t[-1]))
    inside = (t >= t0) & (t <= t1)
    if np.count_nonzero(inside) < 8:
        raise ValueError(f"window ({t0!r}, {t1!r}) s holds fewer than 8 samples")
    seg = (t >= t0 - pad_s) & (t <= t1 + pad_s)
    ts, xs = t[seg], a[seg]
    fs = _sample_rate(ts)
    tw, xw = t[inside], a[inside]
    static = float(np.mean(xw))

    spectral = math.nan
    if band is not None:
        lo, hi = float(band[0]), float(band[1])
        source = "given"
    else:
        if mode_hz is not None:
            centre = float(mode_hz)
            source = "mode"
        else:
            spectral = dominant_frequency(xw, fs, search_hz)
            centre = spectral if math.isfinite(spectral) else math.sqrt(search_hz[0] * search_hz[1])
            source = "spectral peak" if math.isfinite(spectral) else "search centre"
        lo, hi = centre / _HALF_OCTAVE, min(centre * _HALF_OCTAVE, 0.45 * fs)
    if band is not None and math.isnan(spectral):
        spectral = dominant_frequency(xw, fs, (lo, hi))
    y = band_pass(xs, fs, (lo, hi), order=order)
    in_window = (ts >= t0) & (ts <= t1)
    yw, tw = y[in_window], ts[in_window]

    period = 1.0 / math.sqrt(lo * hi)
    trim = edge_periods * period
    keep = (tw >= t0 + trim) & (tw <= t1 - trim)
    status = "ok"
    if np.count_nonzero(keep) < 4:
        keep = np.ones_like(tw, dtype=bool)
        status = "window shorter than the edge trims; measured over the whole window"
    tm, ym = tw[keep], yw[keep]
    idx, crossings = _upward_crossings(tm, ym)
    cycles = [ym[idx[k] + 1:idx[k + 1] + 1] for k in range(len(idx) - 1)]
    if cycles:
        p2p_cycles = np.array([c.max() - c.min() for c in cycles])
        p2p = float(p2p_cycles.max())
        p2p_median = float(np.median(p2p_cycles))
        frequency = float((len(crossings) - 1) / (crossings[-1] - crossings[0]))
    else:
        p2p = float(ym.max() - ym.min())
        p2p_median = math.nan
        frequency = math.nan
        status = "no full cycle in the window: p2p is max - min, no zero-crossing frequency"
    return JudderMetrics(p2p_ms2=p2p, p2p_median_ms2=p2p_median, frequency_hz=frequency,
                         frequency_spectral_hz=float(spectral), band_hz=(float(lo), float(hi)),
                         band_source=source, static_ms2=static, window_s=(t0, t1),
                         measured_s=(float(tm[0]), float(tm[-1])), n_cycles=len(cycles),
                         sample_rate_hz=fs, status=status)
