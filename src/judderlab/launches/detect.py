"""Launch detection in a long vehicle recording: slip phase, start, lock-up, problems.

A launch, as the thesis's vehicle tests make it (thesis §8.2): the car stands on the grade
with the engine idling and the clutch open; the clutch closes, slips while the car
starts to move, and locks up when engine and gearbox speed synchronise. Only engine
speed ``w_e`` and gearbox speed ``w_g`` are needed to find it.

Definitions (all thresholds are keyword arguments of :func:`detect_launches`):

* **Gear ratio** ``r``: engine speed / gearbox channel when the clutch is locked (1 when
  the gearbox channel is the input-shaft speed; the thesis's pick-up sat on 4th gear).
  Given, or estimated from the locked phases: the mode of ``w_e / w_g`` over samples
  with the gearbox turning (above 20 % of its 99th percentile), found in a histogram of
  0.2 %-wide bins of ``log(w_e / w_g)`` and refined as the median within +-0.5 % of the
  mode; locked phases pile up at ``r``, slip spreads above it.
* **Engine-side gearbox speed** ``w_ge = r w_g``; **slip speed** ``w_e - w_ge``.
* **Moving**: ``w_ge > start_speed`` (default 3 rad/s, ~29 rpm at the engine), with
  dips below it shorter than ``merge_s`` (0.5 s) bridged: as the clutch takes up, the
  gearbox rings on the driveline's flexibility and its speed swings through zero for a
  few tens of ms (and an unsigned pick-up reads a roll-back as a speed).
  **At rest**: ``w_ge <= rest_speed`` (default 0.5 rad/s).
* **Start** of a launch: where the car leaves rest. A rising edge of *moving* that stays
  moving for ``min_moving_s`` (0.2 s); the start is the last *at rest* sample before it
  (searched back up to 3 s), i.e. the instant the gearbox begins to turn.
* **Lock-up**: the first sample after the start from which the slip speed, averaged
  over ``lock_smooth_s`` (0.2 s, centred), stays within ``lock_tolerance`` (default
  2 rad/s, ~19 rpm) while moving, for ``lock_hold_s`` (0.25 s). The average removes the
  torsional oscillation of the damper springs between flywheel and gearbox pick-up that
  goes on after lock-up (for a 10 Hz swing of amplitude A, 0.07 A is left); the hold,
  longer than a judder period at 5 Hz and up, keeps the sticks of stick-slip judder
  from counting as the lock-up. On a slip falling at 70 rad/s^2 the lock-up so found is
  7 ms early.
* **End**: the car back at rest (not *moving*, after the bridging) or the end of the file.

A launch is **complete** when start and lock-up are both observed, with every needed
channel finite and no gap in time from start to lock-up. Otherwise it is reported with a
``kind`` and a ``problem`` text, never dropped:

=================  =========================================================
kind               meaning
=================  =========================================================
``complete``       start and lock-up found, data intact over the slip
``cut at end``     the file ends during slip (no lock-up)
``cut at start``   the file starts while the clutch slips with the car moving
``aborted``        the car returned to rest (or the engine stalled) before lock-up
``dropped channel`` a speed channel has no data (NaN/inf) during the slip
``gap``            the time base jumps (a step > 1.5 x the median step) in the slip
=================  =========================================================

Acceleration and temperature drop-outs are the analysis's concern
(:mod:`judderlab.launches.analysis`), which adds them to the problem text.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from judderlab.errors import InputFileError
from judderlab.io.record import Record, nonfinite_runs, true_runs

__all__ = ["Detection", "LaunchWindow", "detect_launches", "estimate_gear_ratio", "time_gaps"]


@dataclass(frozen=True)
class LaunchWindow:
    """One detected launch (indices into the record; times in s).

    Attributes
    ----------
    number : int
        1-based position in the recording.
    i_start, i_lockup, i_end : int or None
        sample indices of start, lock-up (None if not observed) and end (back at rest or
        the last sample).
    t_start_s, t_lockup_s, t_end_s : float or None
        the same as times. [s]
    kind : str
        ``complete``, ``cut at end``, ``cut at start``, ``aborted``, ``dropped channel``, ``gap``.
    problem : str or None
        what is wrong, in words; None when complete.
    """

    number: int
    i_start: int
    i_lockup: int | None
    i_end: int
    t_start_s: float
    t_lockup_s: float | None
    t_end_s: float
    kind: str
    problem: str | None

    @property
    def complete(self) -> bool:
        return self.kind == "complete"

    @property
    def slip_time_s(self) -> float | None:
        """Lock-up minus start [s]; None without a lock-up."""
        return None if self.t_lockup_s is None else self.t_lockup_s - self.t_start_s


@dataclass(frozen=True)
class Detection:
    """Launches found in a recording, with the gear ratio and the record's defects.

    Attributes
    ----------
    launches : tuple of LaunchWindow
    gear_ratio : float or None
        engine speed / gearbox channel when locked (None: not estimated because the
        gearbox never turns, so there is no launch). [-]
    gear_ratio_source : str
        ``given``, ``estimated from the locked phases`` or why it was not estimated.
    sample_rate_hz : float
        median sample rate. [Hz]
    gaps : tuple of (float, float)
        ``(time before the gap, length of the gap)`` for every step > 1.5 x median. [s]
    nonfinite : dict
        ``{channel: [(t_first, t_last), ...]}`` runs of NaN/inf in the speed channels. [s]
    settings : dict
        the thresholds used (SI).
    """

    launches: tuple[LaunchWindow, ...]
    gear_ratio: float | None
    gear_ratio_source: str
    sample_rate_hz: float
    gaps: tuple[tuple[float, float], ...] = ()
    nonfinite: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)


def time_gaps(time: np.ndarray, factor: float = 1.5) -> np.ndarray:
    """Indices ``i`` where ``time[i+1] - time[i] > factor x`` the median step."""
    steps = np.diff(time)
    if steps.size == 0:
        return np.empty(0, dtype=int)
    return np.flatnonzero(steps > factor * np.median(steps))


def estimate_gear_ratio(engine_speed, gearbox_speed, *, file=None) -> float:
    """Engine / gearbox speed ratio of the locked phases (see the module docstring).

    Raises
    ------
    InputFileError
        when no steady ratio is found (no locked phase): give the ratio instead.
    """
    we = np.asarray(engine_speed, dtype=float)
    wg = np.asarray(gearbox_speed, dtype=float)
    ok = np.isfinite(we) & np.isfinite(wg) & (wg > 0) & (we > 0)
    if np.count_nonzero(ok) < 100:
        raise InputFileError("cannot estimate the gear ratio: fewer than 100 samples with both "
                             "speeds positive; give the gear ratio", file=file, channel="gearbox_speed")
    high = np.percentile(wg[ok], 99)
    turning = ok & (wg > 0.2 * high)
    q = np.log(we[turning] / wg[turning])
    width = math.log(1.002)
    lo, hi = float(q.min()), float(q.max())
    bins = max(math.ceil((hi - lo) / width), 1)
    counts, edges = np.histogram(q, bins=bins, range=(lo, lo + bins * width))
    k = int(np.argmax(counts))
    mode = 0.5 * (edges[k] + edges[k + 1])
    near = np.abs(q - mode) <= math.log(1.005)
    # a locked phase should hold a clear share of the turning samples (here >= 10 %)
    if np.count_nonzero(near) < max(0.1 * q.size, 50):
        raise InputFileError(f"cannot estimate the gear ratio: no steady engine/gearbox speed ratio "
                             f"(the most common ratio {math.exp(mode):.4g} holds only "
                             f"{np.count_nonzero(near)} of {q.size} samples); give the gear ratio",
                             file=file, channel="gearbox_speed")
    return float(math.exp(np.median(q[near])))


def _bridge(mask: np.ndarray, max_gap: int) -> np.ndarray:
    """``mask`` with runs of False shorter than ``max_gap`` between two True runs set True."""
    if max_gap <= 0 or not mask.any():
        return mask
    starts, stops = true_runs(~mask)
    out = mask.copy()
    for a, b in zip(starts, stops):
        if a > 0 and b < mask.size and b - a < max_gap:
            out[a:b] = True
    return out


def _fmt_t(x: float) -> str:
    return f"{x:.3f} s"


GEAR_RATIO_HINT_TOLERANCE = 0.02  # [-] a given ratio this far from the estimate is named as the likely cause


def _hint_gear_ratio(windows, engine_speed, gearbox_speed, given: float, file) -> list:
    """Launches without lock-up under a given gear ratio: name the ratio the recording suggests.

    A wrong ``gear_ratio`` keeps the engine-side gearbox speed away from the engine speed
    and lock-up is never found; when the locked phases of the recording show a ratio more
    than :data:`GEAR_RATIO_HINT_TOLERANCE` away from the given one, each such launch's
    problem says so and names the estimate.
    """
    import dataclasses

    try:
        estimate = estimate_gear_ratio(engine_speed, gearbox_speed, file=file)
    except InputFileError:
        return windows
    if abs(estimate / given - 1.0) <= GEAR_RATIO_HINT_TOLERANCE:
        return windows
    hint = (f"; the gear ratio {given:.4g} given is the likely cause: the recording's locked phases show "
            f"{estimate:.4g} (give --gear-ratio {estimate:.4g}, or leave it out to estimate it)")
    return [dataclasses.replace(w, problem=(w.problem or "") + hint)
            if w.t_lockup_s is None and w.kind in ("cut at end", "aborted") else w for w in windows]


def detect_launches(record: Record, *, gear_ratio: float | None = None, start_speed: float = 3.0,
                    rest_speed: float = 0.5, lock_tolerance: float = 2.0, lock_hold_s: float = 0.25,
                    lock_smooth_s: float = 0.2, min_moving_s: float = 0.2, merge_s: float = 0.5,
                    file=None) -> Detection:
    """Find every launch in a recording of engine and gearbox speed.

    Parameters
    ----------
    record : Record
        with ``time``, ``engine_speed`` and ``gearbox_speed``. [s, rad/s]
    gear_ratio : float, optional
        engine speed / gearbox channel when locked; estimated when not given. [-]
    start_speed, rest_speed : float
        engine-side gearbox speed above which the car moves / at or below which it is
        at rest. [rad/s]
    lock_tolerance : float
        largest averaged slip speed counted as locked. [rad/s]
    lock_hold_s, min_moving_s : float
        how long lock / motion must last to count. [s]
    lock_smooth_s : float
        length of the centred moving average of the slip speed. [s]
    merge_s : float
        dips of the gearbox speed below ``start_speed`` shorter than this are bridged. [s]
    file : str, optional
        for messages.

    Returns
    -------
    Detection
    """
    for name in ("engine_speed", "gearbox_speed"):
        if getattr(record, name) is None:
            raise InputFileError("channel needed for launch detection is missing", file=file, channel=name)
    t = record.time
    n = t.size
    if n < 3:
        raise InputFileError(f"record too short ({n} samples)", file=file, channel="time")
    we = np.asarray(record.engine_speed, dtype=float)
    wg = np.asarray(record.gearbox_speed, dtype=float)
    if gear_ratio is None:
        with np.errstate(invalid="ignore"):
            turning = np.count_nonzero(np.isfinite(wg) & (wg > 0) & np.isfinite(we) & (we > 0))
        if turning < 100:  # the gearbox never turns: no launch, and no ratio to estimate
            return Detection(launches=(), gear_ratio=None, gear_ratio_source="not estimated: the gearbox never turns",
                             sample_rate_hz=1.0 / float(np.median(np.diff(t))),
                             gaps=tuple((float(t[i]), float(t[i + 1] - t[i])) for i in time_gaps(t)))
        r = estimate_gear_ratio(we, wg, file=file)
        source = "estimated from the locked phases"
    else:
        r = float(gear_ratio)
        if not (math.isfinite(r) and r > 0):
            raise ValueError(f"gear_ratio must be a positive number, got {gear_ratio!r}")
        source = "given"
    step = float(np.median(np.diff(t)))
    fs = 1.0 / step
    wge = r * wg
    finite = np.isfinite(we) & np.isfinite(wg)
    with np.errstate(invalid="ignore"):
        moving = finite & (wge > start_speed)
        at_rest = finite & (wge <= rest_speed)
    moving = _bridge(moving, max(round(merge_s * fs), 0))
    stopped = finite & ~moving
    half = max(round(lock_smooth_s * fs / 2), 0)
    slip = np.where(finite, we - wge, 0.0)
    total = np.concatenate(([0.0], np.cumsum(slip)))
    count = np.concatenate(([0], np.cumsum(finite)))
    lo_i = np.clip(np.arange(n) - half, 0, n)
    hi_i = np.clip(np.arange(n) + half + 1, 0, n)
    valid = count[hi_i] - count[lo_i]
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_slip = (total[hi_i] - total[lo_i]) / valid
    locked = moving & finite & (valid == hi_i - lo_i) & (np.abs(mean_slip) <= lock_tolerance)
    gaps = time_gaps(t)
    hold = max(round(lock_hold_s * fs), 1)
    lock_starts, lock_stops = true_runs(locked)
    long_enough = (lock_stops - lock_starts) >= hold
    # a lock run cut by the end of the file still counts when it reaches the end
    long_enough |= (lock_stops == n) & ((lock_stops - lock_starts) >= 1)
    lock_starts = lock_starts[long_enough]
    move_starts, move_stops = true_runs(moving)
    min_move = max(round(min_moving_s * fs), 1)
    stopped_idx = np.flatnonzero(stopped)
    bad_idx = np.flatnonzero(~finite)
    back = round(3.0 * fs)

    def first_after(sorted_idx, i):
        k = int(np.searchsorted(sorted_idx, i, side="left"))
        return int(sorted_idx[k]) if k < sorted_idx.size else None

    windows: list[LaunchWindow] = []
    next_allowed = 0
    for a, b in zip(move_starts, move_stops):
        a, b = int(a), int(b)
        if a < next_allowed:
            continue
        if b - a < min_move and b < n:
            continue
        cut_start = a == 0 or (a > 0 and not finite[a - 1] and not np.any(at_rest[max(0, a - back):a]))
        # the start: last sample at rest before the rising edge
        lo = max(0, a - back)
        rest_before = np.flatnonzero(at_rest[lo:a])
        i_start = lo + int(rest_before[-1]) if rest_before.size else max(a - 1, 0)
        i_lock = first_after(lock_starts, a)
        i_stop = first_after(stopped_idx, a)
        end_of_motion = i_stop if i_stop is not None else n - 1
        if a == 0 and i_lock == 0:
            continue  # the file starts with the car driving, locked: not a launch
        kind, problem = "complete", None
        if i_lock is not None and i_stop is not None and i_lock > i_stop:
            i_lock = None
        if i_lock is None:
            if i_stop is None:
                kind = "cut at end"
                problem = (f"the recording ends during slip at {_fmt_t(t[-1])} (started "
                           f"{_fmt_t(t[i_start])}, no lock-up)")
            else:
                stalled = np.isfinite(we[i_stop]) and we[i_stop] < start_speed
                kind = "aborted"
                problem = (f"aborted: {'the engine stalled' if stalled else 'the car came back to rest'} "
                           f"at {_fmt_t(t[i_stop])} before lock-up (started {_fmt_t(t[i_start])}); "
                           "engine and gearbox speed never synchronised (if every launch reads so, "
                           "check the gear ratio)")
        span_end = i_lock if i_lock is not None else end_of_motion
        if kind == "complete" or kind == "aborted":
            k = first_after(bad_idx, i_start)
            if k is not None and k <= span_end:
                names = [nm for nm, v in (("engine_speed", we), ("gearbox_speed", wg))
                         if not np.all(np.isfinite(v[i_start:span_end + 1]))]
                starts, stops = true_runs(~finite[i_start:span_end + 1])
                where = ", ".join(f"{_fmt_t(t[i_start + s0])} to {_fmt_t(t[i_start + s1 - 1])}"
                                  for s0, s1 in zip(starts[:3], stops[:3]))
                kind = "dropped channel"
                problem = (f"{' and '.join(names)} without data (NaN/inf) during the slip, {where}; "
                           "start or lock-up not reliable")
            g = first_after(gaps, i_start)
            if g is not None and g < span_end:
                kind = "gap"
                problem = (f"gap in time of {t[g + 1] - t[g]:.3f} s after {_fmt_t(t[g])} during the slip "
                           f"(started {_fmt_t(t[i_start])}); samples missing")
        if cut_start and kind == "complete":
            kind = "cut at start"
            problem = (f"the recording starts while the car already moves ({_fmt_t(t[a])}); "
                       "the start of the slip is not observed")
        windows.append(LaunchWindow(
            number=len(windows) + 1, i_start=i_start, i_lockup=i_lock, i_end=end_of_motion,
            t_start_s=float(t[i_start]), t_lockup_s=None if i_lock is None else float(t[i_lock]),
            t_end_s=float(t[end_of_motion]), kind=kind, problem=problem))
        next_allowed = end_of_motion + 1
    nonfinite = {}
    for name, v in (("engine_speed", we), ("gearbox_speed", wg)):
        runs = nonfinite_runs(v)
        if runs:
            nonfinite[name] = [(float(t[s0]), float(t[s1 - 1])) for s0, s1 in runs]
    if source == "given" and any(w.t_lockup_s is None and w.kind in ("cut at end", "aborted") for w in windows):
        windows = _hint_gear_ratio(windows, we, wg, r, file)
    settings = {"start_speed": start_speed, "rest_speed": rest_speed, "lock_tolerance": lock_tolerance,
                    "lock_hold_s": lock_hold_s, "lock_smooth_s": lock_smooth_s, "min_moving_s": min_moving_s,
                    "merge_s": merge_s}
    return Detection(launches=tuple(windows), gear_ratio=r, gear_ratio_source=source, sample_rate_hz=fs,
                     gaps=tuple((float(t[i]), float(t[i + 1] - t[i])) for i in gaps),
                     nonfinite=nonfinite, settings=settings)
