"""``judderlab launch``, ``judderlab modes`` and ``judderlab calibrate``: registered by :func:`register`.

Only the standard library and typer are imported here (``judderlab --help`` stays fast);
the work is in :mod:`judderlab.vehicle.cli_impl`.
"""

from __future__ import annotations

import enum
from pathlib import Path
from typing import Annotated

import typer

__all__ = ["register"]


class LaunchSolver(str, enum.Enum):
    """Integrators of the drivetrain engine."""

    batch = "batch"
    reference = "reference"


class LaunchEngine(str, enum.Enum):
    """Engine models of the launch scenario (judderlab.vehicle.scenario)."""

    constant = "constant"
    idle = "idle"


def register(app: typer.Typer) -> None:
    """Add ``launch``, ``modes`` and ``calibrate`` to the judderlab CLI."""

    @app.command()
    def launch(
        vehicle: Annotated[Path | None, typer.Argument(
            metavar="[VEHICLE.toml]", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Vehicle file ([vehicle] table, see docs/vehicle.md). Default: --preset c180.")] = None,
        preset: Annotated[str | None, typer.Option(
            "--preset", metavar="NAME", show_default=False,
            help="Shipped vehicle preset instead of a file: c180 (Mercedes-Benz C180, 1/3 payload, "
                 "1st gear, 16 % grade, calibrated on the thesis's vehicle tests) or c180-thesis-sim (the "
                 "tuning that reproduces the thesis's simulated Figs. 74-76).")] = None,
        law: Annotated[list[str] | None, typer.Option(
            "--law", metavar="LAW", show_default=False,
            help='Clutch friction law, e.g. "linear(mu0=0.43, slope=-0.0015)"; v in m/s, slope in s/m. '
                 "Repeatable: all laws run as one batch.")] = None,
        material: Annotated[Path | None, typer.Option(
            "--material", metavar="M.toml", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Material file whose conditions give the friction laws.")] = None,
        condition: Annotated[list[str] | None, typer.Option(
            "--condition", metavar="NAME", show_default=False,
            help="Conditions of --material to launch with (repeatable; default: all).")] = None,
        solver: Annotated[LaunchSolver, typer.Option(
            help="batch: fixed-step RK4 kernel; reference: adaptive DOP853 with every stick located.")]
            = LaunchSolver.batch,
        as_json: Annotated[bool, typer.Option(
            "--json", help="Print one JSON record per launch on stdout.")] = False,
        out: Annotated[Path | None, typer.Option(
            "--out", "-o", metavar="DIR", show_default=False,
            help="Write the time series (CSV), launches.json, run.json (version, inputs) and the "
                 "speed/acceleration plots (thesis Figs. 74-76) to DIR.")] = None,
        fail_on_judder: Annotated[bool, typer.Option(
            "--fail-on-judder",
            help="Exit with status 1 when a launch did not finish (status not ok) or is not rated "
                 "acceptable (Table 2); outputs are still written.")] = False,
        engine: Annotated[LaunchEngine | None, typer.Option(
            "--engine", show_default=False,
            help="Engine model, replacing the file's or preset's: constant (the thesis's constant "
                 "torque, 90 N m) or idle (idle governor at 800 rpm plus a throttle map to 80 N m; "
                 "use it when a strongly negative gradient lets a constant-torque engine run away). "
                 "The starting engine speed is kept.")] = None,
        overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an existing output folder DIR.")]
            = False,
    ) -> None:
        """Simulate a hill start and rate its judder (thesis §5.5, ch. 7; Table 2).

        The five-inertia driveline (engine, disc, gearbox, differential, vehicle) with gear
        ratios, road grade and rolling resistance; constant engine torque, the pedal
        released through the cushion-spring curve, slip until lock-up. Reports lock-up
        time, dissipated energy, peak specific friction power, the peak-to-peak
        longitudinal acceleration in the judder band around the first slipping mode, its
        frequency and the Table 2 rating.

        \b
        Examples:
          judderlab launch --preset c180 --law "linear(mu0=0.43, slope=-0.0015)"
          judderlab launch --preset c180-thesis-sim --law "linear(mu0=0.43, slope=0.013)" --law "linear(mu0=0.43, slope=-0.0015)" --json
          judderlab launch examples/vehicles/c180_launch.toml --material src/judderlab/friction/data/gregori2010_F8.toml --condition 250C
          judderlab launch --preset c180 --law "linear(0.43, -0.0015)" --fail-on-judder --out launch-out
          judderlab launch --preset c180 --engine idle --material src/judderlab/friction/data/gregori2010_F8.toml --condition 60C
        """
        from judderlab.cli import _command_line
        from judderlab.vehicle.cli_impl import run_launch_command

        status = run_launch_command(vehicle, preset, law, material, condition, solver.value, as_json, out,
                                    fail_on_judder=fail_on_judder, command=_command_line(),
                                    engine=None if engine is None else engine.value, overwrite=overwrite)
        if status:
            raise typer.Exit(status)

    @app.command()
    def modes(
        vehicle: Annotated[Path | None, typer.Argument(
            metavar="[VEHICLE.toml]", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Vehicle file. Default: --preset c180.")] = None,
        preset: Annotated[str | None, typer.Option(
            "--preset", metavar="NAME", show_default=False,
            help="Shipped vehicle preset: c180, c180-thesis-sim.")] = None,
        law: Annotated[str | None, typer.Option(
            "--law", metavar="LAW", show_default=False,
            help="Clutch friction law whose gradient damps (or undamps) the slipping modes. "
                 "Default: Coulomb, mu = 0.43.")] = None,
        as_json: Annotated[bool, typer.Option(
            "--json", help="Print the modes as a JSON list of {frequency_hz, damping_ratio, phase, ...}.")]
            = False,
    ) -> None:
        """Natural frequencies and damping ratios of the driveline, clutch slipping and locked.

        The launch network linearised about the launch (normal force at the end of pedal
        part B, sliding speed at the start): while slipping the engine is decoupled and
        the first mode is the judder mode (passenger cars: 8-12 Hz, Albers & Herbst);
        locked, the engine joins the disc (the car's shuffle mode).

        \b
        Examples:
          judderlab modes --preset c180
          judderlab modes --preset c180 --law "linear(mu0=0.43, slope=-0.0015)" --json
          judderlab modes examples/vehicles/c180_launch.toml
        """
        from judderlab.vehicle.cli_impl import run_modes_command

        run_modes_command(vehicle, preset, law, as_json)

    @app.command()
    def calibrate(
        recordings: Annotated[list[Path] | None, typer.Argument(
            metavar="[REC...]", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Launch recordings (CSV, TDMS, MDF4), rated as `judderlab rate` does; their facing "
                 "temperatures give each launch's law from --material.")] = None,
        summary: Annotated[Path | None, typer.Option(
            "--summary", metavar="FILE", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Campaign-summary file: per launch the material, condition or temperature and the "
                 "amplitude (a number, 'none', '< X', '> X'); see docs/vehicle.md. The thesis's vehicle "
                 "tests: src/judderlab/vehicle/data/gregori2010_vehicle_tests.toml.")] = None,
        vehicle: Annotated[Path | None, typer.Option(
            "--vehicle", metavar="VEHICLE.toml", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Vehicle file to start from (its [launch] table is the launch protocol).")] = None,
        preset: Annotated[str | None, typer.Option(
            "--preset", metavar="NAME", show_default=False,
            help="Shipped vehicle preset to start from instead: c180, c180-thesis-sim. Default: c180.")] = None,
        material: Annotated[list[Path] | None, typer.Option(
            "--material", metavar="M.toml", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Material file(s); the first is the recordings' material. A summary's material names "
                 "are looked up here, then among the shipped materials (F6, F8, F9).")] = None,
        parameter: Annotated[list[str] | None, typer.Option(
            "--parameter", metavar="NAME=LO:HI", show_default=False,
            help='Vehicle-file field to fit, with bounds (SI or unit strings), e.g. tyre_damping=50:500, '
                 '"clamp_load=3 kN:5 kN". Repeatable.')] = None,
        out: Annotated[Path, typer.Option(
            "--out", "-o", metavar="CALIBRATED.toml",
            help="The calibrated vehicle file to write (with [calibration] provenance).")] = Path("calibrated.toml"),
        overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an existing --out file.")] = False,
        as_json: Annotated[bool, typer.Option(
            "--json", help="Print {parameters, launches, rms_log_error, ...} as JSON on stdout.")] = False,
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
        from judderlab.cli import _command_line
        from judderlab.vehicle.calibrate_cli import run_calibrate_command

        status = run_calibrate_command(recordings, summary, vehicle, preset, material, parameter, out, as_json,
                                       overwrite=overwrite, command=_command_line())
        if status:
            raise typer.Exit(status)
