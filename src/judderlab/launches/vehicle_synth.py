"""Synthetic launch campaigns from the vehicle model: ``judderlab vehicle-synth``.

The thesis's vehicle procedure (thesis §8.2, ZF Sachs PDMF 29): successive launches on a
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
3. **Launches** on :func:`judderlab.vehicle.launch.simulate_launches` (the C180 preset
   or any vehicle, e.g. of a vehicle file; the default
   :class:`~judderlab.vehicle.scenario.LaunchScenario` or the vehicle file's ``[launch]``
   table, run for at least 5 s, 1 ms output), all in one batch.
4. **Recording** at 1 kHz: per launch ``rest_s`` at rest (engine at the scenario's start
   speed, car held), the simulated launch, then a stop in ``stop_s`` (clutch open, the
   car braked linearly to rest); the pause to the next launch at rest. Sensors: the
   accelerometer reads the kinematic acceleration plus gravity on the grade
   (g sin(atan 0.16) = 1.55 m/s^2), an offset and white noise; the pick-ups read engine
   and gearbox speed plus white noise; the housing thermocouple the housing temperature
   (constant over each launch, linear between launches) plus noise.
5. **Truth** per launch, from the model's own result (:class:`~judderlab.vehicle.launch.LaunchResult`,
   clean signals), on the recording's clock: ``t_takeup_s`` (clutch take-up, the gearbox
   starts to turn: what the launch detector finds as the start), ``t_start_s`` (the car
   starts to move: the road's breakaway) and ``t_lockup_s`` (the clutch's last stick);
   p2p and frequency in the **rating window** every launch rating uses
   (:func:`judderlab.vehicle.judder_metrics.rating_window`, the same that ``judderlab
   launch`` and ``judderlab rate`` use) with the band centred on the first slipping
   mode, ``rating_window_s``, ``judder_window_s`` (the part measured) and ``window_rule``;
   the Table 2 rating,
   temperatures, law, after-cooling, status.

:func:`synthesise_campaign_files` writes the recording (CSV/MDF4/TDMS by suffix, via the
io writers, atomic, never overwriting unless told) and the truth beside it as
``<stem>.truth.json`` (with the judderlab version and the material file's SHA-256) and
``<stem>.truth.csv``; the vehicle (file with SHA-256, or preset) is recorded in the truth's
``inputs``. ``model="signal"`` uses the kinematic signal model of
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
from judderlab.units import GRAVITY
from judderlab.vehicle.scenario import campaign_scenario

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
    from pathlib import Path

    from judderlab.friction.materials import load_material

    material = load_material("F6")
    return material, Path(material.file)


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
        default ``LaunchScenario()``; run for at least 5 s (``t_end`` raised to 5 s if
        shorter: a slipping after-cooling launch locks up only after ~3.3 s, and the
        recording should show it locked for a while).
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
    from judderlab.vehicle.judder_metrics import takeup_time
    from judderlab.vehicle.launch import LaunchCase, simulate_launches
    from judderlab.vehicle.preset import c180

    if not 0 <= after_cooling < n_launches:
        raise ValueError(f"after_cooling must be in 0 .. n_launches - 1, got {after_cooling} of {n_launches}")
    material = material if material is not None else _default_material()[0]
    vehicle = vehicle or c180()
    scenario = campaign_scenario(scenario)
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
        takeup = takeup_time(r.t, r.series["gearbox_speed"])
        truth.append({
            "number": k + 1,
            "t_start_s": None if r.motion_start_s is None else float(time[i0] + r.motion_start_s),
            "t_lockup_s": None if r.lockup_time_s is None else float(time[i0] + r.lockup_time_s),
            "t_takeup_s": None if takeup is None else float(time[i0] + takeup),
            "p2p_ms2": r.accel_p2p_ms2,
            "frequency_hz": None if r.judder is None else plain(r.judder.frequency_hz),
            "rating_window_s": None if r.judder is None else [float(time[i0] + x) for x in r.judder.window_s],
            "judder_window_s": None if r.judder is None else [float(time[i0] + x) for x in r.judder.measured_s],
            "window_rule": None if r.judder is None else r.judder.window_rule,
            "rating_note": None if j_rating is None else j_rating.note,
            "rating_index": None if j_rating is None else j_rating.index,
            "verdict": None if j_rating is None else j_rating.verdict,
            "housing_temp_c": float(housing[k]), "face_temp_c": float(face[k]),
            "law": str(getattr(r, "law", "")), "condition": labels[k], "clamped": bool(clamped[k]),
            "after_cooling": bool(k >= heating), "status": r.status, "stick_count": int(r.stick_count),
            "mode_hz": float(r.mode_hz),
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


def _csv_cell(value) -> str:
    """A truth value as CSV text: floats exact (repr), lists space-separated, None empty."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return " ".join(_csv_cell(v) for v in value)
    return str(value)


def _truth_csv(rows) -> str:
    import csv
    import io

    keys = list(rows[0]) if rows else []
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(keys)
    for row in rows:
        writer.writerow([_csv_cell(row[k]) for k in keys])
    return buffer.getvalue()


def synthesise_campaign_files(out: Path, *, material=None, n_launches: int = 30, after_cooling: int = 1,
                              first_temp_c: float = 60.0, last_temp_c: float = 140.0, calibration: float = 2.25,
                              model: str = "vehicle", seed: int = 0, overwrite: bool = False, progress=None,
                              vehicle=None, scenario=None, vehicle_input: dict | None = None):
    """Write a synthetic campaign recording and its truth; ``(truth rows, written paths)``.

    Parameters
    ----------
    out : Path
        the recording (format from the suffix).
    material : path, optional
        material file (default: the thesis's F6, shipped).
    vehicle, scenario : VehicleParameters, LaunchScenario, optional
        the vehicle and launch (default: the C180 preset, the default scenario), e.g.
        :func:`judderlab.vehicle.preset.load_launch` of a vehicle file.
    vehicle_input : dict, optional
        how the vehicle was given, recorded as ``inputs.vehicle`` in the truth's
        provenance (e.g. ``{"path": ..., "sha256": ...}`` or ``{"preset": "c180"}``);
        the vehicle's name is added.
    n_launches, after_cooling, first_temp_c, last_temp_c, calibration, seed, progress :
        see :func:`vehicle_campaign`.
    model : "vehicle" or "signal"
    overwrite : bool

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
        raise ModelError(str(exc), field="out") from None
    truth_json = out.with_name(out.stem + ".truth.json")
    truth_csv = out.with_name(out.stem + ".truth.csv")
    for path in (out, truth_json, truth_csv):
        if path.exists() and not overwrite:
            raise ModelError(f"{path} exists; not overwriting (pass --overwrite)", field="out")
    inputs, extra = {}, {}
    if model == "vehicle":
        from judderlab.friction.materials import load_material

        if material is None:
            mat, path = _default_material()
        else:
            mat, path = load_material(material), Path(material)
        from judderlab.provenance import sha256_of

        from judderlab.vehicle.preset import c180

        from judderlab.vehicle.launch import _scenario_meta

        if vehicle is None:
            vehicle, vehicle_input = c180(), vehicle_input or {"preset": "c180"}
        scenario = campaign_scenario(scenario)
        inputs = {"material": {"name": mat.name, "path": fspath(path), "sha256": sha256_of(path)},
                  "vehicle": {"name": vehicle.name, **(vehicle_input or {})}}
        extra = {"scenario": _scenario_meta(scenario)}
        record, truth = vehicle_campaign(mat, n_launches=n_launches, after_cooling=after_cooling,
                                         first_temp_c=first_temp_c, last_temp_c=last_temp_c,
                                         calibration=calibration, vehicle=vehicle, scenario=scenario, seed=seed,
                                         progress=progress)
        description = f"{vehicle.name} launch model (judderlab.vehicle.launch.simulate_launches)"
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
            "recording": fspath(out), "seed": seed, "calibration": calibration, "inputs": inputs, **extra,
            "launches": truth}
    write_text_atomic(truth_json, json.dumps(info, indent=2) + "\n")
    write_text_atomic(truth_csv, _truth_csv(truth))
    return truth, [out, truth_json, truth_csv]
