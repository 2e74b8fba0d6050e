"""The ``judderlab programme`` command: arguments, table, files (imported lazily)."""


from __future__ import annotations

from pathlib import Path
from typing import Annotated
import json
import sys
import warnings

import typer

from judderlab.cli._options import (
    FailOnJudder, InputFile, Json, Law, OutDir, Overwrite, Preset, Xlsx, write_xlsx_summary,
)
from judderlab.cli._common import _command_line, _done, _fail_status, flags, vehicle_input
from judderlab.errors import ModelError
from judderlab.provenance import sha256_of
from judderlab.safetext import terminal_safe

__all__ = ['register', 'run_launch_mc_command', 'run_programme_command']


def register(app: typer.Typer) -> None:
    """Add ``programme`` and ``launch-mc`` to the judderlab CLI."""

    @app.command()
    def programme(
        material: InputFile(
            Path, metavar="MATERIAL.toml", argument=True, material=True,
            help="Material file whose temperature conditions (60C, 150C, 250C, after-cooling-...) "
                 "give the friction map mu(v, T)."),
        programme_file: InputFile(
            Path | None, "--programme", metavar="P.toml", show_default=False,
            help="Programme file (stages of speed, target temperature, engagements, pause, cooling; "
                 "see docs/programme.md). Default: the thesis-like 60,000-engagement programme.") = None,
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
        out: OutDir("Write stages.csv/json, engagements.csv, run.json and the finished chunks to DIR; "
                    "a repeated or interrupted run resumes from the chunks there.") = None,
        as_json: Json("Print the metadata and one record per stage as JSON on stdout.") = False,
        fail_on_judder: FailOnJudder(
            "Exit with status 1 when a stage has judder-prone engagements (R >= 0.10 Nms); "
            "outputs are still written.") = False,
        xlsx: Xlsx("Write the stage table (one row per stage, units in the header row, judder-prone "
                   "counts coloured like the report's stage rows) to FILE.xlsx; needs judderlab[excel].") = None,
        overwrite: Overwrite("Replace a finished run in DIR (its chunks are still reused) or an --xlsx "
                             "file.") = False,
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
        status = run_programme_command(material, programme_file, engagements, seed, scheduler, workers, chunk_size,
                                       out, as_json, fail_on_judder=fail_on_judder, command=_command_line(),
                                       overwrite=overwrite, max_engagements=max_engagements, xlsx=xlsx)
        if status:
            raise typer.Exit(status)

    @app.command("launch-mc")
    def launch_mc(
        material: InputFile(
            Path | None, metavar="[MATERIAL.toml]", argument=True, show_default=False, material=True,
            help="Material file; its --condition gives the nominal law (or use --law).") = None,
        condition: Annotated[str | None, typer.Option(
            "--condition", metavar="NAME", show_default=False,
            help="Condition of MATERIAL.toml, e.g. after-cooling-250C.")] = None,
        temperature: Annotated[str | None, typer.Option(
            "--temperature", metavar="T", show_default=False,
            help="Facing temperature, e.g. 200degC: the law of MATERIAL.toml's friction map mu(v, T) "
                 "(interpolated between its temperature conditions; see docs/programme.md).")] = None,
        law: Law('Nominal friction law, e.g. "linear(mu0=0.43, gradient=-0.0015)" (v in m/s, gradient in s/m).') = None,
        vehicle: InputFile(
            Path | None, "--vehicle", metavar="VEHICLE.toml", show_default=False,
            help="Nominal vehicle file ([vehicle] table; its [launch] table, if any, gives the launch scenario; "
                 "see docs/vehicle.md), recorded with its SHA-256 in run.json. Default: --preset c180.") = None,
        preset: Preset(
            "Shipped vehicle preset instead of a file (as judderlab launch --preset). Default: c180.") = None,
        launches: Annotated[int, typer.Option(
            "--launches", "-n", metavar="N", min=1, help="Number of launches.")] = 200,
        seed: Annotated[int, typer.Option("--seed", metavar="S", min=0, help="Seed of the scatter.")] = 0,
        scheduler: Annotated[str | None, typer.Option(
            "--scheduler", metavar="ADDR", show_default=False, help="Dask scheduler, e.g. tcp://10.0.0.5:8786.")] = None,
        workers: Annotated[int | None, typer.Option(
            "--workers", metavar="N", min=1, show_default=False, help="Local Dask cluster of N processes.")] = None,
        chunk_size: Annotated[int, typer.Option(
            "--chunk-size", metavar="N", min=1, help="Launches per task.")] = 256,
        out: OutDir("Write bands.json, launches.csv, run.json and the finished chunks (resumable) to DIR.") = None,
        as_json: Json() = False,
        fail_on_judder: FailOnJudder(
            "Exit with status 1 when a share of the rated launches is above the acceptable band "
            "(Table 2 note 2.5) or launches diverged or were unrated; outputs are still written.") = False,
        xlsx: Xlsx("Write the launch table (one row per launch, units in the header row, Table 2 verdicts "
                   "coloured like the report) to FILE.xlsx; needs judderlab[excel].") = None,
        overwrite: Overwrite("Replace a finished run in DIR (its chunks are still reused) or an --xlsx "
                             "file.") = False,
        max_launches: Annotated[int | None, typer.Option(
            "--max-launches", metavar="N", min=1, show_default=False,
            help="Raise the limit on the launches of one run (default 1,000,000).")] = None,
    ) -> None:
        """Monte Carlo of vehicle launches (C180 by default): shares of the Table 2 bands.

        Scatters the friction law (mu0, gradient) and the vehicle (clamp load, driveline
        damping, mass) around their nominal values (stated distributions, seeded), simulates
        each hill start and rates its judder by Table 2 (thesis ch. 8). Every launch is
        counted: the shares at each note plus the diverged (did not finish) and unrated
        (not measurable) launches add up to all launches.

        \b
        Examples:
          judderlab launch-mc --law "linear(mu0=0.43, gradient=-0.0015)" --launches 500
          judderlab launch-mc src/judderlab/friction/data/gregori2010_F9.toml --condition after-cooling-250C --json
          judderlab launch-mc src/judderlab/friction/data/gregori2010_F8.toml --temperature 100degC
          judderlab launch-mc --law "linear(mu0=0.43, gradient=0.013)" -n 2000 --workers 2 --out mc-out
          judderlab launch-mc --law "linear(mu0=0.43, gradient=-0.0015)" -n 20 --fail-on-judder
          judderlab launch-mc --law "linear(mu0=0.43, gradient=0.013)" --vehicle examples/vehicles/c180_launch.toml
        """
        status = run_launch_mc_command(material, condition, law, launches, seed, scheduler, workers, chunk_size, out,
                                       as_json, temperature=temperature, fail_on_judder=fail_on_judder,
                                       command=_command_line(), vehicle_path=vehicle, preset=preset,
                                       overwrite=overwrite, max_launches=max_launches, xlsx=xlsx)
        if status:
            raise typer.Exit(status)


def run_programme_command(material_path, programme_path, engagements, seed, scheduler, workers, chunk_size, out,
                          as_json, *, fail_on_judder=False, command="", overwrite=False, max_engagements=None,
                          xlsx=None) -> int:
    """Run the programme for the command line; returns the exit status (errors raise).

    0, or 1 with ``fail_on_judder`` when a stage has judder-prone engagements.
    """
    from judderlab.friction.materials import load_material
    from judderlab.friction.thermal_map import ExtrapolationWarning
    from judderlab.programme.file import default_programme, load_programme
    from judderlab.programme.runner import run_programme
    from judderlab.progress import progress_callback

    if scheduler is not None and workers is not None:
        raise ModelError("give either --scheduler or --workers, not both", field="--scheduler")
    inputs = [Path(material_path)] + ([Path(programme_path)] if programme_path else [])
    if out is not None:  # refused before any chunk is written (an input inside DIR, a file, a finished run)
        from judderlab.atomic import check_output_directory

        out = Path(out)
        check_output_directory(out, overwrite=overwrite, inputs=inputs, resumable=True)
    if xlsx is not None:
        write_xlsx_summary(xlsx, None, overwrite=overwrite, check=True)
    material = load_material(material_path)
    programme = load_programme(programme_path) if programme_path else default_programme()
    from judderlab.limits import check_engagements

    check_engagements(engagements if engagements is not None else programme.engagements,
                      dt=programme.bench.dt, limit=max_engagements)
    from judderlab.programme.result import SUMMARY_KEYS, EngagementCsvWriter

    # the result keeps the columns of the stage table and plots only; with --out the
    # engagement table goes to disk chunk by chunk as the chunks finish (a file beside DIR,
    # moved into the run folder at the end): memory flat in the programme's length
    csv_file = sink = None
    if out is not None:
        import tempfile

        from judderlab.errors import OutputError

        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            fd, csv_path = tempfile.mkstemp(prefix=f".{out.name}.engagements-", suffix=".csv.tmp", dir=out.parent)
        except OSError as exc:
            raise OutputError(f"could not be written: {exc.strerror or exc}", file=out, field="--out") from None
        csv_file = open(fd, "w", encoding="utf-8", newline="")
        sink = EngagementCsvWriter(csv_file, [s.name for s in programme.stages]).write
    from judderlab._figure import PlotWorker

    # the plots' process imports matplotlib while the programme runs
    worker = PlotWorker(start=out is not None)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ExtrapolationWarning)
            with progress_callback("engagements") as progress, flags(seed="--seed"):
                result = run_programme(material, programme, engagements=engagements, seed=seed,
                                       scheduler=scheduler, workers=workers, out=out, chunk_size=chunk_size,
                                       progress=progress, keep=SUMMARY_KEYS, engagement_sink=sink)
        if csv_file is not None:
            csv_file.close()
        return _programme_outputs(result, caught, inputs, command, as_json, out, overwrite, xlsx, fail_on_judder,
                                  csv_path if csv_file is not None else None, worker)
    finally:
        worker.close()
        if csv_file is not None:
            csv_file.close()
            Path(csv_path).unlink(missing_ok=True)  # moved into DIR, or left by a failure


def _programme_outputs(result, caught, inputs, command, as_json, out, overwrite, xlsx, fail_on_judder, csv_path,
                       worker=None):
    """The programme command's table or JSON, files (the plots by ``worker``) and exit status."""
    from judderlab.friction.thermal_map import ExtrapolationWarning

    notes = [str(w.message) for w in caught if issubclass(w.category, ExtrapolationWarning)]
    result.metadata["inputs"] = [{"path": str(p), "sha256": sha256_of(p)}
                                 for p in inputs]
    result.metadata["command"] = "judderlab programme"  # the report recognises the run directory by this
    result.metadata["command_line"] = command or "judderlab programme"
    result.metadata["warnings"] = notes
    stream = sys.stderr if as_json else sys.stdout
    if as_json:
        print(json.dumps(result.summary(), indent=2))
    else:
        _print_table(result)
    for n in notes:
        print(terminal_safe(f"warning: {n}"), file=stream)
    if out is not None:  # built beside DIR with the finished chunks carried over, committed whole
        from judderlab.atomic import output_directory

        with output_directory(out, overwrite=True, inputs=inputs, keep=("chunks",), resumable=True) as stage:
            with flags(out="--out"):
                written = result.write(stage, inputs=inputs, engagements_csv=csv_path, worker=worker)
        m = result.metadata

        _done(f"results written to {out} ({len(written)} files; chunks: {m['chunks_computed']} computed, "
              f"{m['chunks_reused']} reused)", as_json)
    if xlsx is not None:
        from judderlab.report.sections import stage_class

        # the stage table holds counts, not verdict words: its judder_prone cells take the
        # report's stage colours (red with judder-prone engagements, amber on a substituted law)
        write_xlsx_summary(xlsx, result.stages_frame(), overwrite=overwrite, verdict_column="judder_prone",
                           verdict_classes=[stage_class(s) for s in result.stage_records()])
        _done(f"stage table written to {xlsx}", as_json)

    prone = [s for s in result.stages if s.judder_prone > 0]
    return _fail_status(fail_on_judder, f"{len(prone)} of {len(result.stages)} stages with judder-prone engagements "
                        f"({sum(s.judder_prone for s in prone):,} of {sum(s.engagements for s in result.stages):,} "
                        "engagements)" if prone else None)


def _print_table(result):
    from rich.console import Console
    from judderlab.safetext import markup_safe as escape
    from rich.table import Table

    from judderlab.numfmt import fixed

    m = result.metadata
    title = (f"{result.material}: {m['programme']} - {m['engagements']:,} engagements, seed {m['seed']}, "
             f"{m['programme_hours']:.0f} h of bench time, {m['seconds_total']:.1f} s ({m['backend']})")
    t = Table(title=escape(title))
    for col in ("stage", "rpm", "plate °C", "n", "R median", "R p05..p95", "P(judder)", "95 % CI"):
        t.add_column(col, justify="left" if col == "stage" else "right")
    for s in result.stages:
        t.add_row(escape(s.stage), f"{s.speed_rpm:g}", fixed(s.plate_median_degC, 0), f"{s.engagements:,}",
                  fixed(s.R_median_Nms, 3, signed=True),
                  f"{fixed(s.R_p05_Nms, 3, signed=True)}..{fixed(s.R_p95_Nms, 3, signed=True)}",
                  f"{fixed(100 * s.share_judder_prone, 1)} %",
                  f"{fixed(100 * s.share_judder_prone_low95, 1)}-{fixed(100 * s.share_judder_prone_high95, 1)} %")
    console = Console()
    if not console.is_terminal:  # a file or pipe: no need to wrap at 80 columns
        console = Console(width=140)
    console.print(t)
    print("R in N*m*s/rad; P(judder): share of engagements with R >= 0.10 N*m*s/rad (judder-prone); per-stage "
          "laws and temperatures in stages.csv (--out)")


def run_launch_mc_command(material_path, condition, law_text, launches, seed, scheduler, workers, chunk_size, out,
                          as_json, temperature=None, *, fail_on_judder=False, command="", vehicle_path=None,
                          preset=None, overwrite=False, max_launches=None, xlsx=None) -> int:
    """Run the launch Monte Carlo for the command line; returns the exit status (errors raise).

    0, or 1 with ``fail_on_judder`` when rated launches lie above the acceptable band
    (Table 2 note 2.5) or launches diverged or could not be rated (never counted as
    acceptable). ``vehicle_path`` / ``preset``: the nominal vehicle and its launch
    scenario, as ``judderlab launch`` resolves them (default: the c180 preset).
    """
    from judderlab.friction.materials import load_material, parse_law
    from judderlab.programme.montecarlo import vehicle_monte_carlo
    from judderlab.progress import progress_callback

    if scheduler is not None and workers is not None:
        raise ModelError("give either --scheduler or --workers, not both", field="--scheduler")
    if (material_path is None) == (law_text is None):
        raise ModelError("give either MATERIAL.toml with --condition, or --law", field="--law")
    inputs = []
    notes = []
    if material_path is not None:
        material = load_material(material_path)
        if (condition is None) == (temperature is None):
            raise ModelError("give either --condition or --temperature to choose the material's law",
                             field="--condition")
        if condition is not None:
            law = material.law(condition)
        else:
            from judderlab.friction.thermal_map import friction_map
            from judderlab.units import to_si

            fmap = friction_map(material)
            law, label, clamped = fmap.law_at(to_si(temperature, "temperature", field="--temperature"))
            condition = f"{label} at {temperature}"
            if clamped:
                lo, hi = fmap.range
                notes.append(f"{temperature} is outside the conditions' range {lo:g} .. {hi:g} degC; the nearest "
                             f"condition's law was used (no extrapolation)")
        inputs.append(Path(material_path))
    else:
        if condition is not None or temperature is not None:
            raise ModelError("--condition and --temperature apply to a material file", field="--condition")
        law = parse_law(law_text, field="--law")
    vehicle, scenario, vehicle_provenance = vehicle_input(vehicle_path, preset)
    if vehicle_path is not None:
        inputs.append(Path(vehicle_path))
    from judderlab.limits import check_launches

    check_launches(launches, limit=max_launches)
    if out is not None:
        from judderlab.atomic import check_output_directory

        out = Path(out)
        check_output_directory(out, overwrite=overwrite, inputs=inputs, resumable=True)
    if xlsx is not None:
        write_xlsx_summary(xlsx, None, overwrite=overwrite, check=True)
    with progress_callback("launch chunks") as progress:
        result = vehicle_monte_carlo(law, launches, vehicle=vehicle, scenario=scenario, seed=seed,
                                     chunk_size=chunk_size, scheduler=scheduler, workers=workers, out=out,
                                     progress=progress)
    result.metadata["command"] = "judderlab launch-mc"
    result.metadata["command_line"] = command or "judderlab launch-mc"
    result.metadata["inputs"] = [{"kind": "vehicle" if vehicle_path is not None and p == Path(vehicle_path)
                                  else "material", "path": str(p), "sha256": sha256_of(p)} for p in inputs]
    result.metadata["vehicle_input"] = {"name": vehicle.name, **vehicle_provenance}
    result.metadata["condition"] = condition
    result.metadata["warnings"] = notes
    summary = result.summary()
    stream = sys.stderr if as_json else sys.stdout
    if as_json:
        print(json.dumps(summary, indent=2))
    else:
        _print_mc_table(result)
    for n in notes:
        print(terminal_safe(f"warning: {n}"), file=stream)
    if out is not None:  # built beside DIR with the finished chunks carried over, committed whole
        with flags(out="--out"):
            written = result.write(out, inputs=inputs)

        _done(f"results written to {out} ({len(written)} files)", as_json)
    if xlsx is not None:
        write_xlsx_summary(xlsx, result.to_frame(), overwrite=overwrite)
        _done(f"launch table written to {xlsx}", as_json)

    band = next(b for b in result.bands if b["note"] == 2.5)  # the top of the acceptable notes 1-2.5
    m = result.metadata
    parts = ([f"{band['above']} of {m['rated']} rated launches above the acceptable band (Table 2 note 2.5, "
              f"{band['max_ms2']:g} m/s^2)"] * bool(band["above"])
             + [f"{m['diverged']} of {m['launches']} launches diverged"] * bool(m["diverged"])
             + [f"{m['unrated']} of {m['launches']} launches unrated"] * bool(m["unrated"]))
    return _fail_status(fail_on_judder, "; ".join(parts) or None)


def _print_mc_table(result):
    from rich.console import Console
    from judderlab.safetext import markup_safe as escape
    from rich.table import Table

    m = result.metadata
    n = m["launches"]
    rows = {r["class"]: r for r in result.shares}
    if not m["rated"]:  # every share above a band is undefined: say why instead of a table of nan
        statuses = ", ".join(f"{k} {status}" for status, k in sorted(m.get("statuses", {}).items()))
        print(f"{m['law']} on {m['vehicle']}: none of the {n} launches was rated "
              f"({statuses or 'no status'}); no share above the Table 2 bands "
              "(each launch's status: --json, or launches.csv with --out)")
        print(f"launches: {n} = 0 rated + {m['diverged']} diverged ({100 * rows['diverged']['share']:.1f} %) + "
              f"{m['unrated']} unrated ({100 * rows['unrated']['share']:.1f} %)")
        return
    t = Table(title=escape(f"{m['law']} on {m['vehicle']}: {n} launches ({m['rated']} rated, {m['diverged']} "
                           f"diverged, {m['unrated']} unrated), seed {m['seed']}, median of the rated "
                           f"{m['amplitude_median_ms2']:.2f} m/s^2"))
    for col in ("Table 2 note", "band [m/s^2]", "launches", "share of all", "above max", "share above (rated)",
                "95 % CI"):
        t.add_column(escape(col), justify="right")
    for b in result.bands:
        r = rows[f"note {b['note']:g}"]
        t.add_row(f"{b['note']:g}", f"{r['min_ms2']:g}-{r['max_ms2']:g}", str(r["launches"]),
                  f"{100 * r['share']:.1f} %", str(b["above"]), f"{100 * b['share_above']:.1f} %",
                  f"{100 * b['low95']:.1f}-{100 * b['high95']:.1f} %")
    for name, why in (("diverged", "did not finish"), ("unrated", "finished, not measurable")):
        t.add_row(escape(name), escape(why), str(rows[name]["launches"]), f"{100 * rows[name]['share']:.1f} %",
                  "", "", "")
    t.add_row("all", "", str(sum(r["launches"] for r in result.shares)), "100.0 %", "", "", "")
    console = Console()
    if not console.is_terminal:  # a file or pipe: no need to wrap at 80 columns
        console = Console(width=140)
    console.print(t)
    v = result.verdicts
    print(f"acceptable {100 * v['acceptable']:.1f} %, borderline {100 * v['borderline']:.1f} %, not acceptable "
          f"{100 * v['not acceptable']:.1f} % of the {m['rated']} rated launches; diverged {m['diverged']}, "
          f"unrated {m['unrated']} of {n} (share above a band counting them as above: share_above_upper, --json)")
