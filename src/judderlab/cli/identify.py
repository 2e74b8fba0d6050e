"""``judderlab identify`` and ``judderlab dyno-synth``: arguments, table and files; the
pipelines are :func:`judderlab.identify.pipeline.identify_records` and
:func:`judderlab.identify.pipeline.synthesize_material_record`."""

from __future__ import annotations

import enum
import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from judderlab.cli._options import Conditions, InputFile, Json, Overwrite
from judderlab.cli._common import _done, _same_file
from judderlab.errors import ModelError
from judderlab.safetext import terminal_safe

__all__ = ["dyno_synth", "identify", "register"]


class FitModel(str, enum.Enum):
    """Friction-law model of ``identify``."""

    auto = "auto"
    linear = "linear"
    polynomial = "polynomial"


def identify(
    records: InputFile(
        list[Path], metavar="RECORD ...", argument=True,
        help="Wear-dynamometer records (.csv, .tdms, .mf4, .mat): time, motor and disc speed, torque; "
             "normal force, temperature and a condition label if recorded."),
    out: Annotated[Path, typer.Option(
        "--out", "-o", metavar="MATERIAL.toml",
        help="Material file to write (the format `judderlab bench` reads), with provenance.")],
    channel_map: InputFile(
        Path | None, "--channel-map", metavar="MAP.toml", show_default=False,
        help="Native channel names and units, facing geometry, grouping targets (see docs/identify.md).") = None,
    model: Annotated[FitModel, typer.Option(
        help="auto: linear unless the F-test (5 %) finds curvature; or impose linear / polynomial.")]
        = FitModel.auto,
    name: Annotated[str | None, typer.Option(
        "--name", metavar="NAME", show_default=False, help="Material name (default: the file stem).")] = None,
    seed: Annotated[int, typer.Option(min=0, help="Seed of the bootstrap over engagements.")] = 0,
    overwrite: Overwrite("Replace an existing MATERIAL.toml.") = False,
    as_json: Json("Print one JSON record per condition on stdout.") = False,
) -> None:
    """Identify mu(v) per condition from dynamometer records and write a material file.

    Engagements are segmented (closing to lock-up), grouped by condition label or by
    temperature band (60/150/250 °C ± 15 K, after-cooling phases), fitted by pooled least
    squares with a 95 % bootstrap interval over engagements.

    \b
    Examples:
      judderlab identify F8.tdms --out F8_identified.toml
      judderlab dyno-synth --material src/judderlab/friction/data/gregori2010_F8.toml -n 10 --out F8.tdms && judderlab identify F8.tdms --out F8_identified.toml
      judderlab identify day1.csv day2.csv --channel-map kdk24.toml --out F9.toml --json
    """
    run_identify_command(records, out, channel_map, as_json, name=name, model=model.value, seed=seed,
                         overwrite=overwrite)


def dyno_synth(
    material: InputFile(
        Path, "--material", metavar="M.toml", material=True,
        help="Material file whose laws the engagements follow."),
    engagements: Annotated[int, typer.Option(
        "--engagements", "-n", metavar="N", min=1, help="Engagements per condition.")],
    out: Annotated[Path, typer.Option(
        "--out", "-o", metavar="FILE.{csv,mf4,tdms,mat}", help="Record to write (format from the suffix).")],
    condition: Conditions("Only these conditions (repeatable); default: every condition of the material.") = None,
    seed: Annotated[int, typer.Option(min=0, help="Seed of all scatter and noise.")] = 0,
    overwrite: Overwrite("Replace an existing record file.") = False,
    as_json: Json("Print the summary as JSON.") = False,
) -> None:
    """Synthesise a KDK24 wear-dynamometer record from a material's friction laws.

    N engagements per condition (2.0 kg*m^2, 1500 rpm, 1800 ± 200 N, 50 Hz) with 2 %
    torque noise, 0.1 rpm speed quantisation, clamp-load scatter and temperature drift;
    the condition label is written as a channel.

    \b
    Examples:
      judderlab dyno-synth --material src/judderlab/friction/data/gregori2010_F8.toml --engagements 10 --out F8.tdms
      judderlab dyno-synth --material M.toml --condition 60C --engagements 100 --out run.csv --seed 3
    """
    run_dyno_synth_command(material, condition, engagements, out, seed, overwrite=overwrite, as_json=as_json)


def register(app: typer.Typer) -> None:
    """Add ``identify`` and ``dyno-synth`` to the judderlab CLI."""
    app.command()(identify)
    app.command("dyno-synth")(dyno_synth)


def _refuse_repeated_records(records) -> None:
    """ModelError when a record is given twice (the same file, or another file of the same bytes):
    its engagements would be counted twice and the intervals come out too narrow."""
    from judderlab.inputfile import check_input_file
    from judderlab.provenance import sha256_of

    seen: dict = {}
    for r in records:
        check_input_file(r, "record", kind="record")
        digest = sha256_of(r)
        if digest in seen:
            first = seen[digest]
            how = "the same file" if _resolved(first) == _resolved(r) else "a file of the same content"
            raise ModelError(f"the record {r} is {how} as {first}: its engagements would be counted twice; "
                             "give each record once", field="RECORD")
        seen[digest] = r


def _resolved(p):
    try:
        return Path(p).resolve()
    except (OSError, RuntimeError):
        return Path(p)


def _check_output(out: Path, inputs, overwrite: bool) -> None:
    from judderlab.atomic import check_output_target

    for p in inputs:
        if p is not None and Path(p).exists() and _same_file(Path(p), out):
            raise ModelError(f"{out} is an input file; judderlab never overwrites an input", field="--out")
    check_output_target(out, overwrite=True, field="--out")  # a directory, device or FIFO: before the run
    if out.exists() and not overwrite:
        raise ModelError(f"{out} exists; pass --overwrite to replace it", field="--out")


def run_identify_command(records, out, channel_map=None, as_json=False, *, name=None, model="auto",
                         seed=0, overwrite=False) -> int:
    """``judderlab identify``: identify, write the material file, print the summary."""
    from judderlab.identify.pipeline import (
        IdentifyOptions, identify_records, load_channel_map, report_paths, write_reports,
    )

    out = Path(out)
    records = [Path(r) for r in records]
    if not records:
        raise ModelError("no record given", field="RECORD")
    if out.suffix.lower() != ".toml":
        raise ModelError(f"the material file must end in .toml, got {out.name!r}", field="--out")
    _refuse_repeated_records(records)
    _check_output(out, [*records, channel_map], overwrite)
    reports = report_paths(out, records)
    for extra in [*reports["csv"], reports["plot"]]:
        _check_output(extra, [*records, channel_map], overwrite)
    if model not in ("auto", "linear", "polynomial"):
        raise ModelError(f"expected auto, linear or polynomial, got {model!r}", field="--model")
    overrides = {"model": model, "seed": seed}
    options = load_channel_map(channel_map, **overrides) if channel_map else IdentifyOptions(**overrides)
    from judderlab._figure import PlotWorker
    from judderlab.friction.materials import material_to_toml
    from judderlab.progress import progress_callback

    with PlotWorker() as worker:  # imports matplotlib while the records are identified
        with progress_callback("identify: records, then bootstrap per condition") as progress:
            result = identify_records(records, options, progress=progress)
        text = material_to_toml(result.material(name or out.stem), result.provenance(),
                                header="Written by `judderlab identify` from wear-dynamometer records; see "
                                       "[provenance].")
        # the material file, tables and plot as one: all written, or none and every file as it was
        written = write_reports(result, out, records, overwrite=overwrite, extra=[(out, text)], worker=worker)
    if as_json:
        print(json.dumps(result.to_records(), indent=2))
    else:
        _print_table(result)
    for msg in result.skipped:
        print(terminal_safe(f"note: {msg}"), file=sys.stderr)
    _done(f"material written to {out}", as_json)
    _done(f"per-engagement table and mu(v) plot written to {', '.join(str(w) for w in written)}", as_json)
    return 0


def _print_table(result) -> None:
    from rich.console import Console
    from judderlab.safetext import markup_safe as escape
    from rich.table import Table

    table = Table(title="identified friction laws (95 % intervals: bootstrap over engagements)")
    # headings in the glossary's word (gradient); the JSON keys keep their names (slope, slope_ci95, local_slope)
    for col in ("condition", "n", "model", "mu0 [-]", "gradient [s/m]", "gradient 95 % CI [s/m]", "R2",
                "local gradient at v_op [s/m]", "flags"):
        table.add_column(escape(col))
    for c in result.conditions:
        u = c.uncertainty
        flags = ", ".join(k for k in ("cjme_critical", "local_slope_negative") if getattr(u, k))
        table.add_row(escape(c.name), str(u.n_engagements), u.model, f"{u.mu0:.4f}", f"{u.slope:+.5f}",
                      f"[{u.slope_ci95[0]:+.5f}, {u.slope_ci95[1]:+.5f}]", f"{u.r2:.3f}",
                      f"{u.local_slope:+.5f}", flags)
    console = Console()
    if not console.is_terminal:  # piped or captured: do not squeeze the table into 80 columns
        console = Console(width=160)
    console.print(table)


def run_dyno_synth_command(material_path, conditions, n_engagements, out, seed=0, *, overwrite=False,
                           as_json=False) -> int:
    """``judderlab dyno-synth``: synthesise and write the record."""
    from judderlab.identify.pipeline import synthesize_material_record
    from judderlab.friction.materials import describe_law, load_material
    from judderlab.io import format_of, write

    out = Path(out)
    try:
        format_of(out)
    except ValueError:
        raise ModelError(f"unknown record format {out.suffix!r}; expected .csv, .mf4 or .tdms",
                         field="--out") from None
    if n_engagements is None or n_engagements < 1:
        raise ModelError(f"expected at least 1 engagement per condition, got {n_engagements!r}",
                         field="--engagements")
    _check_output(out, [Path(material_path)], overwrite)
    material = load_material(material_path)
    for c in conditions or ():
        material.condition(c)  # ModelError naming the known ones
    from judderlab.progress import progress_callback

    with progress_callback("dyno-synth: conditions") as progress:
        record, truths = synthesize_material_record(material, conditions, n_engagements, seed=seed,
                                                    progress=progress)
    try:
        write(out, record, overwrite=True)
    except ImportError as exc:
        raise ModelError(f"{exc}", field="--out") from None
    summary = {"file": str(out), "material": material.name, "seed": seed, "n_samples": len(record),
               "duration": float(record.time[-1]),
               "conditions": {n: {"n_engagements": len(r.truth),
                                  "law": describe_law(material.condition(n).law)} for n, r in truths.items()}}
    if as_json:
        print(json.dumps(summary, indent=2))
    else:
        for n, s in summary["conditions"].items():
            print(terminal_safe(f"{n}: {s['n_engagements']} engagements, {s['law']}"))
    _done(f"record written to {out} ({len(record)} samples, {summary['duration']:.0f} s)", as_json)
    return 0
