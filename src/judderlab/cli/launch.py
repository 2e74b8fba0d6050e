"""The ``judderlab launch`` and ``judderlab modes`` commands (imported lazily).

``launch --out DIR`` writes, atomically and never over an input file:

* ``launches.json`` - one record per launch (the ``--json`` records);
* ``run.json`` - judderlab version and the inputs (vehicle file or preset with SHA-256,
  material file with SHA-256, laws, conditions, solver, scenario);
* ``series/NN_<label>.csv`` - the launch's time series (speeds, clutch torque and slip,
  mode, normal force, vehicle speed, acceleration and its judder band);
* ``plots/NN_<label>.png`` - speeds and acceleration over the launch (thesis Figs. 74-76).
"""


from __future__ import annotations

from pathlib import Path
from typing import Annotated
import enum
import json
import math

import typer

from judderlab.cli._options import (
    Conditions, FailOnJudder, InputFile, Json, Law, Laws, MaterialFile, OutDir, Overwrite, Preset, Xlsx,
    write_xlsx_summary,
)
from judderlab.cli._common import (
    _command_line, _done, _fail_status, _json_default, flags, resolve_launch,
)
from judderlab.errors import ModelError

__all__ = ['register', 'run_launch_command', 'run_modes_command']


class LaunchSolver(str, enum.Enum):
    """Integrators of the drivetrain engine."""

    batch = "batch"
    reference = "reference"


class LaunchEngine(str, enum.Enum):
    """Engine models of the launch scenario (judderlab.vehicle.scenario)."""

    constant = "constant"
    idle = "idle"


def register(app: typer.Typer) -> None:
    """Add ``launch`` and ``modes`` to the judderlab CLI."""

    @app.command()
    def launch(
        vehicle: InputFile(
            Path | None, metavar="[VEHICLE.toml]", argument=True, show_default=False,
            help="Vehicle file ([vehicle] table, see docs/vehicle.md). Default: --preset c180.") = None,
        preset: Preset(
            "Shipped vehicle preset instead of a file: c180 (Mercedes-Benz C180, 1/3 payload, "
            "1st gear, 16 % grade, calibrated on the thesis's vehicle tests) or c180-thesis-sim (the "
            "tuning that reproduces the thesis's simulated Figs. 74-76).") = None,
        law: Laws('Clutch friction law, e.g. "linear(mu0=0.43, gradient=-0.0015)"; v in m/s, gradient in s/m. '
                  "Repeatable: all laws run as one batch.") = None,
        material: MaterialFile("Material file whose conditions give the friction laws.") = None,
        condition: Conditions("Conditions of --material to launch with (repeatable; default: all).") = None,
        solver: Annotated[LaunchSolver, typer.Option(
            help="batch: fixed-step RK4 kernel; reference: adaptive DOP853 with every stick located.")]
            = LaunchSolver.batch,
        as_json: Json("Print one JSON record per launch on stdout.") = False,
        out: OutDir("Write the time series (CSV), launches.json, run.json (version, inputs) and the "
                    "speed/acceleration plots (thesis Figs. 74-76) to DIR.") = None,
        fail_on_judder: FailOnJudder(
            "Exit with status 1 when a launch did not finish (status not ok) or is not rated "
            "acceptable (Table 2); outputs are still written.") = False,
        engine: Annotated[LaunchEngine | None, typer.Option(
            "--engine", show_default=False,
            help="Engine model, replacing the file's or preset's: constant (the thesis's constant "
                 "torque, 90 N m) or idle (idle governor at 800 rpm plus a throttle map to 80 N m; "
                 "use it when a strongly negative gradient lets a constant-torque engine run away). "
                 "The starting engine speed is kept.")] = None,
        xlsx: Xlsx("Write the launch table (one row per case, units in the header row, Table 2 verdicts "
                   "coloured like the report) to FILE.xlsx; needs judderlab[excel].") = None,
        overwrite: Overwrite("Replace an existing output folder DIR or --xlsx file.") = False,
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
          judderlab launch --preset c180 --law "linear(mu0=0.43, gradient=-0.0015)"
          judderlab launch --preset c180-thesis-sim --law "linear(mu0=0.43, gradient=0.013)" --law "linear(mu0=0.43, gradient=-0.0015)" --json
          judderlab launch examples/vehicles/c180_launch.toml --material src/judderlab/friction/data/gregori2010_F8.toml --condition 250C
          judderlab launch --preset c180 --law "linear(0.43, -0.0015)" --fail-on-judder --out launch-out
          judderlab launch --preset c180 --engine idle --material src/judderlab/friction/data/gregori2010_F8.toml --condition 60C
        """
        status = run_launch_command(vehicle, preset, law, material, condition, solver.value, as_json, out,
                                    fail_on_judder=fail_on_judder, command=_command_line(),
                                    engine=None if engine is None else engine.value, overwrite=overwrite,
                                    xlsx=xlsx)
        if status:
            raise typer.Exit(status)

    @app.command()
    def modes(
        vehicle: InputFile(
            Path | None, metavar="[VEHICLE.toml]", argument=True, show_default=False,
            help="Vehicle file. Default: --preset c180.") = None,
        preset: Preset("Shipped vehicle preset: c180, c180-thesis-sim.") = None,
        law: Law("Clutch friction law whose gradient damps (or undamps) the slipping modes. "
                 "Default: Coulomb, mu = 0.43.") = None,
        as_json: Json("Print the modes as a JSON list of {frequency_hz, damping_ratio, phase, ...}.") = False,
    ) -> None:
        """Natural frequencies and damping ratios of the driveline, clutch slipping and locked.

        The launch network linearised about the launch (normal force at the end of pedal
        part B, sliding speed at the start): while slipping the engine is decoupled and
        the first mode is the judder mode (passenger cars: 8-12 Hz, Albers & Herbst);
        locked, the engine joins the disc (the car's shuffle mode).

        \b
        Examples:
          judderlab modes --preset c180
          judderlab modes --preset c180 --law "linear(mu0=0.43, gradient=-0.0015)" --json
          judderlab modes examples/vehicles/c180_launch.toml
        """
        run_modes_command(vehicle, preset, law, as_json)


def _cases(laws, material, conditions):
    from judderlab.friction.materials import load_material, parse_law
    from judderlab.vehicle.launch import LaunchCase

    cases = []
    if material is not None:
        mat = load_material(material)
        names = list(conditions) if conditions else mat.condition_names
        for name in names:
            cases.append(LaunchCase(mat.law(name), label=f"{mat.name}_{name}"))
    elif conditions:
        raise ModelError("--condition selects conditions of --material; none given", field="--condition")
    laws = list(laws or [])
    for k, text in enumerate(laws):
        cases.append(LaunchCase(parse_law(text, field="--law"), label="law" if len(laws) == 1 else f"law{k + 1}"))
    if not cases:
        raise ModelError('give a friction law (--law "linear(mu0=0.43, gradient=-0.0015)") or --material',
                         field="--law")
    return cases


def with_engine(scenario, engine: str | None):
    """The scenario with its engine model replaced: ``constant`` (the thesis's constant
    torque, Eq. 5.10: ConstantTorque() defaults) or ``idle`` (an idle governor with the
    IdleController() throttle map); the engine speed at the start is kept. None: unchanged."""
    from dataclasses import replace

    from judderlab.vehicle.scenario import ConstantTorque, IdleController

    if engine is None:
        return scenario
    start = scenario.engine.initial_speed
    if engine == "constant":
        if isinstance(scenario.engine, ConstantTorque):
            return scenario
        return replace(scenario, engine=ConstantTorque(initial_speed=start))
    if engine == "idle":
        if isinstance(scenario.engine, IdleController):
            return scenario
        return replace(scenario, engine=IdleController(initial_speed=start))
    raise ModelError(f"unknown engine model {engine!r}; known: constant, idle", field="--engine")


def run_launch_command(vehicle_path, preset, laws, material, conditions, solver, as_json, out, *,
                       fail_on_judder=False, command="", engine=None, overwrite=False, xlsx=None) -> int:
    """Run launches for the command line; returns the exit status (errors raise).

    0, or 1 with ``fail_on_judder`` when a launch's status is not ``ok`` or its Table 2
    verdict is not ``acceptable``.
    """
    from judderlab.vehicle.launch import (
        simulate_launch,
        simulate_launches,
    )

    vehicle, scenario = resolve_launch(vehicle_path, preset)
    scenario = with_engine(scenario, engine)
    cases = _cases(laws, material, conditions)
    inputs = [Path(p) for p in (vehicle_path, material) if p is not None]
    if out is not None:  # refused before any launch runs
        from judderlab.atomic import check_output_directory

        check_output_directory(out, overwrite=overwrite, inputs=inputs)
    if xlsx is not None:
        write_xlsx_summary(xlsx, None, overwrite=overwrite, check=True)
    from judderlab.progress import progress_callback
    from judderlab._figure import PlotWorker

    # the plots' process imports matplotlib on the other core while the launches run
    with PlotWorker(start=out is not None) as worker:
        if solver == "reference":
            results = []
            with progress_callback("simulating launches") as progress:
                for k, c in enumerate(cases):
                    results.append(simulate_launch(vehicle, c.law, scenario, solver="reference", label=c.label))
                    if progress is not None:
                        progress(k + 1, len(cases))
        else:
            with progress_callback("simulating launches") as progress:
                results = simulate_launches(vehicle, cases, scenario, progress=progress)
        # every launch record states its rating window and rule (judder_window_s: the part measured)
        records = [r.to_dict() for r in results]
        if as_json:
            print(json.dumps(records, indent=2, default=_json_default))
        else:
            _print_table(results, vehicle)
        if out is not None:  # committed whole (judderlab.vehicle.rundir)
            from judderlab.vehicle.rundir import launch_run_info, write_launch_dir

            info = launch_run_info(results, scenario=scenario, vehicle_file=vehicle_path, preset=preset,
                                   material_file=material, laws=laws, conditions=conditions, solver=solver,
                                   command_line=command)
            with flags(out="--out"):
                written = write_launch_dir(out, results, run_info=info, records=records, inputs=inputs,
                                           overwrite=overwrite, worker=worker)

            _done(f"results written to {out} ({len(written)} files)", as_json)
        if xlsx is not None:
            from judderlab.frame import launches_frame

            write_xlsx_summary(xlsx, launches_frame(results), overwrite=overwrite)
            _done(f"launch table written to {xlsx}", as_json)

    failed = sum(r.status != "ok" for r in results)
    unacceptable = sum(r.status == "ok" and (r.rating is None or r.rating.verdict != "acceptable") for r in results)
    n = len(results)
    parts = ([f"{failed} of {n} launches did not finish"] * bool(failed)
             + [f"{unacceptable} of {n} launches not rated acceptable"] * bool(unacceptable))
    return _fail_status(fail_on_judder, "; ".join(parts) or None)


def _fmt(x, spec=".3f"):
    """A table cell: ``spec``'s decimals, at most 4 significant digits, no -0 (judderlab.numfmt)."""
    from judderlab.numfmt import fixed

    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return fixed(x, int(spec.strip(".f") or 0))


def _print_table(results, vehicle):
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    table = Table(title=escape(f"vehicle launch: {vehicle.name}, {vehicle.grade * 100:g} % grade"))
    for name in ("case", "law", "lock-up [s]", "p2p accel. [m/s^2]", "frequency [Hz]", "band [Hz]",
                 "Table 2 note", "Table 2 index", "verdict", "clutch energy [kJ]",
                 "peak specific friction power [W/cm^2]", "status"):
        table.add_column(name, justify="left" if name in ("case", "law", "verdict", "status") else "right")
    for r in results:
        j, g = r.judder, r.rating
        band = "-" if j is None else f"{j.band_hz[0]:.1f}-{j.band_hz[1]:.1f}"
        table.add_row(escape(r.label), escape(r.law), _fmt(r.lockup_time_s), _fmt(r.accel_p2p_ms2, ".2f"),
                      _fmt(None if j is None else j.frequency_hz, ".2f"), band,
                      "-" if g is None else f"{g.note:g}", "-" if g is None else str(g.index),
                      "-" if g is None else escape(g.verdict),
                      # energies of a run that stopped are those of its last step, not of a launch
                      _fmt(r.dissipated_energy_J / 1e3 if r.status == "ok" else None, ".1f"),
                      # no Fig. 31 regime: its limits are of the mean power over working and cooling
                      # time (thesis §3.18), not of one launch's peak
                      _fmt(r.peak_specific_power_W_cm2, ".1f") if r.status == "ok" else "-", escape(r.status))
    console = Console()
    if not console.is_terminal:
        console = Console(width=180)
    console.print(table)
    console.print(escape("p2p: largest cycle peak-to-peak of the longitudinal acceleration in the judder band "
                         "(half an octave around the first slipping mode) during slip; rating: thesis Table 2 "
                         "(ZF Sachs, ABNT NBR 14375). Peak specific friction power: the launch's largest "
                         "friction power per facing area (the Fig. 31 limits are of a mean power and are "
                         "not applied)."), soft_wrap=True)


def run_modes_command(vehicle_path, preset, law_text, as_json) -> int:
    """Print the driveline modes, slipping and locked."""
    from judderlab.friction.materials import parse_law
    from judderlab.vehicle.modes import driveline_modes

    vehicle, scenario = resolve_launch(vehicle_path, preset)
    law = None if law_text is None else parse_law(law_text, field="--law")
    modes = driveline_modes(vehicle, law, scenario)
    if as_json:
        print(json.dumps([m.to_dict() for m in modes], indent=2))
        return 0
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    table = Table(title=escape(f"driveline modes: {vehicle.name}"))
    for name in ("phase", "f_n [Hz]", "f_d [Hz]", "damping ratio", "growth [1/s]"):
        table.add_column(name, justify="left" if name == "phase" else "right")
    for m in modes:
        table.add_row(m.phase, _fmt(m.frequency_hz, ".2f"), _fmt(m.damped_frequency_hz, ".2f"),
                      _fmt(m.damping_ratio, ".4f"), _fmt(m.growth_rate_per_s, ".3f"))
    Console().print(table)
    return 0
