"""Synthetic launch campaigns from the vehicle model: ``judderlab vehicle-synth``.

The thesis's vehicle procedure (digest §10, ZF Sachs PDMF 29): successive launches on a
16 % grade with 1/3 payload, heating the clutch to 140 degC housing temperature, then a
launch after 15 min of cooling at idle. :func:`vehicle_campaign` reproduces it:

1. **Temperatures.** ``n - k`` heating launches with the housing temperature rising
   linearly from ``first_temp_c`` to ``last_temp_c``, then ``k`` after-cooling launches at
   ``cooled_temp_c`` (default 40 degC) after a pause of ``cooling_pause_s`` (900 s). The
   facing temperature is ``calibration x housing`` (2.25, the thesis's calibration).
2. **Friction law per launch** from the material file's conditions:
   :func:`judderlab.friction.thermal_map.friction_map` (linear in T between conditions,
   nearest condition outside their range, flagged ``clamped``) and
   :func:`~judderlab.friction.thermal_map.facing_states` (a facing stressed at X and then
   cooled below 100 degC follows the after-cooling law of X).
3. **Launches** on :func:`judderlab.vehicle.launch.simulate_launches` (C180 preset,
   the default :class:`~judderlab.vehicle.scenario.LaunchScenario` run for 5 s, 1 ms
   output), all in one batch.
4. **Recording** at 1 kHz: per launch ``rest_s`` at rest (engine at the scenario's start
   speed, car held), the simulated launch, then a stop in ``stop_s`` (clutch open, the
   car braked linearly to rest); the pause to the next launch at rest. Sensors: the
   accelerometer reads the kinematic acceleration plus gravity on the grade
   (g sin(atan 0.16) = 1.55 m/s^2), an offset and white noise; the pick-ups read engine
   and gearbox speed plus white noise; the housing thermocouple the housing temperature
   (constant over each launch, linear between launches) plus noise.
5. **Truth** per launch, from the model's own result (:class:`~judderlab.vehicle.launch.LaunchResult`,
   clean signals): start (the car starts to move) and lock-up (the clutch's last stick)
   on the recording's clock, p2p and frequency of
   :func:`~judderlab.vehicle.judder_metrics.judder_metrics` with the band centred on the
   first slipping mode, the Table 2 rating, temperatures, law, after-cooling, status;
   and ``t_takeup_s``, ``p2p_slip_ms2``, ``frequency_slip_hz``: the same metrics over the
   slip phase as a recording shows it, from clutch take-up (the gearbox starts to turn,
   ~0.1 s before the car moves) to lock-up (:func:`_slip_phase_metrics`). Without
   self-excited judder the take-up shock rings the driveline in that first 0.1 s, so
   ``p2p_slip_ms2`` can exceed the model's ``p2p_ms2`` (C180 with F6 at 150 degC: 1.07
   against 0.66 m/s^2); with judder they agree.

:func:`synthesise_campaign_files` writes the recording (CSV/MDF4/TDMS by suffix, via the
io writers, atomic, never overwriting unless told) and the truth beside it as
``<stem>.truth.json`` (with the judderlab version and the material file's SHA-256) and
``<stem>.truth.csv``. ``model="signal"`` uses the kinematic signal model of
:mod:`judderlab.launches.synth` instead (prescribed judder, no friction law).
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass
from os import fspath
from pathlib import Path

import numpy as np

from judderlab.provenance import plain
from judderlab.vehicle.preset import GRAVITY

__all__ = ["SensorSettings", "synthesise_campaign_files", "vehicle_campaign"]


@dataclass(frozen=True)
class SensorSettings:
    """Sensor and timeline settings of a vehicle-model campaign (SI)."""

    accel_offset: float = 0.05   # accelerometer offset [m/s^2]
    accel_noise: float = 0.03    # [m/s^2], standard deviation
    speed_noise: float = 0.05    # [rad/s]
    temp_noise: float = 0.1      # [K]
    rest_s: float = 3.0          # at rest before each launch [s]
    stop_s: float = 3.0          # braking to rest after the simulated launch [s]
    interval_s: float = 40.0     # launch to launch in the heating sequence [s]
    cooling_pause_s: float = 900.0


def _default_material():
    from judderlab.friction.materials import load_material, shipped_material_paths

    path = next(p for p in shipped_material_paths() if p.stem == "gregori2010_F6")
    return load_material(path), path


def vehicle_campaign(material=None, *, n_launches: int = 30, after_cooling: int = 1, first_temp_c: float = 60.0,
                     last_temp_c: float = 140.0, cooled_temp_c: float = 40.0, calibration: float = 2.25,
                     vehicle=None, scenario=None, sensors: SensorSettings | None = None, seed: int = 0,
                     progress=None):
    """Simulate a heating campaign with the vehicle model; ``(Record, truth rows)``.

    Parameters
    ----------
    material : Material, optional
        default: the thesis's F6 (shipped).
    n_launches, after_cooling : int
        launches in all, and how many of them (the last) follow the cooling pause.
    first_temp_c, last_temp_c, cooled_temp_c : float
        housing temperatures of the first and last heating launch and after cooling. [degC]
    calibration : float
        facing / housing temperature. [-]
    vehicle : VehicleParameters, optional
        default ``judderlab.vehicle.preset.c180()``.
    scenario : LaunchScenario, optional
    sensors : SensorSettings, optional
    seed : int
    progress : callable, optional
        ``progress(done, total)`` over the launches (a progress bar).

    Returns
    -------
    (Record, list of dict)
    """
    from judderlab.friction.thermal_map import facing_states, friction_map
    from judderlab.io.record import Record
    from judderlab.vehicle.launch import LaunchCase, simulate_launches
    from judderlab.vehicle.preset import c180
    from judderlab.vehicle.scenario import LaunchScenario

    if not 0 <= after_cooling < n_launches:
        raise ValueError(f"after_cooling must be in 0 .. n_launches - 1, got {after_cooling} of {n_launches}")
    material = material if material is not None else _default_material()[0]
    vehicle = vehicle or c180()
    # 5 s rather than the scenario's default 3.5 s: a slipping after-cooling launch locks
    # up only after ~3.3 s, and the recording should show it locked for a while
    scenario = scenario or LaunchScenario(t_end=5.0)
    s = sensors or SensorSettings()
    sim_s = scenario.t_end
    if s.interval_s < s.rest_s + sim_s + s.stop_s + 1.0:
        raise ValueError(f"interval_s {s.interval_s} s is shorter than a launch ({s.rest_s + sim_s + s.stop_s} s + 1 s)")
    heating = n_launches - after_cooling
    housing = [first_temp_c + (last_temp_c - first_temp_c) * k / max(heating - 1, 1) for k in range(heating)]
    housing += [cooled_temp_c] * after_cooling
    face = np.asarray(housing) * calibration
    fmap = friction_map(material)
    applies, _ = facing_states(face, fmap.stress_temperatures, cooled_below=fmap.cooled_below,
                               stress_margin=fmap.stress_margin)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # clamped temperatures are reported per launch in the truth
        laws, labels, clamped = fmap.laws_at(face, applies)
    results = simulate_launches(vehicle, [LaunchCase(law, label=f"launch{k + 1}") for k, law in enumerate(laws)],
                                scenario, progress=progress)

    dt = scenario.output_interval
    fs = 1.0 / dt
    starts = []
    t = 5.0
    for k in range(n_launches):
        if k == heating and after_cooling:
            t += s.cooling_pause_s - s.interval_s
        starts.append(t)
        t += s.interval_s
    t_first = starts[0] - s.rest_s
    n = round((starts[-1] + sim_s + s.stop_s + 5.0 - t_first) * fs) + 1
    time = t_first + dt * np.arange(n)
    w_idle = float(results[0].series["engine_speed"][0])
    engine = np.full(n, w_idle)
    gearbox = np.zeros(n)
    accel = np.zeros(n)
    truth = []
    for k, (t0, r) in enumerate(zip(starts, results)):
        i0 = round((t0 - t_first) * fs)
        m = len(r.t)
        engine[i0:i0 + m] = r.series["engine_speed"]
        gearbox[i0:i0 + m] = r.series["gearbox_speed"]
        accel[i0:i0 + m] = r.series["acceleration"]
        # the stop: clutch open, engine back to its start speed, the car braked to rest
        stop_n = round(s.stop_s * fs)
        j = i0 + m
        ramp = 1.0 - np.arange(1, stop_n + 1) / stop_n
        w_end, e_end = float(r.series["gearbox_speed"][-1]), float(r.series["engine_speed"][-1])
        gearbox[j:j + stop_n] = w_end * ramp
        engine[j:j + stop_n] = w_idle + (e_end - w_idle) * ramp
        v_end = float(r.series["vehicle_speed"][-1])
        accel[j:j + stop_n] = -v_end / s.stop_s
        j_rating = r.rating
        slip = _slip_phase_metrics(r)
        truth.append({
            "number": k + 1,
            "t_start_s": None if r.motion_start_s is None else float(time[i0] + r.motion_start_s),
            "t_lockup_s": None if r.lockup_time_s is None else float(time[i0] + r.lockup_time_s),
            "p2p_ms2": r.accel_p2p_ms2,
            "frequency_hz": None if r.judder is None else plain(r.judder.frequency_hz),
            "rating_note": None if j_rating is None else j_rating.note,
            "rating_index": None if j_rating is None else j_rating.index,
            "verdict": None if j_rating is None else j_rating.verdict,
            "housing_temp_c": float(housing[k]), "face_temp_c": float(face[k]),
            "law": str(getattr(r, "law", "")), "condition": labels[k], "clamped": bool(clamped[k]),
            "after_cooling": bool(k >= heating), "status": r.status, "stick_count": int(r.stick_count),
            "mode_hz": float(r.mode_hz),
            "t_takeup_s": None if slip is None else float(time[i0] + slip["t_takeup_s"]),
            "p2p_slip_ms2": None if slip is None else slip["p2p_ms2"],
            "frequency_slip_hz": None if slip is None else slip["frequency_hz"],
        })
    rng = np.random.default_rng(seed)
    # the housing temperature holds over each launch and changes linearly between launches
    knots_t = [x for t0 in starts for x in (t0, t0 + sim_s)]
    knots_T = [x for T in housing for x in (T, T)]
    temperature = np.interp(time, knots_t, knots_T) + rng.normal(0.0, s.temp_noise, n)
    measured = accel + GRAVITY * math.sin(vehicle.grade_angle) + s.accel_offset + rng.normal(0.0, s.accel_noise, n)
    record = Record(time=time, engine_speed=engine + rng.normal(0.0, s.speed_noise, n),
                    gearbox_speed=np.maximum(gearbox + rng.normal(0.0, s.speed_noise, n), 0.0),
                    longitudinal_acceleration=measured, housing_temperature=temperature)
    return record, truth


def _slip_phase_metrics(result, rest_speed: float = 0.5):
    """Judder metrics of the clean acceleration over the whole slip phase.

    The model's own metrics (``LaunchResult.judder``) start at the road breakaway (the
    car starts to move), which a recording of speeds cannot see; a recording shows the
    gearbox start to turn as the clutch takes up, the shafts winding up ~0.1 s before the
    car moves. This window, from the first sample with the clean gearbox speed above
    ``rest_speed`` [rad/s] (the detector's start on noise-free data) to the model's
    lock-up, is what :mod:`judderlab.launches` measures; same band (half an octave
    around the first slipping mode) and amplitude definition. None without a lock-up.
    """
    from judderlab.vehicle.judder_metrics import judder_metrics

    if result.lockup_time_s is None or result.status != "ok":
        return None
    t = result.t
    turning = np.flatnonzero(result.series["gearbox_speed"] > rest_speed)
    if turning.size == 0:
        return None
    t0 = float(t[max(int(turning[0]) - 1, 0)])
    if result.lockup_time_s - t0 < 0.3:
        return None
    m = judder_metrics(t, result.series["acceleration"], window=(t0, float(result.lockup_time_s)),
                       mode_hz=float(result.mode_hz))
    return {"t_takeup_s": t0, "p2p_ms2": float(m.p2p_ms2),
            "frequency_hz": plain(m.frequency_hz)}


def _truth_csv(rows) -> str:
    import csv
    import io

    keys = list(rows[0]) if rows else []
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(keys)
    for row in rows:
        writer.writerow(["" if row[k] is None else (repr(row[k]) if isinstance(row[k], float) else row[k])
                         for k in keys])
    return buffer.getvalue()


def synthesise_campaign_files(out: Path, *, material=None, n_launches: int = 30, after_cooling: int = 1,
                              first_temp_c: float = 60.0, last_temp_c: float = 140.0, calibration: float = 2.25,
                              model: str = "vehicle", seed: int = 0, overwrite: bool = False, progress=None):
    """Write a synthetic campaign recording and its truth; ``(truth rows, written paths)``.

    Raises
    ------
    ModelError
        ``out`` exists (without ``overwrite``), or an unknown suffix.
    """
    from judderlab import __version__
    from judderlab.atomic import write_text_atomic
    from judderlab.errors import ModelError
    from judderlab.io import format_of, write

    out = Path(out)
    try:
        format_of(out)
    except ValueError as exc:
        raise ModelError(str(exc), field="--out") from None
    truth_json = out.with_name(out.stem + ".truth.json")
    truth_csv = out.with_name(out.stem + ".truth.csv")
    for path in (out, truth_json, truth_csv):
        if path.exists() and not overwrite:
            raise ModelError(f"{path} exists; not overwriting (pass --overwrite)", field="--out")
    inputs = {}
    if model == "vehicle":
        from judderlab.friction.materials import load_material

        if material is None:
            mat, path = _default_material()
        else:
            mat, path = load_material(material), Path(material)
        from judderlab.provenance import sha256_of

        inputs = {"material": {"name": mat.name, "path": fspath(path), "sha256": sha256_of(path)}}
        record, truth = vehicle_campaign(mat, n_launches=n_launches, after_cooling=after_cooling,
                                         first_temp_c=first_temp_c, last_temp_c=last_temp_c,
                                         calibration=calibration, seed=seed, progress=progress)
        description = "C180 launch model (judderlab.vehicle.launch.simulate_launches)"
    else:
        from judderlab.launches.synth import heating_campaign, synthetic_launch_record
        from judderlab.vehicle.rating import judder_rating

        specs = heating_campaign(n_launches, seed=seed, after_cooling=after_cooling, first_temp_c=first_temp_c,
                                 last_temp_c=last_temp_c)
        record, truth = synthetic_launch_record(specs, seed=seed + 1)
        for k, row in enumerate(truth):
            rating = judder_rating(row["p2p_ms2"])
            row.update(number=k + 1, rating_note=rating.note, rating_index=rating.index, verdict=rating.verdict,
                       face_temp_c=calibration * row["housing_temp_c"])
        description = "kinematic signal model with prescribed judder (judderlab.launches.synth)"
    write(out, record, overwrite=overwrite)
    info = {"judderlab": __version__, "command": "judderlab vehicle-synth", "model": description,
            "recording": fspath(out), "seed": seed, "calibration": calibration, "inputs": inputs,
            "launches": truth}
    write_text_atomic(truth_json, json.dumps(info, indent=2) + "\n")
    write_text_atomic(truth_csv, _truth_csv(truth))
    return truth, [out, truth_json, truth_csv]
