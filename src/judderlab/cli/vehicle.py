"""The ``rate`` and ``vehicle-synth`` commands: arguments, table, files (imported lazily)."""


from __future__ import annotations

from pathlib import Path
from typing import Annotated
import json
import math
import sys

import typer

from judderlab.cli._options import (
    FailOnJudder, InputFile, Json, MaterialFile, OutDir, Overwrite, Preset, Xlsx, write_xlsx_summary,
)
from judderlab.cli._common import _command_line, _done, _fail_status, flags, vehicle_input
from judderlab.errors import ModelError
from judderlab.safetext import terminal_safe

__all__ = ['register', 'run_rate_command', 'run_vehicle_synth_command']


def register(app: typer.Typer) -> None:
    """Add ``rate`` and ``vehicle-synth`` to the judderlab CLI."""

    @app.command()
    def rate(
        recordings: InputFile(
            list[Path], metavar="RECORDING ...", argument=True,
            help="Vehicle launch recordings (.csv, .tdms, .mf4, .mat): time, engine speed, gearbox speed, "
                 "longitudinal acceleration, clutch-housing temperature; pedal if recorded."),
        channel_map: InputFile(
            Path | None, "--channel-map", metavar="MAP.toml", show_default=False,
            help="Native channel names ([channels] native = canonical), units ([units], CSV) and launch "
                 "settings ([launch] gear_ratio, calibration, mode_hz); see docs/launches.md.") = None,
        calibration: Annotated[float | None, typer.Option(
            "--calibration", metavar="K", show_default=False,
            help="Face temperature = K x housing temperature (degC). Default 2.25, the thesis's C180.")] = None,
        gear_ratio: Annotated[float | None, typer.Option(
            "--gear-ratio", metavar="R", show_default=False,
            help="Engine speed / gearbox channel when locked. Default: estimated from the locked phases.")] = None,
        mode: Annotated[str | None, typer.Option(
            "--mode", metavar="FREQ", show_default=False,
            help="Driveline first mode, e.g. 11Hz, to centre the judder band on. Default: the spectral "
                 "peak in 5-20 Hz of each launch.")] = None,
        cooling_pause: Annotated[str | None, typer.Option(
            "--cooling-pause", metavar="TIME", show_default=False,
            help="Shortest pause before an after-cooling launch (with a housing-temperature drop "
                 ">= --cooling-drop). Default: 10 min.")] = None,
        cooling_drop: Annotated[float | None, typer.Option(
            "--cooling-drop", metavar="K", show_default=False,
            help="Smallest housing-temperature drop for after-cooling [K]. Default: 10.")] = None,
        as_json: Json("Print one JSON record per launch on stdout.") = False,
        out: OutDir("Write launches.csv, launches.json (version, inputs with SHA-256) and plots to DIR.") = None,
        fail_on_judder: FailOnJudder(
            "Exit with status 1 when a rated launch is not acceptable (Table 2: borderline or "
            "not acceptable); outputs are still written.") = False,
        xlsx: Xlsx("Write the launch table (one row per launch, units in the header row, Table 2 "
                   "verdicts coloured like the report) to FILE.xlsx; needs judderlab[excel].") = None,
        overwrite: Overwrite("Replace an existing output folder DIR or --xlsx file.") = False,
    ) -> None:
        """Rate the launches in vehicle recordings: judder amplitude, frequency, temperature, Table 2.

        Finds every launch (engine vs gearbox speed: start, lock-up), measures the
        peak-to-peak longitudinal acceleration in the judder band during slip (static part
        and gravity on the grade removed) and its frequency, rates it by Table 2 (thesis,
        ZF Sachs / ABNT NBR 14375), estimates the facing temperature from the housing
        temperature, and flags after-cooling launches. Launches cut at the end of the file,
        aborted, or hit by a dropped channel or a gap are reported with the problem; the rest
        are rated.

        \b
        Examples:
          judderlab rate c180_hill_starts.tdms
          judderlab rate day1.mf4 day2.mf4 --channel-map c180.toml --json
          judderlab rate run.csv --calibration 2.1 --gear-ratio 1.0 --out rate-out
          judderlab vehicle-synth --launches 30 --out campaign.tdms && judderlab rate campaign.tdms
          judderlab rate campaign.tdms --fail-on-judder --out rate-out
        """
        status = run_rate_command(recordings, channel_map, calibration, gear_ratio, mode, cooling_pause,
                                  cooling_drop, as_json, out, fail_on_judder=fail_on_judder,
                                  command=_command_line(), overwrite=overwrite, xlsx=xlsx)
        if status:
            raise typer.Exit(status)

    @app.command("vehicle-synth")
    def vehicle_synth(
        out: Annotated[Path, typer.Option(
            "--out", "-o", metavar="FILE.{csv,mf4,tdms,mat}", help="Recording to write (format from the suffix); "
            "the truth goes beside it as FILE.truth.json and FILE.truth.csv.")],
        material: MaterialFile(
            "Material file: the friction law of each launch is the condition nearest its facing "
            "temperature (after-cooling conditions for after-cooling launches). Default: the thesis's F6.") = None,
        launches: Annotated[int, typer.Option(
            "--launches", "-n", metavar="N", min=1, help="Launches in the heating sequence (the last ones "
            "after cooling, see --after-cooling).")] = 30,
        after_cooling: Annotated[int, typer.Option(
            "--after-cooling", metavar="K", min=0, help="Launches after a 15 min cooling pause, at the end.")] = 1,
        first_temp: Annotated[float, typer.Option("--first-temp", help="Housing temperature of the first launch [degC].")] = 60.0,
        last_temp: Annotated[float, typer.Option("--last-temp", help="Housing temperature of the last heating launch [degC].")] = 140.0,
        calibration: Annotated[float, typer.Option("--calibration", help="Face / housing temperature.")] = 2.25,
        model: Annotated[str, typer.Option(
            "--model", help="vehicle: the C180 driveline model (judderlab.vehicle); signal: the kinematic "
            "signal model with prescribed judder (judderlab.launches.synth).")] = "vehicle",
        vehicle: InputFile(
            Path | None, "--vehicle", metavar="VEHICLE.toml", show_default=False,
            help="Vehicle file ([vehicle] table; its [launch] table, if any, gives the launch scenario; "
                 "see docs/vehicle.md), recorded with its SHA-256 in the truth. Default: --preset c180.") = None,
        preset: Preset(
            "Shipped vehicle preset instead of a file (as judderlab launch --preset). Default: c180.") = None,
        seed: Annotated[int, typer.Option(min=0, help="Seed of the noise and scatter.")] = 0,
        overwrite: Overwrite("Replace existing output files.") = False,
        as_json: Json("Print the truth as JSON (one record per launch).") = False,
    ) -> None:
        """Synthesise a vehicle launch campaign (heating sequence + after cooling) with known truth.

        Runs the C180 launch model (or the vehicle of --vehicle FILE / --preset NAME) on a
        16 % grade with 1/3 payload for every launch, with
        the friction law of the material condition nearest the launch's facing temperature,
        adds accelerometer noise and offset and gravity on the grade, pick-up noise on the
        speeds and a housing temperature, samples at 1 kHz and writes one recording plus the
        truth (p2p, frequency, rating per launch).

        \b
        Examples:
          judderlab vehicle-synth --out campaign.tdms
          judderlab vehicle-synth --material src/judderlab/friction/data/gregori2010_F8.toml --launches 12 --out f8.mf4 --json
          judderlab vehicle-synth --model signal --launches 100 --out long.tdms
          judderlab vehicle-synth --vehicle examples/vehicles/c180_launch.toml --launches 5 --out mine.mf4
        """
        run_vehicle_synth_command(out, material, launches, after_cooling, first_temp, last_temp, calibration,
                                  model, seed, overwrite, as_json, vehicle_path=vehicle, preset=preset)


def _fmt(x, digits=2):
    """A table cell: ``digits`` decimals, at most 4 significant digits, no -0 (judderlab.numfmt)."""
    from judderlab.numfmt import fixed

    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else fixed(x, digits)


def run_rate_command(recordings, channel_map, calibration, gear_ratio, mode, cooling_pause, cooling_drop,
                     as_json, out, *, fail_on_judder=False, command="", overwrite=False, xlsx=None) -> int:
    """Rate the recordings for the command line; returns the exit status (errors raise;
    with several recordings, an unreadable one is reported after the others are rated and
    written, and the status is 2).

    0, or 1 with ``fail_on_judder`` when a rated launch is not ``acceptable`` (Table 2).
    ``command`` is the call recorded in launches.json.
    """
    from judderlab.launches.analysis import DEFAULT_CALIBRATION, AnalysisSettings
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
    if xlsx is not None:
        write_xlsx_summary(xlsx, None, overwrite=overwrite, check=True)
    from judderlab._figure import PlotWorker

    # the plots' process imports matplotlib while the recordings are rated
    with PlotWorker(start=out is not None) as worker:
        return _rate_and_write(recordings, channels, units, gear_ratio, settings, as_json, out, fail_on_judder,
                               command, overwrite, xlsx, channel_map, worker)


def _rate_and_write(recordings, channels, units, gear_ratio, settings, as_json, out, fail_on_judder, command,
                    overwrite, xlsx, channel_map, worker) -> int:
    """run_rate_command's work once the options are checked (the plots by ``worker``)."""
    from judderlab.errors import JudderlabError
    from judderlab.launches.campaign import rate_recording, write_outputs
    from judderlab.progress import progress_callback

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
                                    extra_inputs=extra, worker=worker)

        _done(f"results written to {out} ({len(written)} files)", as_json)
    if xlsx is not None:
        from judderlab.frame import records_frame
        from judderlab.launches.campaign import JSON_KEYS

        write_xlsx_summary(xlsx, records_frame(rows, JSON_KEYS), overwrite=overwrite)
        _done(f"launch table written to {xlsx}", as_json)
    for r in rated:
        for x in r.launches:
            if x.problem:
                print(terminal_safe(f"{r.file}: launch {x.number}: {x.problem}"), file=sys.stderr)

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

    with progress_callback("simulating launches") as progress, flags(out="--out"):
        truth, written = synthesise_campaign_files(
            Path(out), material=material, n_launches=launches, after_cooling=after_cooling, first_temp_c=first_temp,
            last_temp_c=last_temp, calibration=calibration, model=model, seed=seed, overwrite=overwrite,
            progress=progress, vehicle=vehicle, scenario=scenario, vehicle_input=provenance)
    if as_json:
        print(json.dumps(truth, indent=2))

    _done(f"{len(truth)} launches written to {out}; truth in " + ", ".join(str(p) for p in written[1:]), as_json)
    return 0
