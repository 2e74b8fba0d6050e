"""Synthetic launch recordings with known truth (kinematic profiles + a judder sinusoid).

The thesis's vehicle tests (thesis ch. 8 and annex) log engine speed (flywheel ring gear), gearbox
speed, seat longitudinal acceleration and clutch-housing temperature at 1 kHz during
successive launches on a 16 % grade. :func:`synthetic_launch_record` builds such a
recording from prescribed profiles, so that every number the analysis must recover is
known exactly. It is a *signal* model, not a dynamic one (the launch dynamics are the
vehicle model's job, :mod:`judderlab.vehicle`); it is what the tests and the benchmark of
:mod:`judderlab.launches` run on.

Per launch (times relative to the slip start ``t_s``; slip lasts ``T``; ``tau = (t -
t_s)/T``), speeds on the engine side of the clutch (the gearbox channel is the
engine-side speed divided by ``gear_ratio``):

* rest before: engine at idle ``w_idle``, gearbox 0, vehicle at rest on the grade;
* slip (0 <= tau <= 1): engine ``w_idle + (w_lock - w_idle) tau``; gearbox (engine side)
  ``w_lock tau^1.2`` plus the judder's speed oscillation; the slip speed
  ``w_idle (1 - tau) + w_lock (tau - tau^1.2)`` falls monotonically to 0 at lock-up;
* locked drive for ``drive_s``: both ``w_lock + alpha (t - t_lock)``;
* stop for ``stop_s``: clutch open, engine back to idle, gearbox speed falls linearly to 0.

Vehicle acceleration = (d/dt gearbox speed, engine side) x wheel radius / overall
ratio (engine to wheel), plus gravity on the grade ``g sin(atan(grade))`` (16 %:
1.55 m/s^2), an accelerometer offset, white noise, and the judder: ``A sin(2 pi f (t -
t_s) + phase)`` during slip with a raised-cosine rise over the first ``rise_s`` and an
exponential decay (``decay_s``) after lock-up. The truth peak-to-peak is ``2 A``.

Housing temperature: linear between knots ``T_k - heat/2`` at each slip start and
``T_k + heat/2`` at each lock-up, so its median over the slip is ``T_k`` exactly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace

import numpy as np

from judderlab.io.record import Record
from judderlab.units import GRAVITY

__all__ = [
    "GRAVITY",
    "LaunchSpec",
    "SyntheticSettings",
    "cut_record",
    "drop_channel",
    "heating_campaign",
    "rating_edges",
    "remove_span",
    "synthetic_launch_record",
]

from judderlab.units import RPM  # noqa: E402  [rad/s] per rpm


@dataclass(frozen=True)
class LaunchSpec:
    """One synthetic launch.

    Attributes
    ----------
    t_start_s : float
        slip start. [s]
    p2p_ms2 : float
        peak-to-peak of the judder acceleration (2 A). [m/s^2]
    frequency_hz : float
        judder frequency. [Hz]
    housing_temp_c : float
        clutch-housing temperature at mid-slip. [degC]
    slip_s : float
        slip duration. [s]
    after_cooling : bool
        whether the campaign calls this an after-cooling launch (truth only).
    phase : float
        judder phase at slip start. [rad]
    """

    t_start_s: float
    p2p_ms2: float
    frequency_hz: float = 10.0
    housing_temp_c: float = 80.0
    slip_s: float = 1.5
    after_cooling: bool = False
    phase: float = 0.0


@dataclass(frozen=True)
class SyntheticSettings:
    """Vehicle and sensor settings of a synthetic recording (SI; temperatures degC)."""

    sample_rate_hz: float = 1000.0
    gear_ratio: float = 1.0          # engine speed / gearbox channel when locked [-]
    idle_speed: float = 800 * RPM    # [rad/s]
    lock_speed: float = 1300 * RPM   # engine speed at lock-up [rad/s]
    drive_accel: float = 20.0        # engine acceleration while locked [rad/s^2]
    drive_s: float = 3.0             # locked drive after lock-up [s]
    stop_s: float = 3.0              # deceleration to rest [s]
    wheel_radius: float = 0.31       # [m]
    overall_ratio: float = 12.0      # engine to wheel, 1st gear x final drive [-]
    grade: float = 0.16              # road grade (rise / run) [-]
    accel_offset: float = 0.05       # accelerometer offset [m/s^2]
    accel_noise: float = 0.03        # white noise, standard deviation [m/s^2]
    speed_noise: float = 0.05        # pick-up noise, standard deviation [rad/s]
    temp_noise: float = 0.1          # thermocouple noise [K]
    heat_per_launch: float = 2.0     # housing temperature rise over one slip [K]
    rise_s: float = 0.2              # judder build-up at slip start [s]
    decay_s: float = 0.08            # judder decay time constant after lock-up [s]
    lead_s: float = 3.0              # recording before the first launch [s]
    tail_s: float = 3.0              # recording after the last launch's stop [s]


def _gearbox_engine_side(tau, w_lock):
    return w_lock * np.power(np.clip(tau, 0.0, 1.0), 1.2)


def synthetic_launch_record(launches: Sequence[LaunchSpec], settings: SyntheticSettings | None = None,
                            *, seed: int = 0, pedal: bool = False) -> tuple[Record, list[dict]]:
    """A launch recording and its truth, one truth dict per launch.

    Parameters
    ----------
    launches : sequence of LaunchSpec
        in time order; each must start after the previous one has stopped.
    settings : SyntheticSettings, optional
    seed : int
        seed of the sensor noise.
    pedal : bool
        also write a pedal channel (0.3 from 0.2 s before slip to the stop, else 0).

    Returns
    -------
    (Record, list of dict)
        the recording (canonical vehicle channels, SI) and per launch: ``t_start_s``,
        ``t_lockup_s``, ``slip_time_s``, ``p2p_ms2``, ``frequency_hz``,
        ``housing_temp_c``, ``after_cooling``.
    """
    s = settings or SyntheticSettings()
    if not launches:
        raise ValueError("need at least one launch")
    ends = [L.t_start_s + L.slip_s + s.drive_s + s.stop_s for L in launches]
    for k in range(1, len(launches)):
        if launches[k].t_start_s <= ends[k - 1] + 0.5:
            raise ValueError(f"launch {k + 1} starts at {launches[k].t_start_s} s, before launch {k} "
                             f"has stopped ({ends[k - 1]:.3f} s) plus 0.5 s")
    dt = 1.0 / s.sample_rate_hz
    t_first = launches[0].t_start_s - s.lead_s
    n = round((ends[-1] + s.tail_s - t_first) / dt) + 1
    t = t_first + dt * np.arange(n)
    w_engine = np.full(n, s.idle_speed)
    w_gear = np.zeros(n)            # engine side
    judder = np.zeros(n)
    pedal_values = np.zeros(n)
    smooth_gear = np.zeros(n)     # engine side, without the judder's oscillation
    knots_t, knots_temp = [], []
    to_vehicle = s.wheel_radius / s.overall_ratio
    truth = []
    for L in launches:
        t_lock = L.t_start_s + L.slip_s
        t_drive_end = t_lock + s.drive_s
        t_stop = t_drive_end + s.stop_s
        # work on the launch's own samples only (long recordings, many launches)
        i0 = int(np.searchsorted(t, L.t_start_s - 0.2))
        i1 = int(np.searchsorted(t, t_stop))
        tl = t[i0:i1]
        slip = (tl >= L.t_start_s) & (tl < t_lock)
        tau = (tl[slip] - L.t_start_s) / L.slip_s
        we, wg = w_engine[i0:i1], w_gear[i0:i1]
        we[slip] = s.idle_speed + (s.lock_speed - s.idle_speed) * tau
        wg[slip] = _gearbox_engine_side(tau, s.lock_speed)
        drive = (tl >= t_lock) & (tl < t_drive_end)
        we[drive] = s.lock_speed + s.drive_accel * (tl[drive] - t_lock)
        wg[drive] = we[drive]
        stop = (tl >= t_drive_end) & (tl < t_stop)
        w_top = s.lock_speed + s.drive_accel * s.drive_s
        wg[stop] = w_top * (1.0 - (tl[stop] - t_drive_end) / s.stop_s)
        smooth_gear[i0:i1] = wg
        pedal_values[i0:i1][tl < t_drive_end] = 0.3
        # judder: build-up, steady during slip, decay after lock-up
        a = L.p2p_ms2 / 2.0
        rel = tl - L.t_start_s
        envelope = 0.5 - 0.5 * np.cos(np.pi * np.clip(rel / s.rise_s, 0.0, 1.0))
        after = tl >= t_lock
        envelope[after] = np.exp(-np.minimum(tl[after] - t_lock, 50 * s.decay_s) / s.decay_s)
        active = (rel >= 0) & (tl < t_lock + 10 * s.decay_s)
        phase = 2 * np.pi * L.frequency_hz * rel + L.phase
        judder[i0:i1][active] += a * envelope[active] * np.sin(phase[active])
        # the judder's speed oscillation (engine side) during slip: a / (2 pi f) / to_vehicle
        wg[slip] += (a * envelope[slip] / (2 * np.pi * L.frequency_hz) / to_vehicle
                     * -np.cos(phase[slip])) * np.sin(np.pi * tau) ** 0.5
        knots_t += [L.t_start_s, t_lock]
        knots_temp += [L.housing_temp_c - s.heat_per_launch / 2, L.housing_temp_c + s.heat_per_launch / 2]
        truth.append({"t_start_s": float(L.t_start_s), "t_lockup_s": float(t_lock),
                      "slip_time_s": float(L.slip_s), "p2p_ms2": float(L.p2p_ms2),
                      "frequency_hz": float(L.frequency_hz), "housing_temp_c": float(L.housing_temp_c),
                      "after_cooling": bool(L.after_cooling)})
    rng = np.random.default_rng(seed)
    vehicle_accel = np.gradient(smooth_gear, dt) * to_vehicle
    accel = (GRAVITY * math.sin(math.atan(s.grade)) + s.accel_offset + vehicle_accel + judder
             + rng.normal(0.0, s.accel_noise, n))
    temp = np.interp(t, knots_t, knots_temp) + rng.normal(0.0, s.temp_noise, n)
    engine = w_engine + rng.normal(0.0, s.speed_noise, n)
    gearbox = np.maximum(w_gear + rng.normal(0.0, s.speed_noise, n), 0.0) / s.gear_ratio
    columns = {"time": t, "engine_speed": engine, "gearbox_speed": gearbox,
                   "longitudinal_acceleration": accel, "housing_temperature": temp}
    if pedal:
        columns["pedal"] = pedal_values
    return Record(**columns), truth


def heating_campaign(n_launches: int = 30, *, seed: int = 0, interval_s: float = 40.0,
                     first_temp_c: float = 60.0, last_temp_c: float = 140.0,
                     cooling_pause_s: float = 900.0, after_cooling: int = 1,
                     amplitude_range: tuple[float, float] = (0.3, 3.2),
                     frequency_range: tuple[float, float] = (8.5, 13.0),
                     edge_margin: float = 0.0) -> list[LaunchSpec]:
    """Successive launches heating the clutch, then launches after a cooling pause.

    ``n_launches - after_cooling`` launches every ``interval_s`` with the housing
    temperature rising linearly from ``first_temp_c`` to ``last_temp_c``, then
    ``after_cooling`` launches after a pause of ``cooling_pause_s`` (thesis: 15 min at
    idle) at a housing temperature 40 K below the last. Amplitudes and frequencies are
    drawn (seeded) from the ranges; slip times from 1.2-2.0 s. ``edge_margin`` > 0
    redraws an amplitude until it lies at least that fraction away from every Table 2
    edge (:func:`rating_edges`), so that a measurement within the margin rates the same.
    """
    rng = np.random.default_rng(seed)
    edges = np.asarray(rating_edges())

    def amplitude():
        while True:
            a = float(rng.uniform(*amplitude_range))
            if edge_margin <= 0 or np.all(np.abs(a - edges) >= edge_margin * edges):
                return a

    heating = n_launches - after_cooling
    specs = []
    t = 5.0
    for k in range(n_launches):
        if k < heating:
            temp = first_temp_c + (last_temp_c - first_temp_c) * (k / max(heating - 1, 1))
            cooled = False
        else:
            t += cooling_pause_s - interval_s
            temp = last_temp_c - 40.0
            cooled = True
        specs.append(LaunchSpec(t_start_s=t, p2p_ms2=amplitude(),
                                frequency_hz=float(rng.uniform(*frequency_range)),
                                housing_temp_c=float(temp), slip_s=float(rng.uniform(1.2, 2.0)),
                                after_cooling=cooled, phase=float(rng.uniform(0, 2 * np.pi))))
        t += interval_s
    return specs


def rating_edges() -> tuple[float, ...]:
    """Amplitudes where the Table 2 rating (note or index) changes. [m/s^2]

    The note changes at the midpoints of the gaps between bands (0.45, 0.75, ... 3.55);
    the index also at the midpoints of the bands of notes 2.5 (1.25) and 3.5 (2.4), see
    :mod:`judderlab.vehicle.rating`.
    """
    from judderlab.vehicle.rating import TABLE2_MAX, TABLE2_MIN

    notes = [(hi + lo) / 2 for hi, lo in zip(TABLE2_MAX[:-1], TABLE2_MIN[1:])]
    splits = [(TABLE2_MIN[k] + TABLE2_MAX[k]) / 2 for k in (3, 5)]
    return tuple(sorted(notes + splits))


def drop_channel(record: Record, channel: str, t0: float, t1: float) -> Record:
    """The record with ``channel`` set to NaN for ``t0 <= t < t1`` (a sensor drop-out)."""
    values = np.array(getattr(record, channel), dtype=float)
    values[(record.time >= t0) & (record.time < t1)] = np.nan
    return replace(record, **{channel: values})


def cut_record(record: Record, t_end: float) -> Record:
    """The record up to ``t_end`` (a file that ends early)."""
    return record.slice(0, int(np.searchsorted(record.time, t_end)))


def remove_span(record: Record, t0: float, t1: float) -> Record:
    """The record without the samples in ``t0 <= t < t1`` (a gap in time)."""
    keep = ~((record.time >= t0) & (record.time < t1))
    return Record(**{c: getattr(record, c)[keep] for c in record.channels})


def truth_dict(spec: LaunchSpec) -> dict:
    return asdict(spec)
