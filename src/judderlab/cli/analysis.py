"""``judderlab stability``, ``judderlab map`` and ``judderlab pca`` (stdlib + typer only at module level)."""

from __future__ import annotations

import enum
import json
from pathlib import Path
from typing import Annotated

import typer

from judderlab.cli._options import FailOnJudder, InputFile, Json, Law, OutDir, Overwrite
from judderlab.cli._common import _done, _fail_status, _json_default, _print_summary_table, flags
from judderlab.safetext import terminal_safe


class Preset(str, enum.Enum):
    """Networks the analysis commands offer: names of the analysis presets
    (judderlab.analysis.presets.ANALYSIS_PRESETS) and of the shipped vehicles
    (judderlab.vehicle.load_vehicle), resolved by judderlab.vehicle.stability.analysis_preset.
    Written out here so that --help imports no registry."""

    bench = "bench"
    maucher = "maucher"
    c180 = "c180"


def _network(model, preset, law_text):
    from judderlab.errors import ModelError

    law = None
    if law_text is not None:
        from judderlab.friction.materials import parse_law

        law = parse_law(law_text, field="--law")
    if model is not None:
        if preset is not None:
            raise ModelError("give either MODEL.toml or --preset, not both", field="--preset")
        if law is not None:
            raise ModelError("--law applies to a preset; a model file carries its own laws", field="--law")
        from judderlab.drivetrain.modelfile import load_model

        return load_model(model).network, str(model), {}
    from judderlab.vehicle.stability import analysis_options, preset_network

    name = (preset or Preset.bench).value
    with flags(preset="--preset"):
        return preset_network(name, law), f"preset {name}", analysis_options(name)


def register(app: typer.Typer) -> None:
    """Add ``stability``, ``map`` and ``pca`` to the judderlab CLI."""

    @app.command()
    def stability(
        model: InputFile(
            Path | None, metavar="[MODEL.toml]", argument=True, show_default=False,
            help="Model file of the network (default: --preset bench).") = None,
        preset: Annotated[Preset | None, typer.Option(
            "--preset", show_default=False,
            help="bench: the judder bench (thesis §5); maucher: two-mass driveline with disc damper; "
                 "c180: the Mercedes-Benz C180 launch.")] = None,
        law: Law(
            'Friction law of the preset, e.g. "linear(mu0=0.5, gradient=-0.003)" (v in m/s, gradient in s/m). '
            "Default: 0.50 - 0.003 v (bench, maucher), 0.43 - 0.0015 v (c180).") = None,
        clutch: Annotated[str | None, typer.Option(
            "--clutch", metavar="NAME", show_default=False,
            help="The slipping clutch whose gradient is varied (default: the only one).")] = None,
        at_time: Annotated[float | None, typer.Option(
            "--time", metavar="SECONDS", show_default=False,
            help="Linearise at this time (default: when every clamp load is at its maximum).")] = None,
        as_json: Json() = False,
        fail_on_judder: FailOnJudder("Exit with status 1 when the stability margin is negative.") = False,
    ) -> None:
        """Critical friction gradient, stability margin and modes of a slipping clutch.

        Linearises the network about its slipping state (the clutch acts as the damper
        i F_n r_m^2 mu'(v_op) between its nodes; stuck clutches are merged, never
        linearised), finds the gradient mu'_crit at which the least-damped mode loses
        stability and the margin i F_n r_m^2 (mu' - mu'_crit) in N m s - comparable with
        the bench R factor and the 0.05-0.10 N m s of real drivelines. See docs/stability.md.

        \b
        Examples:
          judderlab stability
          judderlab stability --preset bench --law "linear(mu0=0.5, gradient=-0.003)" --json
          judderlab stability --preset c180 --law "linear(mu0=0.43, gradient=0.013)"
          judderlab stability examples/wear_dyno_engagement.toml --json
          judderlab stability --preset bench --law "linear(mu0=0.5, gradient=-0.02)" --fail-on-judder
        """
        from judderlab import __version__
        from judderlab.analysis.stability import critical_slope

        network, source, options = _network(model, preset, law)
        if clutch is not None:
            options["clutch"] = clutch
        if at_time is not None:
            options["time"] = at_time
        res = critical_slope(network, **options)
        from judderlab.analysis.stability import clutch_state_at, linearisation_warning

        check = clutch_state_at(network, res.clutch, res.time)
        record = {"judderlab": __version__, "source": source, "law": law, **res.to_dict(),
                  "linearisation": {"time_s": res.time, "assumed_state": "slipping",
                                    "simulated_state": check.state, "sliding_speed_m_per_s": res.sliding_speed,
                                    "warning": linearisation_warning(res, check)}}
        if as_json:
            typer.echo(json.dumps(record, indent=2, default=_json_default))
        else:
            _print_stability(res, source, check)
        if linearisation_warning(res, check):
            typer.echo(f"warning: {linearisation_warning(res, check)}", err=True)

        status = _fail_status(fail_on_judder, f"stability margin {res.margin:.4g} N m s/rad < 0 (self-excited)"
                              if res.margin is not None and res.margin < 0 else None)
        if status:
            raise typer.Exit(status)

    @app.command("map")
    def map_command(
        x: Annotated[str, typer.Option(
            "--x", metavar="NAME=START:STOP:COUNT",
            help="Horizontal axis, e.g. damping=0.01:0.4:50. Names: gradient (alias slope), damping, stiffness "
                 "(every preset); force, inertia, speed (bench, maucher); damper_stiffness, disc_inertia, "
                 "damper_damping (maucher, c180); gearbox_inertia, half_shaft_damping (c180); or a dotted "
                 "parameter path such as bar.stiffness.")],
        y: Annotated[str, typer.Option(
            "--y", metavar="NAME=START:STOP:COUNT", help="Vertical axis, e.g. gradient=-0.02:0.02:50.")],
        preset: Annotated[Preset, typer.Option(
            "--preset", help="Network to map: bench, maucher, or c180 (the launch's slip window).")] = Preset.bench,
        law: Law('Linear friction law mu0 + gradient v, e.g. "linear(mu0=0.5, gradient=-0.003)"; '
                 "its gradient is the default of a map without a gradient axis.") = None,
        no_linear: Annotated[bool, typer.Option(
            "--no-linear", help="Skip the linear analysis of every point.")] = False,
        out: OutDir("Write map.csv, map.json, map.png (growth rate) and map_amplitude.png to DIR.") = None,
        as_json: Json("Print the summary as JSON.") = False,
        overwrite: Overwrite() = False,
        max_points: Annotated[int | None, typer.Option(
            "--max-points", metavar="N", min=1, show_default=False,
            help="Raise the limit on the grid points of one map (default 40,000, about 200 x 200).")] = None,
    ) -> None:
        """Judder map over two parameters: batched simulation beside the linear analysis.

        Every grid point is simulated (one kernel batch) and its growth rate d ln A/dt and
        amplitude measured in the slip window; each point is also linearised. The heat map
        shows the simulated growth with both stability boundaries (Maucher's Figs. 38-40).

        \b
        Examples:
          judderlab map --preset bench --x damping=0.01:0.4:50 --y gradient=-0.02:0.02:50 --out map-out
          judderlab map --preset bench --x force=500:3000:40 --y gradient=-0.02:0.02:40 --json
          judderlab map --preset maucher --x damper_stiffness=200:2000:30 --y disc_inertia=0.002:0.02:30 -o fig40
          judderlab map --preset c180 --x damper_stiffness=150:1500:20 --y gradient=-0.002:0.002:20 -o c180-map
        """
        from judderlab._figure import PlotWorker
        from judderlab.analysis.maps import parameter_map, parse_axis
        from judderlab.vehicle.stability import map_preset

        law_obj = None
        if law is not None:
            from judderlab.friction.materials import parse_law

            law_obj = parse_law(law, field="--law")
        if out is not None:
            from judderlab.atomic import check_output_directory

            check_output_directory(out, overwrite=overwrite)
        from judderlab.limits import check_map_grid

        check_map_grid(x, y, limit=max_points)  # before the axes allocate anything
        with flags(law="--law", preset="--preset"):
            p = map_preset(preset.value, law_obj)
        xa, ya = parse_axis(x, p.axes, "--x"), parse_axis(y, p.axes, "--y")
        from judderlab.progress import progress_callback

        # the plots' process imports matplotlib on the other core while the grid is simulated
        with PlotWorker(start=out is not None) as worker:
            with progress_callback("map: simulating grid points") as progress:
                with flags(y="--y"):
                    result = parameter_map(p, xa, ya, linear=not no_linear, progress=progress)
            result.metadata["law"] = law
            summary = result.summary()
            if out is not None:  # built beside DIR, committed whole
                from judderlab.atomic import output_directory

                if not as_json:  # the table's modules imported while this process waits for the plots
                    _import_in_background("rich.console", "rich.table")
                with output_directory(out, overwrite=overwrite) as stage:
                    written = result.write(stage, amplitude=True, worker=worker)
                summary["written"] = [str(Path(out) / Path(w).relative_to(stage)) for w in written]
        if as_json:
            typer.echo(json.dumps(summary, indent=2, default=_json_default))
        else:
            _print_summary_table(summary, title=f"judder map, preset {preset.value}")
        if out is not None:
            _done(f"map written to {out}", as_json)


    @app.command("pca")
    def pca_command(
        measurements: InputFile(
            list[Path] | None, metavar="[R_VALUES.csv ...]", argument=True, show_default=False,
            help="CSV files of R values (columns material, condition, R_Nms, optionally source; "
                 "source defaults to the file name), e.g. the judder bench's measurements.") = None,
        material: InputFile(
            list[Path] | None, "--material", metavar="M.toml", show_default=False, material=True,
            help="Material files to run on the virtual bench (500 rpm) as the source 'simulation'. "
                 "Repeatable; default: the shipped thesis materials F6, F8, F9.") = None,
        no_simulation: Annotated[bool, typer.Option(
            "--no-simulation", help="Only the CSV sources (no virtual-bench run).")] = False,
        out: OutDir(
            "Write pca.json (summary, scores, loadings), scores.csv and the biplot pca.png to DIR.") = None,
        as_json: Json() = False,
        overwrite: Overwrite() = False,
    ) -> None:
        """PCA of R factors per material, condition and source: bench against simulation (thesis Fig. 64).

        Each (material, source) pair is an observation, each condition a variable (its R
        factor); variables are standardised, conditions missing for any observation are
        left out and named. Prints the explained variance and the scores on PC1/PC2; the
        biplot shows whether bench and simulation group per material.

        \b
        Examples:
          judderlab pca --json
          judderlab pca bench_measurements.csv --out pca-out
          judderlab pca bench_measurements.csv --material my_facing.toml --json
        """
        from judderlab.analysis.pca import pca_r_values, read_r_values_csv, virtual_bench_r_values
        from judderlab.errors import ModelError

        inputs = [*(measurements or []), *(material or [])]
        if out is not None:
            from judderlab.atomic import check_output_directory

            check_output_directory(out, overwrite=overwrite, inputs=inputs)
        from judderlab._figure import PlotWorker

        with PlotWorker(start=out is not None) as worker:  # imports matplotlib while the bench runs
            values = [v for path in measurements or [] for v in read_r_values_csv(path)]
            if not no_simulation:
                mats = None
                if material:
                    from judderlab.friction.materials import load_material

                    mats = [load_material(m) for m in material]
                values += virtual_bench_r_values(mats)
            if not values:
                raise ModelError("no R values: give CSV files, or leave out --no-simulation", field="R_VALUES.csv")
            result = pca_r_values(values)
            record = result.record(inputs)
            if out is not None:
                with flags(out="--out"):
                    result.write(out, record=record, inputs=inputs, overwrite=overwrite, worker=worker)
        if as_json:
            typer.echo(json.dumps(record, indent=2, default=_json_default))
        else:
            ratio = result.explained_variance_ratio
            typer.echo("explained variance: " + ", ".join(f"PC{k + 1} {100 * r:.2f} %"
                                                           for k, r in enumerate(ratio[:3])))
            for name, (a, b) in record["scores"].items():
                typer.echo(terminal_safe(f"  {name:<32} PC1 {a:+.3f}  PC2 {b:+.3f}"))
            if result.dropped:
                typer.echo("conditions left out (missing for some observation): " + ", ".join(result.dropped))
        if out is not None:
            from judderlab.progress import info

            info(f"results written to {out}")


def _import_in_background(*modules: str) -> None:
    """Import ``modules`` on a thread of their own (the command goes on; a later import of
    one of them waits for it to finish)."""
    import importlib
    import threading

    def load():
        for name in modules:
            importlib.import_module(name)

    threading.Thread(target=load, name="judderlab-import", daemon=True).start()


def _print_stability(res, source, check=None):
    from rich.console import Console
    from judderlab.safetext import markup_safe as escape
    from rich.table import Table

    console = Console()
    if not console.is_terminal:
        console = Console(width=140)

    def fmt(v, spec=".4g"):
        return "n/a" if v is None else format(v, spec)

    head = Table(title=escape(f"stability of {source}, clutch '{res.clutch}' at t = {res.time:g} s"))
    head.add_column("quantity")
    head.add_column("value", justify="right")
    for name, val in (("sliding speed v_op [m/s]", fmt(res.sliding_speed)),
                      ("operating gradient mu'(v_op) [s/m]", fmt(res.operating_slope)),
                      ("i F_n r_m^2 [N m s/rad per s/m]", fmt(res.damping_factor)),
                      ("critical gradient mu'_crit [s/m]", fmt(res.critical_slope)),
                      ("stability margin [N m s/rad]", fmt(res.margin)),
                      ("largest growth rate [1/s]", fmt(res.growth_rate)),
                      ("linearised at", f"t = {res.time:.4g} s, clutch assumed slipping (simulated: "
                                        f"{check.state if check else 'not checked'})"),
                      ("verdict", "stable" if res.stable else "judders (self-excited)")):
        head.add_row(escape(name), escape(val))
    console.print(head)
    modes = Table(title="modes at the operating point")
    for col in ("#", "f_n [Hz]", "f_d [Hz]", "damping ratio", "growth [1/s]", "largest nodes of the shape"):
        modes.add_column(col, justify="left" if col.startswith("largest") else "right")
    for k, m in enumerate(res.modes, start=1):
        big = sorted(m.shape.items(), key=lambda kv: -abs(kv[1]))[:3]
        shape = ", ".join(f"{n} {abs(v):.2f}" for n, v in big if abs(v) > 1e-3)
        modes.add_row(str(k), f"{m.frequency_hz:.4g}", f"{m.damped_frequency_hz:.4g}", f"{m.damping_ratio:.4g}",
                      f"{m.growth_rate:.4g}", escape(shape))
    console.print(modes)
    if res.message:
        console.print(escape(res.message), soft_wrap=True)
