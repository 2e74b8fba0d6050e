"""``judderlab programme`` and ``judderlab launch-mc`` (stdlib + typer only at module level;
the work is in cli_impl)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def register(app: typer.Typer) -> None:
    """Add ``programme`` and ``launch-mc`` to the judderlab CLI."""

    @app.command()
    def programme(
        material: Annotated[Path, typer.Argument(
            metavar="MATERIAL.toml", exists=True, dir_okay=False, readable=True,
            help="Material file whose temperature conditions (60C, 150C, 250C, after-cooling-...) "
                 "give the friction map mu(v, T).")],
        programme_file: Annotated[Path | None, typer.Option(
            "--programme", metavar="P.toml", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Programme file (stages of speed, target temperature, engagements, pause, cooling; "
                 "see docs/programme.md). Default: the thesis-like 60,000-engagement programme.")] = None,
        engagements: Annotated[int | None, typer.Option(
            "--engagements", "-n", metavar="N", min=1, show_default=False,
            help="Total engagements, shared out over the stages in proportion.")] = None,
        seed: Annotated[int | None, typer.Option(
            "--seed", metavar="S", min=0, show_default=False,
            help="Seed of the friction-law scatter (default: the programme's).")] = None,
        scheduler: Annotated[str | None, typer.Option(
            "--scheduler", metavar="ADDR", show_default=False,
            help="Run the chunks on this Dask scheduler, e.g. tcp://10.0.0.5:8786.")] = None,
        workers: Annotated[int | None, typer.Option(
            "--workers", metavar="N", min=1, show_default=False,
            help="Run the chunks on a local Dask cluster of N worker processes (loopback).")] = None,
        chunk_size: Annotated[int | None, typer.Option(
            "--chunk-size", metavar="N", min=1, show_default=False,
            help="Engagements per task (default: the programme's; never changes the numbers).")] = None,
        out: Annotated[Path | None, typer.Option(
            "--out", "-o", metavar="DIR", show_default=False,
            help="Write stages.csv/json, engagements.csv, run.json and the finished chunks to DIR; "
                 "a repeated or interrupted run resumes from the chunks there.")] = None,
        as_json: Annotated[bool, typer.Option(
            "--json", help="Print the metadata and one record per stage as JSON on stdout.")] = False,
        fail_on_judder: Annotated[bool, typer.Option(
            "--fail-on-judder",
            help="Exit with status 1 when a stage has judder-prone engagements (R >= 0.10 Nms); "
                 "outputs are still written.")] = False,
        overwrite: Annotated[bool, typer.Option(
            "--overwrite", help="Replace a finished run in DIR (its chunks are still reused).")] = False,
        max_engagements: Annotated[int | None, typer.Option(
            "--max-engagements", metavar="N", min=1, show_default=False,
            help="Raise the limit on the engagements of one run (default 10,000,000).")] = None,
    ) -> None:
        """Bench programme as a digital twin: thousands of engagements with clutch heating.

        Runs a judder-bench programme (thesis §5: 60,000 engagements at 200/500/800 rpm and
        about 60/150/250 °C) on the virtual bench: the pressure plate heats with each
        engagement's friction energy and cools between them, the friction law follows its
        temperature (and the after-cooling state), and each engagement's law scatters, so
        each stage gives a distribution of R and a probability of judder (R >= 0.10 Nms).

        \b
        Examples:
          judderlab programme src/judderlab/friction/data/gregori2010_F6.toml
          judderlab programme F6.toml --engagements 6000 --seed 3 --json
          judderlab programme F6.toml --programme my_programme.toml --out prog-out
          judderlab programme F6.toml --workers 2 --out prog-out
          judderlab programme F6.toml --scheduler tcp://127.0.0.1:8786
          judderlab programme src/judderlab/friction/data/gregori2010_F8.toml -n 60 --fail-on-judder
        """
        from judderlab.cli import _command_line
        from judderlab.programme.cli_impl import run_programme_command

        status = run_programme_command(material, programme_file, engagements, seed, scheduler, workers, chunk_size,
                                       out, as_json, fail_on_judder=fail_on_judder, command=_command_line(),
                                       overwrite=overwrite, max_engagements=max_engagements)
        if status:
            raise typer.Exit(status)

    @app.command("launch-mc")
    def launch_mc(
        material: Annotated[Path | None, typer.Argument(
            metavar="[MATERIAL.toml]", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Material file; its --condition gives the nominal law (or use --law).")] = None,
        condition: Annotated[str | None, typer.Option(
            "--condition", metavar="NAME", show_default=False,
            help="Condition of MATERIAL.toml, e.g. after-cooling-250C.")] = None,
        temperature: Annotated[str | None, typer.Option(
            "--temperature", metavar="T", show_default=False,
            help="Facing temperature, e.g. 200degC: the law of MATERIAL.toml's friction map mu(v, T) "
                 "(interpolated between its temperature conditions; see docs/programme.md).")] = None,
        law: Annotated[str | None, typer.Option(
            "--law", metavar="LAW", show_default=False,
            help='Nominal friction law, e.g. "linear(mu0=0.43, slope=-0.0015)" (v in m/s, slope in s/m).')] = None,
        vehicle: Annotated[Path | None, typer.Option(
            "--vehicle", metavar="VEHICLE.toml", exists=True, dir_okay=False, readable=True, show_default=False,
            help="Nominal vehicle file ([vehicle] table; its [launch] table, if any, gives the launch scenario; "
                 "see docs/vehicle.md), recorded with its SHA-256 in run.json. Default: --preset c180.")] = None,
        preset: Annotated[str | None, typer.Option(
            "--preset", metavar="NAME", show_default=False,
            help="Shipped vehicle preset instead of a file (as judderlab launch --preset). Default: c180.")] = None,
        launches: Annotated[int, typer.Option(
            "--launches", "-n", metavar="N", min=1, help="Number of launches.")] = 200,
        seed: Annotated[int, typer.Option("--seed", metavar="S", min=0, help="Seed of the scatter.")] = 0,
        scheduler: Annotated[str | None, typer.Option(
            "--scheduler", metavar="ADDR", show_default=False, help="Dask scheduler, e.g. tcp://10.0.0.5:8786.")] = None,
        workers: Annotated[int | None, typer.Option(
            "--workers", metavar="N", min=1, show_default=False, help="Local Dask cluster of N processes.")] = None,
        chunk_size: Annotated[int, typer.Option(
            "--chunk-size", metavar="N", min=1, help="Launches per task.")] = 100,
        out: Annotated[Path | None, typer.Option(
            "--out", "-o", metavar="DIR", show_default=False,
            help="Write bands.json, launches.csv, run.json and the finished chunks (resumable) to DIR.")] = None,
        as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON.")] = False,
        fail_on_judder: Annotated[bool, typer.Option(
            "--fail-on-judder",
            help="Exit with status 1 when a share of the rated launches is above the acceptable band "
                 "(Table 2 note 2.5) or launches diverged or were unrated; outputs are still written.")] = False,
        overwrite: Annotated[bool, typer.Option(
            "--overwrite", help="Replace a finished run in DIR (its chunks are still reused).")] = False,
        max_launches: Annotated[int | None, typer.Option(
            "--max-launches", metavar="N", min=1, show_default=False,
            help="Raise the limit on the launches of one run (default 1,000,000).")] = None,
    ) -> None:
        """Monte Carlo of vehicle launches (C180 by default): shares of the Table 2 bands.

        Scatters the friction law (mu0, gradient) and the vehicle (clamp load, driveline
        damping, mass) around their nominal values (stated distributions, seeded), simulates
        each hill start and rates its judder by Table 2 (thesis §8-9). Every launch is
        counted: the shares at each note plus the diverged (did not finish) and unrated
        (not measurable) launches add up to all launches.

        \b
        Examples:
          judderlab launch-mc --law "linear(mu0=0.43, slope=-0.0015)" --launches 500
          judderlab launch-mc src/judderlab/friction/data/gregori2010_F9.toml --condition after-cooling-250C --json
          judderlab launch-mc src/judderlab/friction/data/gregori2010_F8.toml --temperature 100degC
          judderlab launch-mc --law "linear(mu0=0.43, slope=0.013)" -n 2000 --workers 2 --out mc-out
          judderlab launch-mc --law "linear(mu0=0.43, slope=-0.0015)" -n 20 --fail-on-judder
          judderlab launch-mc --law "linear(mu0=0.43, slope=0.013)" --vehicle examples/vehicles/c180_launch.toml
        """
        from judderlab.cli import _command_line
        from judderlab.programme.cli_impl import run_launch_mc_command

        status = run_launch_mc_command(material, condition, law, launches, seed, scheduler, workers, chunk_size, out,
                                       as_json, temperature=temperature, fail_on_judder=fail_on_judder,
                                       command=_command_line(), vehicle_path=vehicle, preset=preset,
                                       overwrite=overwrite, max_launches=max_launches)
        if status:
            raise typer.Exit(status)
