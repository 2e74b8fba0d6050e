"""``judderlab rate`` and ``judderlab vehicle-synth``: registered by :func:`register`.

Only the standard library and typer are imported here (``judderlab --help`` stays fast);
the work is in :mod:`judderlab.launches.cli_impl`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

__all__ = ["register"]


def register(app: typer.Typer) -> None:
    """Add ``rate`` and ``vehicle-synth`` to the judderlab CLI."""

    @app.command()
    def rate(
        recordings: Annotated[list[Path], typer.Argument(
            metavar="RECORDING ...", exists=True, dir_okay=False, readable=True,
            help="Vehicle launch recordings (.csv, .tdms, .mf4): time, engine speed, gearbox speed, "
                 "longitudinal acceleration, clutch-housing temperature; pedal if recorded.")],
        channel_map: Annotated[Path | None, typer.Option(
            "--channel-map", metavar="MAP.toml", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Native channel names ([channels] native = canonical), units ([units], CSV) and launch "
                 "settings ([launch] gear_ratio, calibration, mode_hz); see docs/launches.md.")] = None,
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
        as_json: Annotated[bool, typer.Option(
            "--json", help="Print one JSON record per launch on stdout.")] = False,
        out: Annotated[Path | None, typer.Option(
            "--out", "-o", metavar="DIR", show_default=False,
            help="Write launches.csv, launches.json (version, inputs with SHA-256) and plots to DIR.")] = None,
        fail_on_judder: Annotated[bool, typer.Option(
            "--fail-on-judder",
            help="Exit with status 1 when a rated launch is not acceptable (Table 2: borderline or "
                 "not acceptable); outputs are still written.")] = False,
        overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an existing output folder DIR.")]
            = False,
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
        from judderlab.cli import _command_line
        from judderlab.launches.cli_impl import run_rate_command

        status = run_rate_command(recordings, channel_map, calibration, gear_ratio, mode, cooling_pause,
                                  cooling_drop, as_json, out, fail_on_judder=fail_on_judder,
                                  command=_command_line(), overwrite=overwrite)
        if status:
            raise typer.Exit(status)

    @app.command("vehicle-synth")
    def vehicle_synth(
        out: Annotated[Path, typer.Option(
            "--out", "-o", metavar="FILE.{csv,mf4,tdms}", help="Recording to write (format from the suffix); "
            "the truth goes beside it as FILE.truth.json and FILE.truth.csv.")],
        material: Annotated[Path | None, typer.Option(
            "--material", metavar="M.toml", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Material file: the friction law of each launch is the condition nearest its facing "
                 "temperature (after-cooling conditions for after-cooling launches). Default: the thesis's F6.")] = None,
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
        vehicle: Annotated[Path | None, typer.Option(
            "--vehicle", metavar="VEHICLE.toml", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Vehicle file ([vehicle] table; its [launch] table, if any, gives the launch scenario; "
                 "see docs/vehicle.md), recorded with its SHA-256 in the truth. Default: --preset c180.")] = None,
        preset: Annotated[str | None, typer.Option(
            "--preset", metavar="NAME", show_default=False,
            help="Shipped vehicle preset instead of a file (as judderlab launch --preset). Default: c180.")] = None,
        seed: Annotated[int, typer.Option(min=0, help="Seed of the noise and scatter.")] = 0,
        overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace existing output files.")] = False,
        as_json: Annotated[bool, typer.Option("--json", help="Print the truth as JSON (one record per launch).")] = False,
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
        from judderlab.launches.cli_impl import run_vehicle_synth_command

        run_vehicle_synth_command(out, material, launches, after_cooling, first_temp, last_temp, calibration,
                                  model, seed, overwrite, as_json, vehicle_path=vehicle, preset=preset)
