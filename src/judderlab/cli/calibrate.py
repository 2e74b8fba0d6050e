"""``judderlab calibrate``: the command's work (the library does the fit,
:func:`judderlab.vehicle.calibrate.calibrate_vehicle`).

Outputs: the calibrated vehicle file (``--out``, atomic, never over an input), with the
input file's ``[launch]`` and ``[notes]`` tables kept, a note on each calibrated field and
a ``[calibration]`` table of provenance (judderlab version, command line, every input
with its SHA-256, the parameters with their 95 % intervals and identifiability, the
per-launch residuals); a table (or ``--json``) on stdout.
"""


from __future__ import annotations

from pathlib import Path
from typing import Annotated
import json
import math

import typer

from judderlab.cli._options import InputFile, Json, Overwrite, Preset
from judderlab.cli._common import _command_line, _done, _json_default, _refuse_input, flags, resolve_launch
from judderlab.errors import ModelError

__all__ = ['register', 'run_calibrate_command']


def register(app: typer.Typer) -> None:
    """Add ``calibrate`` to the judderlab CLI."""

    @app.command()
    def calibrate(
        recordings: InputFile(
            list[Path] | None, metavar="[REC...]", argument=True, show_default=False,
            help="Launch recordings (CSV, TDMS, MDF4), rated as `judderlab rate` does; their facing "
                 "temperatures give each launch's law from --material.") = None,
        summary: InputFile(
            Path | None, "--summary", metavar="FILE", show_default=False,
            help="Campaign-summary file: per launch the material, condition or temperature and the "
                 "amplitude (a number, 'none', '< X', '> X'); see docs/vehicle.md. The thesis's vehicle "
                 "tests: src/judderlab/vehicle/data/gregori2010_vehicle_tests.toml.") = None,
        vehicle: InputFile(
            Path | None, "--vehicle", metavar="VEHICLE.toml", show_default=False,
            help="Vehicle file to start from (its [launch] table is the launch protocol).") = None,
        preset: Preset(
            "Shipped vehicle preset to start from instead: c180, c180-thesis-sim. Default: c180.") = None,
        material: InputFile(
            list[Path] | None, "--material", metavar="M.toml", show_default=False, material=True,
            help="Material file(s); the first is the recordings' material. A summary's material names "
                 "are looked up here, then among the shipped materials (F6, F8, F9).") = None,
        parameter: Annotated[list[str] | None, typer.Option(
            "--parameter", metavar="NAME=LO:HI", show_default=False,
            help='Vehicle-file field to fit, with bounds (SI or unit strings), e.g. tyre_damping=50:500, '
                 '"clamp_load=3 kN:5 kN". Repeatable.')] = None,
        out: Annotated[Path, typer.Option(
            "--out", "-o", metavar="CALIBRATED.toml",
            help="The calibrated vehicle file to write (with [calibration] provenance).")] = Path("calibrated.toml"),
        overwrite: Overwrite("Replace an existing --out file.") = False,
        as_json: Json("Print {parameters, launches, rms_log_error, ...} as JSON on stdout.") = False,
    ) -> None:
        """Fit vehicle parameters so that simulated launches reproduce measured ones.

        Each measured launch's friction law comes from its material (condition, or facing
        temperature through the mu(v, T) map); launches the model cannot predict (no numbers
        in the material, temperature outside its conditions) are listed and left out. The
        fit is bounded least squares on log amplitudes (bounds "< X", "> X", "none" count only
        when violated) and frequencies, one batch of launches per evaluation; it reports 95 %
        intervals, the residual per launch, and the parameters the data cannot determine.

        \b
        Examples:
          judderlab calibrate --summary src/judderlab/vehicle/data/gregori2010_vehicle_tests.toml --preset c180 --parameter tyre_damping=20:2000 --out c180_calibrated.toml
          judderlab calibrate campaign.tdms --material src/judderlab/friction/data/gregori2010_F9.toml --vehicle car.toml --parameter half_shaft_damping=0.5:20 --parameter "clamp_load=3 kN:5 kN" --out car_calibrated.toml --json
        """
        status = run_calibrate_command(recordings, summary, vehicle, preset, material, parameter, out, as_json,
                                       overwrite=overwrite, command=_command_line())
        if status:
            raise typer.Exit(status)


def _vehicle_source(vehicle_path, preset):
    """(vehicle, scenario, raw file data, input record) of a file or a preset."""
    from judderlab.provenance import sha256_of
    from judderlab.vehicle.preset import _read_vehicle_file, preset_file, preset_path

    vehicle, scenario = resolve_launch(vehicle_path, preset)
    if vehicle_path is not None:
        p = Path(vehicle_path)
        return vehicle, scenario, _read_vehicle_file(p), {"vehicle_file": str(p), "sha256": sha256_of(p)}
    name = (preset or "c180").strip().lower()
    path = preset_path(name)
    return vehicle, scenario, _read_vehicle_file(path), {"preset": name, "preset_file": preset_file(name),
                                                         "sha256": sha256_of(path)}


def _measured(recordings, summary_path, materials):
    """Measured launches from recordings (rated as ``judderlab rate`` does) and a summary file."""
    from judderlab.launches.summary import load_summary, measured_from_rated

    measured, inputs = [], []
    if recordings:
        if not materials:
            raise ModelError("recordings need the material they were driven with: give --material M.toml",
                             field="--material")
        from judderlab.friction.materials import load_material
        from judderlab.launches.campaign import rate_recording
        from judderlab.provenance import sha256_of

        rated = [rate_recording(p) for p in recordings]
        measured += measured_from_rated(rated, load_material(materials[0]))
        inputs += [{"recording": str(p), "sha256": sha256_of(p)} for p in recordings]
    if summary_path is not None:
        from judderlab.provenance import sha256_of

        measured += list(load_summary(summary_path).launches)
        inputs.append({"summary": str(summary_path), "sha256": sha256_of(summary_path)})
    if not measured:
        raise ModelError("no measured launch: give recordings (REC...) and/or --summary FILE", field="REC")
    return measured, inputs


def run_calibrate_command(recordings, summary, vehicle_path, preset, materials, parameters, out, as_json, *,
                          overwrite=False, command="") -> int:
    """Calibrate for the command line; returns the exit status (errors raise)."""
    from judderlab import __version__
    from judderlab.progress import progress_callback
    from judderlab.provenance import sha256_of
    from judderlab.vehicle.calibrate import calibrate_vehicle, parse_parameter
    from judderlab.vehicle.predict import materials_by_name

    with flags(parameter="--parameter"):
        bounds = [parse_parameter(p) for p in (parameters or [])]
    if not bounds:
        raise ModelError("give at least one --parameter NAME=LO:HI", field="--parameter")
    materials = [Path(p) for p in (materials or [])]
    inputs_paths = [Path(p) for p in (*(recordings or []), *materials)] + \
        [Path(p) for p in (summary, vehicle_path) if p is not None]
    out_path = Path(out)
    _check_out_file(out_path, inputs_paths, overwrite)
    vehicle, scenario, raw, vehicle_input = _vehicle_source(vehicle_path, preset)
    measured, inputs = _measured(recordings, summary, materials)
    mats = materials_by_name(materials)
    inputs += [{"material": str(p), "sha256": sha256_of(p)} for p in materials]
    with progress_callback("calibrating (batches of launches)") as progress:
        with flags(parameters="--parameter"):
            result = calibrate_vehicle(vehicle, measured, mats, bounds, scenario=scenario, progress=progress)
    result.metadata = {"judderlab_version": __version__, "command_line": command or "judderlab calibrate",
                       "vehicle": vehicle_input, "inputs": inputs}
    text = result.vehicle_toml(raw, vehicle_input)
    from judderlab.atomic import write_text_atomic

    write_text_atomic(out_path, text)
    if as_json:
        print(json.dumps(result.to_dict(), indent=2, default=_json_default))
    else:
        _print_result(result)

    _done(f"calibrated vehicle written to {out_path}", as_json)
    return 0


def _check_out_file(out: Path, inputs, overwrite: bool) -> None:
    _refuse_input(out, inputs)
    if out.exists() or out.is_symlink():
        if not out.is_file() or out.is_symlink():
            raise ModelError(f"{out} exists and is not a regular file; judderlab writes only regular files",
                             field="--out")
        if not overwrite:
            raise ModelError(f"{out} exists; give --overwrite to replace it", field="--out")
    if out.suffix.lower() != ".toml":
        raise ModelError(f"expected a .toml vehicle file name, got {out.name!r}", field="--out")


def _fmt(x, spec=".3g"):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return format(x, spec)


def _print_result(result) -> None:
    from rich.console import Console
    from judderlab.safetext import markup_safe as escape
    from rich.table import Table

    console = Console()
    if not console.is_terminal:
        console = Console(width=160)
    table = Table(title="calibrated parameters (SI)")
    for col in ("parameter", "value", "95 % interval", "start", "identifiable", "why"):
        table.add_column(col, justify="right" if col in ("value", "start") else "left")
    for name, p in result.parameters.items():
        interval = "-" if p.low95 is None else f"{p.low95:.4g} .. {p.high95:.4g}"
        table.add_row(escape(name), _fmt(p.value, ".4g"), interval, _fmt(p.initial, ".4g"),
                      "yes" if p.identifiable else "NO", escape(p.reason))
    console.print(table)
    launches = Table(title=f"measured against predicted launches (rms log error {_fmt(result.rms_log_error)})")
    for col in ("launch", "law", "measured [m/s^2]", "predicted [m/s^2]", "f meas/pred [Hz]", "verdict",
                "residual [sigma]"):
        launches.add_column(col)
    for row in result.launches:
        f = f"{_fmt(row['measured_frequency_hz'])} / {_fmt(row['predicted_frequency_hz'])}"
        pred = _fmt(row["predicted_p2p_ms2"]) if row["predictable"] else f"not predictable: {row['reason']}"
        launches.add_row(escape(row["label"]), escape(row["law"] or row["condition"] or "-"), escape(row["measured"]),
                         escape(pred), f, escape(row["predicted_verdict"] or "-"), _fmt(row["residual"], ".2f"))
    console.print(launches)
    if result.message:
        console.print(escape(result.message))
