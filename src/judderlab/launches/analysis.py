"""Per-launch analysis: judder amplitude and frequency, Table 2 rating, temperatures.

For every launch :func:`judderlab.launches.detect.detect_launches` finds, :func:`analyse_launches`
gives (thesis ch. 8 and Table 2):

* ``accel_p2p_ms2``, ``frequency_hz``: :func:`judderlab.vehicle.judder_metrics.rated_judder_metrics`
  over the **rating window** every launch rating uses, simulated or measured
  (:func:`judderlab.vehicle.judder_metrics.rating_window`: from the car's motion start,
  the acceleration 0.3 m/s^2 away from its level at the detected start (clutch take-up),
  to the detected lock-up less 0.1 s; the reasons are in that module), static part
  (gravity on the grade, offset, launch acceleration) removed, band-passed half an
  octave around the dominant frequency in ``search_hz`` (default 5-20 Hz) or around
  ``mode_hz``; the amplitude is the largest cycle peak-to-peak in the window (see that
  module); ``rating_window_s`` is the window, ``judder_window_s`` the part measured,
  ``window_rule`` the rule applied;
* the Table 2 rating, :func:`judderlab.vehicle.rating.judder_rating` (note, index, verdict);
* ``housing_temp_c``: median clutch-housing temperature over the slip window;
  ``face_temp_c = calibration x housing_temp_c`` (thesis: pressure-plate temperature
  about 2.25 x housing temperature, in degC; configurable);
* ``slip_time_s = t_lockup - t_start``;
* ``after_cooling``: the launch follows a pause of at least ``cooling_pause_s`` (default
  600 s) after the previous launch's end (car back at rest) **and** its housing
  temperature is at least ``cooling_drop_k`` (default 10 K) below the previous launch's.
  The thesis's after-cooling launch came after 15 min at idle following the heating
  sequence to 140 degC; the launches of a heating sequence follow each other within a
  minute or two, so 10 min separates the two cleanly, and the temperature condition
  keeps a long pause without cooling (the car parked hot, a logger restart) from
  counting. Without a temperature channel the pause alone decides.

A launch is **rated** when its slip window was observed whole with finite acceleration
and speeds and no gap; it is **complete** when it is rated and its temperature is known
too. Launches that are not complete carry a ``problem`` text; unrated ones have no
amplitude or rating (None), never NaN.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from judderlab.io.record import Record
from judderlab.launches.detect import Detection, LaunchWindow, time_gaps
from judderlab.provenance import plain
from judderlab.validate import check_number

__all__ = ["DEFAULT_CALIBRATION", "AnalysisSettings", "LaunchResult", "analyse_launches"]

DEFAULT_CALIBRATION = 2.25
"""Facing (pressure-plate) / housing temperature ratio of the thesis's C180 (thesis §8.1). [-]"""


@dataclass(frozen=True)
class AnalysisSettings:
    """Settings of the per-launch analysis (SI; temperatures in degC / K).

    Attributes
    ----------
    calibration : float
        face temperature / housing temperature, both in degC. [-]
    cooling_pause_s : float
        shortest pause before an after-cooling launch. [s]
    cooling_drop_k : float
        smallest housing-temperature drop from the previous launch for after-cooling. [K]
    search_hz : (float, float)
        range searched for the dominant judder frequency. [Hz]
    mode_hz : float or None
        driveline first mode to centre the band on, instead of the spectral peak. [Hz]
    band_hz : (float, float) or None
        fixed band-pass instead. [Hz]
    pad_s : float
        samples outside the slip taken into the filter. [s]
    min_slip_s : float
        shortest slip that is measured. [s]

    The rating window is not a setting: it is the one of every launch rating
    (:func:`judderlab.vehicle.judder_metrics.rating_window`).
    """

    calibration: float = DEFAULT_CALIBRATION
    cooling_pause_s: float = 600.0
    cooling_drop_k: float = 10.0
    search_hz: tuple[float, float] = (5.0, 20.0)
    mode_hz: float | None = None
    band_hz: tuple[float, float] | None = None
    pad_s: float = 1.0
    min_slip_s: float = 0.3

    def __post_init__(self):
        check_number(self.calibration, "calibration", positive=True, error=ValueError)


@dataclass(frozen=True)
class LaunchResult:
    """One launch: where it is, what it measures, how it rates, and what is wrong.

    Units are in the names: _s seconds, _ms2 m/s^2, _hz Hz, _c degC.

    Attributes
    ----------
    number : int
        1-based position in the recording.
    t_start_s, t_lockup_s, slip_time_s : float, float or None, float or None
    accel_p2p_ms2, accel_p2p_median_ms2 : float or None
        largest and median cycle peak-to-peak in the judder band during slip.
    frequency_hz : float or None
        dominant judder frequency (zero crossings of the band-passed signal).
    band_hz : (float, float) or None
        band-pass used.
    static_accel_ms2 : float or None
        mean raw acceleration over the slip (gravity on grade + offset + launch).
    rating_window_s : (float, float) or None
        the rating window (motion start to lock-up - 0.1 s). [s]
    judder_window_s : (float, float) or None
        the part of the rating window the amplitude is measured on (less the edge
        trims, which depend on the band). [s]
    window_rule : str or None
        the rating window's rule as applied to this launch.
    rating_note : float or None; rating_index : int or None; verdict : str
        Table 2; verdict ``not rated`` when there is no amplitude.
    noticed_by : str or None
    housing_temp_c, face_temp_c : float or None
    after_cooling : bool
    pause_s : float or None
        time since the previous launch ended.
    complete, rated : bool
    kind : str
        the detection's kind (``complete``, ``cut at end``, ``cut at start``, ``aborted``,
        ``dropped channel``, ``gap``), or what the analysis found: ``dropped channel``
        (acceleration), ``slip too short``, ``no temperature``.
    problem : str or None
    """

    number: int
    t_start_s: float
    t_lockup_s: float | None
    slip_time_s: float | None
    accel_p2p_ms2: float | None
    accel_p2p_median_ms2: float | None
    frequency_hz: float | None
    band_hz: tuple[float, float] | None
    static_accel_ms2: float | None
    rating_window_s: tuple[float, float] | None
    judder_window_s: tuple[float, float] | None
    window_rule: str | None
    rating_note: float | None
    rating_index: int | None
    verdict: str
    noticed_by: str | None
    housing_temp_c: float | None
    face_temp_c: float | None
    after_cooling: bool
    pause_s: float | None
    complete: bool
    rated: bool
    kind: str
    problem: str | None

    def to_record(self) -> dict:
        """A JSON-ready dict (None for what is not known)."""
        out = asdict(self)
        out["band_hz"] = None if self.band_hz is None else list(self.band_hz)
        for key in ("rating_window_s", "judder_window_s"):
            out[key] = None if out[key] is None else list(out[key])
        return out


def _clean_span(finite: np.ndarray, gaps: np.ndarray, i0: int, i1: int, lo: int, hi: int) -> tuple[int, int]:
    """Widest [a, b] with lo <= a <= i0, i1 <= b <= hi, all finite, no gap between samples."""
    a = i0
    while a > lo and finite[a - 1] and not gaps[a - 1]:
        a -= 1
    b = i1
    while b < hi and finite[b + 1] and not gaps[b]:
        b += 1
    return a, b


def analyse_launches(record: Record, detection: Detection,
                     settings: AnalysisSettings | None = None) -> list[LaunchResult]:
    """Measure and rate every detected launch (see the module docstring)."""
    from judderlab.vehicle.judder_metrics import rated_judder_metrics
    from judderlab.vehicle.rating import judder_rating

    s = settings or AnalysisSettings()
    t = record.time
    n = t.size
    accel = record.longitudinal_acceleration
    temp = record.housing_temperature
    we, wg = record.engine_speed, record.gearbox_speed
    finite_all = np.isfinite(we) & np.isfinite(wg)
    if accel is not None:
        finite_all &= np.isfinite(accel)
    gap_after = np.zeros(n, dtype=bool)
    gap_after[time_gaps(t)] = True
    pad_n = round(s.pad_s * detection.sample_rate_hz)
    results: list[LaunchResult] = []
    previous: tuple[float, float | None] | None = None  # (end time, housing temp)
    for w in detection.launches:
        problems = [w.problem] if w.problem else []
        p2p = p2p_med = freq = static = None
        band = window = measured = rule = None
        rating = None
        rated = False
        kind = w.kind
        if w.i_lockup is not None and w.kind in ("complete", "cut at start"):
            i0, i1 = w.i_start, w.i_lockup
            if accel is None:
                problems.append("no longitudinal_acceleration channel: not rated")
                kind = "dropped channel"
            elif not np.all(np.isfinite(accel[i0:i1 + 1])):
                bad = np.flatnonzero(~np.isfinite(accel[i0:i1 + 1])) + i0
                problems.append(f"longitudinal_acceleration without data (NaN/inf) during the slip, "
                                f"{t[bad[0]]:.3f} s to {t[bad[-1]]:.3f} s: not rated")
                kind = "dropped channel"
            elif t[i1] - t[i0] < s.min_slip_s:
                problems.append(f"slip of {t[i1] - t[i0]:.3f} s is shorter than {s.min_slip_s} s: not rated")
                kind = "slip too short"
            else:
                # samples before the start go into the filter (they also give the
                # acceleration's take-up level); the rating window ends before lock-up and
                # the filter sees nothing after its end (rated_judder_metrics)
                a, b = _clean_span(finite_all, gap_after, i0, i1, max(0, i0 - pad_n), i1)
                try:
                    m = rated_judder_metrics(t[a:b + 1], accel[a:b + 1], takeup_s=float(t[i0]),
                                             lockup_s=float(t[i1]), moving_at_start=w.kind == "cut at start",
                                             band=s.band_hz, mode_hz=s.mode_hz, search_hz=s.search_hz,
                                             pad_s=s.pad_s)
                except ValueError as exc:  # e.g. the car moved only just before lock-up
                    m = None
                    problems.append(f"rating window not measurable ({exc}): not rated")
                    kind = "slip too short"
                if m is not None:
                    p2p, p2p_med = plain(m.p2p_ms2), plain(m.p2p_median_ms2)
                    freq, static, band = plain(m.frequency_hz), plain(m.static_ms2), m.band_hz
                    window, measured, rule = m.window_s, m.measured_s, m.window_rule
                    if m.status != "ok":
                        problems.append(m.status)
                    if p2p is not None:
                        rating = judder_rating(p2p)
                        rated = True
        housing = None
        if temp is None:
            problems.append("no housing_temperature channel")
        else:
            hi = w.i_lockup if w.i_lockup is not None else w.i_end
            values = temp[w.i_start:hi + 1]
            values = values[np.isfinite(values)]
            if values.size:
                housing = float(np.median(values))
            else:
                problems.append("housing_temperature without data during the slip")
        if housing is None and kind == "complete":
            kind = "no temperature"
        pause = None
        after = False
        if previous is not None:
            pause = w.t_start_s - previous[0]
            long_pause = pause >= s.cooling_pause_s
            if housing is not None and previous[1] is not None:
                after = bool(long_pause and previous[1] - housing >= s.cooling_drop_k)
            else:
                after = bool(long_pause)
        previous = (w.t_end_s, housing)
        complete = w.complete and rated and housing is not None
        results.append(LaunchResult(
            number=w.number, t_start_s=w.t_start_s, t_lockup_s=w.t_lockup_s, slip_time_s=w.slip_time_s,
            accel_p2p_ms2=p2p, accel_p2p_median_ms2=p2p_med, frequency_hz=freq, band_hz=band,
            static_accel_ms2=static, rating_window_s=window, judder_window_s=measured, window_rule=rule,
            rating_note=None if rating is None else rating.note,
            rating_index=None if rating is None else rating.index,
            verdict="not rated" if rating is None else rating.verdict,
            noticed_by=None if rating is None else rating.noticed_by,
            housing_temp_c=housing, face_temp_c=None if housing is None else s.calibration * housing,
            after_cooling=after, pause_s=pause, complete=complete, rated=rated, kind=kind,
            problem="; ".join(problems) if problems and not complete else None))
    return results


def window_of(detection: Detection, number: int) -> LaunchWindow:
    return detection.launches[number - 1]
