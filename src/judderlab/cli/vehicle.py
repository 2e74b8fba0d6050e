"""The ``rate`` and ``vehicle-synth`` commands: arguments, table, files (imported lazily)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from judderlab.errors import ModelError
from judderlab.safetext import terminal_safe

__all__ = ["run_rate_command", "run_vehicle_synth_command", "vehicle_input"]


def _fmt(x, digits=2):
    """A table cell: ``digits`` decimals, at most 4 significant digits, no -0 (judderlab.numfmt)."""
    from judderlab.numfmt import fixed

    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else fixed(x, digits)


def run_rate_command(recordings, channel_map, calibration, gear_ratio, mode, cooling_pause, cooling_drop,
                     as_json, out, *, fail_on_judder=False, command="", overwrite=False) -> int:
    """Rate the recordings for the command line; returns the exit status (errors raise;
    with several recordings, an unreadable one is reported after the others are rated and
    written, and the status is 2).

    0, or 1 with ``fail_on_judder`` when a rated launch is not ``acceptable`` (Table 2).
    ``command`` is the call recorded in launches.json.
    """
    from judderlab.launches.analysis import DEFAULT_CALIBRATION, AnalysisSettings
    from judderlab.launches.campaign import rate_recording, write_outputs
    from judderlab.launches.channels import load_channel_map
    from judderlab.units import to_si

    channels, units, launch = ({}, {}, {}) if channel_map is None else load_channel_map(channel_map)
    calibration = calibration if calibration is not None else launch.get("calibration", DEFAULT_CALIBRATION)
    if not (math.isfinite(calibration) and calibration > 0):
        raise ModelError(f"expected a positive calibration factor, got {calibration!r}", field="--calibration")
    gear_ratio = gear_ratio if gear_ratio is not None else launch.get("gear_ratio")
    if gear_ratio is not None and not (math.isfinite(gear_ratio) and gear_ratio > 0):
        raise ModelError(f"expected a positive gear ratio, got {gear_ratio!r}", field="--gear-ratio")
    mode_hz = to_si(mode, "frequency", field="--mode") if mode is not None else launch.get("mode_hz")
    if mode_hz is not None and not (math.isfinite(mode_hz) and mode_hz > 0):
        raise ModelError(f"expected a driveline mode frequency > 0 Hz, e.g. '11Hz', got {mode!r}"
                         if mode is not None else f"expected a mode frequency > 0 Hz, got {mode_hz!r}",
                         field="--mode")
    defaults = AnalysisSettings()
    if cooling_pause is not None:
        pause = to_si(cooling_pause, "time", field="--cooling-pause")
    else:
        pause = launch.get("cooling_pause_s", defaults.cooling_pause_s)
    drop = cooling_drop if cooling_drop is not None else launch.get("cooling_drop_k", defaults.cooling_drop_k)
    if not (math.isfinite(pause) and pause >= 0):
        raise ModelError(f"expected a pause >= 0 s, e.g. '10 min', got {pause!r} s", field="--cooling-pause")
    if not (math.isfinite(drop) and drop >= 0):
        raise ModelError(f"expected a housing-temperature drop >= 0 K, got {drop!r} K", field="--cooling-drop")
    settings = AnalysisSettings(calibration=float(calibration), cooling_pause_s=float(pause),
                                cooling_drop_k=float(drop), mode_hz=None if mode_hz is None else float(mode_hz))
    if out is not None:
        from judderlab.atomic import check_output_directory

        out = Path(out)
        check_output_directory(out, overwrite=overwrite,
                               inputs=list(recordings) + ([channel_map] if channel_map is not None else []))
    from judderlab.progress import progress_callback

    from judderlab.errors import JudderlabError

    rated, unreadable = [], []
    with progress_callback("rating recordings") as progress:
        for k, p in enumerate(recordings):
            # one unreadable recording does not cost the others their results: it is
            # reported (and makes the exit status 2) after the rest are rated and written
            try:
                rated.append(rate_recording(p, channels or None, units or None, gear_ratio=gear_ratio,
                                            settings=settings))
            except JudderlabError as exc:
                if len(recordings) == 1:
                    raise
                unreadable.append(exc)
            if progress is not None:
                progress(k + 1, len(recordings))
    if not rated:
        raise unreadable[0]
    recordings = [r.file for r in rated]
    rows = [row for r in rated for row in r.to_records()]
    if as_json:
        print(json.dumps(rows, indent=2))
    else:
        _print_table(rated)
    if out is not None:
        inputs = list(recordings) + ([channel_map] if channel_map is not None else [])
        extra = None
        if channel_map is not None:
            from judderlab.provenance import sha256_of

            extra = {"channel_map": {"path": str(channel_map), "sha256": sha256_of(channel_map)}}
        from judderlab.atomic import output_directory

        with output_directory(out, overwrite=overwrite, inputs=inputs) as stage:  # committed whole
            written = write_outputs(rated, stage, inputs=inputs, command=command or "judderlab rate",
                                    extra_inputs=extra)
        from judderlab.cli import _done

        _done(f"results written to {out} ({len(written)} files)", as_json)
    for r in rated:
        for x in r.launches:
            if x.problem:
                print(terminal_safe(f"{r.file}: launch {x.number}: {x.problem}"), file=sys.stderr)
    from judderlab.cli import _fail_status

    if unreadable:
        for exc in unreadable:
            print(terminal_safe(f"error: {exc}"), file=sys.stderr)
        print(f"error: {len(unreadable)} of {len(unreadable) + len(rated)} recordings could not be read; "
              "the others are rated" + (f" and written to {out}" if out is not None else ""), file=sys.stderr)
        return 2
    rated_launches = [x for r in rated for x in r.launches if x.rated]
    bad = sum(x.verdict != "acceptable" for x in rated_launches)
    return _fail_status(fail_on_judder, f"{bad} of {len(rated_launches)} rated launches not acceptable (Table 2)"
                        if bad else None)


def _print_table(rated):
    from rich.console import Console
    from judderlab.safetext import markup_safe as escape
    from rich.table import Table

    console = Console()
    if not console.is_terminal:
        console = Console(width=170)
    for r in rated:
        s = r.summary()
        ratio = "-" if r.detection.gear_ratio is None else f"{r.detection.gear_ratio:.4g}"
        from judderlab.numfmt import plural

        table = Table(title=escape(f"{r.file}: {plural(s['launches'], 'launch')}, {s['rated']} rated, gear ratio "
                                   f"{ratio} ({r.detection.gear_ratio_source})"))
        for name, justify in (("#", "right"), ("start [s]", "right"), ("slip [s]", "right"),
                              ("p2p accel. [m/s²]", "right"), ("frequency [Hz]", "right"), ("Table 2 note", "right"),
                              ("Table 2 index", "right"),
                              ("verdict", "left"), ("housing [°C]", "right"), ("face [°C]", "right"),
                              ("after cooling", "left"), ("problem", "left")):
            table.add_column(escape(name), justify=justify)
        for x in r.launches:
            table.add_row(str(x.number), _fmt(x.t_start_s, 3), _fmt(x.slip_time_s, 3), _fmt(x.accel_p2p_ms2),
                          _fmt(x.frequency_hz), "-" if x.rating_note is None else f"{x.rating_note:g}",
                          "-" if x.rating_index is None else str(x.rating_index), escape(x.verdict),
                          _fmt(x.housing_temp_c, 1), _fmt(x.face_temp_c, 1), "yes" if x.after_cooling else "",
                          escape(x.problem or ""))
        console.print(table)
    console.print(escape("p2p: largest cycle peak-to-peak of the band-passed longitudinal acceleration during "
                         "slip; Table 2 (ZF Sachs): notes 1-2.5 acceptable, 3 borderline, 3.5-4.5 not acceptable."),
                  soft_wrap=True)


def vehicle_input(vehicle_path, preset):
    """(vehicle, scenario, provenance) of ``--vehicle FILE`` or ``--preset NAME`` (default
    c180), resolved as ``judderlab launch`` does; the provenance names the file with its
    SHA-256, or the preset."""
    from judderlab.vehicle.cli_impl import resolve_launch

    vehicle, scenario = resolve_launch(vehicle_path, preset)
    if vehicle_path is not None:
        from judderlab.provenance import sha256_of

        return vehicle, scenario, {"path": str(vehicle_path), "sha256": sha256_of(vehicle_path)}
    return vehicle, scenario, {"preset": (preset or "c180").strip().lower()}


def run_vehicle_synth_command(out, material, launches, after_cooling, first_temp, last_temp, calibration,
                              model, seed, overwrite, as_json, *, vehicle_path=None, preset=None) -> int:
    from judderlab.launches.vehicle_synth import synthesise_campaign_files

    if model not in ("vehicle", "signal"):
        raise ModelError(f"expected 'vehicle' or 'signal', got {model!r}", field="--model")
    if model == "signal" and (vehicle_path is not None or preset is not None):
        raise ModelError("--vehicle and --preset apply to --model vehicle (the signal model has no vehicle)",
                         field="--vehicle" if vehicle_path is not None else "--preset")
    vehicle = scenario = provenance = None
    if model == "vehicle":
        vehicle, scenario, provenance = vehicle_input(vehicle_path, preset)
    if not (math.isfinite(calibration) and calibration > 0):
        raise ModelError(f"expected a positive calibration factor (face / housing temperature), "
                         f"got {calibration!r}", field="--calibration")
    for field, value in (("--first-temp", first_temp), ("--last-temp", last_temp)):
        if value is not None and not (math.isfinite(value) and value >= -273.15):
            raise ModelError(f"expected a finite housing temperature above absolute zero [degC], got {value!r}",
                             field=field)
    if after_cooling >= launches:
        raise ModelError(f"--after-cooling ({after_cooling}) must be below --launches ({launches})",
                         field="--after-cooling")
    from judderlab.progress import progress_callback

    with progress_callback("simulating launches") as progress:
        truth, written = synthesise_campaign_files(
            Path(out), material=material, n_launches=launches, after_cooling=after_cooling, first_temp_c=first_temp,
            last_temp_c=last_temp, calibration=calibration, model=model, seed=seed, overwrite=overwrite,
            progress=progress, vehicle=vehicle, scenario=scenario, vehicle_input=provenance)
    if as_json:
        print(json.dumps(truth, indent=2))
    from judderlab.cli import _done

    _done(f"{len(truth)} launches written to {out}; truth in " + ", ".join(str(p) for p in written[1:]), as_json)
    return 0
