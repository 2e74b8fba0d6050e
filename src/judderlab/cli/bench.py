"""The ``judderlab bench`` command: argument handling, output table, files (imported lazily).

Defaults (no MATERIAL.toml and no --law): the shipped thesis materials F6, F8 and F9
(``judderlab/friction/data/gregori2010_*.toml``), all their conditions, at 500 rpm - the
speed the thesis compares at; pass ``--speed 200rpm --speed 500rpm --speed 800rpm`` for
the full bench programme. The machine damping is escalated 0.033 -> 0.363 N*m*s/rad
unless ``--damping`` fixes it.

``--out DIR`` writes, atomically and never over an input file
(:meth:`judderlab.bench.result.BenchResult.write`, which a notebook calls the same way):

* ``bench_cases.csv`` and ``bench_cases.json`` - one record per case;
* ``traces/NN_<material>_<condition>_<speed>rpm.csv`` - the time traces of the
  engagement R was measured on (angle, speed, clutch torque, normal force, sliding
  speed, mode);
* ``plots/r_factor.png`` (thesis Figs. 63/71) and
  ``plots/engagement_NN_<material>_<condition>_<speed>rpm.png`` (thesis Fig. 51).
"""

from __future__ import annotations

import enum
import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from judderlab.cli._options import (
    Conditions, Damping, FailOnJudder, InputFile, Json, Laws, OutDir, Overwrite, Speeds, Xlsx, write_xlsx_summary,
)
from judderlab.cli._common import _command_line, _done, _fail_status, flags
from judderlab.errors import ModelError
from judderlab.safetext import terminal_safe

__all__ = ["bench", "register", "run_bench_command"]


class Estimator(str, enum.Enum):
    """Damping estimators of the judder bench."""

    fit = "fit"
    log_decrement = "log-decrement"


def bench(
    materials: InputFile(
        list[Path] | None, metavar="[MATERIAL.toml ...]", argument=True, show_default=False, material=True,
        help="Material files (name, provenance, conditions with friction laws). "
             "Default, when neither these nor --law are given: the shipped thesis materials F6, F8, F9.") = None,
    law: Laws('A friction law to run as well, e.g. "linear(mu0=0.5, gradient=-0.003)", '
              '"polynomial(coefficients=[0.45, -0.02, 0.002])"; v in m/s, gradient in s/m. Repeatable.') = None,
    condition: Conditions("Run only these conditions of the materials (e.g. 60C, after-cooling-250C). "
                          "Repeatable; default: all.") = None,
    speed: Speeds("Motor speed with its unit, e.g. 500rpm. Repeatable; default: 500rpm "
                  "(the thesis's comparison speed; the bench programme runs 200, 500 and 800 rpm).") = None,
    damping: Damping("Fix the machine damping [N*m*s/rad] (no escalation) and report whether each "
                     "engagement diverged. Default: escalate 0.033 -> 0.363 in 0.033 steps.") = None,
    estimator: Annotated[Estimator, typer.Option(
        help="Damping estimator R is computed from (both are reported).")] = Estimator.fit,
    as_json: Json("Print one JSON record per case on stdout.") = False,
    out: OutDir("Write per-case CSV/JSON, time traces and plots (thesis Figs. 51, 63/71) to DIR.") = None,
    fail_on_judder: FailOnJudder(
        "Exit with status 1 when a case is not of low judder sensitivity (judder-prone, or not "
        "measurable / diverged at the design limit); outputs are still written.") = False,
    xlsx: Xlsx() = None,
    overwrite: Overwrite("Replace an existing output folder DIR or --xlsx file.") = False,
) -> None:
    """Virtual judder bench: R factor per material, condition and speed, with damping escalation.

    Simulates the ZF Sachs judder bench (thesis §5): clutch slip of 2 s on a torsion bar,
    then a free ring-down; R = -(C_coupled - C_free) from the bar's damping in both
    phases; R < 0.10 Nms means low judder sensitivity. All cases run as one batch.

    \b
    Examples:
      judderlab bench
      judderlab bench --condition 60C --speed 200rpm --speed 500rpm --speed 800rpm
      judderlab bench --law "linear(mu0=0.5, gradient=-0.003)" --damping 0.066 --json
      judderlab bench src/judderlab/friction/data/gregori2010_F8.toml --fail-on-judder --out bench-out
      judderlab bench --xlsx bench.xlsx
    """
    status = run_bench_command(materials, law, condition, speed, damping, as_json, out, estimator=estimator.value,
                               fail_on_judder=fail_on_judder, command=_command_line(), overwrite=overwrite,
                               xlsx=xlsx)
    if status:
        raise typer.Exit(status)


def register(app: typer.Typer) -> None:
    """Add ``bench`` to the judderlab CLI."""
    app.command()(bench)


def run_bench_command(materials, laws, conditions, speeds, damping, as_json, out, estimator="fit", *,
                      fail_on_judder=False, command="", overwrite=False, xlsx=None) -> int:
    """Run the bench for the command line; returns the exit status (errors raise).

    0, or 1 with ``fail_on_judder`` when a case is not of low judder sensitivity
    (judder-prone, or not measurable / diverged at the design limit).
    """
    from judderlab.bench.preset import RPM
    from judderlab.bench.run import BenchCase, cases_from_materials, run_bench
    from judderlab.friction.materials import load_material, parse_law, shipped_materials
    from judderlab.units import to_si

    materials = list(materials or [])
    laws = list(laws or [])
    speed_values = [_speed(s, to_si) for s in speeds] if speeds else [500.0 * RPM]
    fixed = None if damping is None else to_si(damping, "rotational_damping", field="--damping")
    if fixed is not None and fixed < 0:
        raise ModelError(f"expected a machine damping >= 0 N*m*s/rad, got {damping!r}", field="--damping")
    inputs = [Path(p) for p in materials]
    if out is not None:  # refused before any work: a file, an input inside, an existing run without --overwrite
        from judderlab.atomic import check_output_directory

        check_output_directory(out, overwrite=overwrite, inputs=inputs)
    if xlsx is not None:
        write_xlsx_summary(xlsx, None, overwrite=overwrite, check=True)

    if materials:
        mats = [load_material(p) for p in materials]
    elif not laws:
        mats = shipped_materials()
    else:
        mats = []
    with flags(conditions="--condition"):
        cases = cases_from_materials(mats, conditions=conditions or None, speeds=speed_values) if mats else []
    if conditions and not mats:
        raise ModelError("--condition selects conditions of material files; none given", field="--condition")
    for k, text in enumerate(laws):
        law = parse_law(text, field="--law")
        for w in speed_values:
            cases.append(BenchCase("law" if len(laws) == 1 else f"law{k + 1}", text.strip(), law, w))
    if not cases:
        raise ModelError("nothing to run: no case selected")

    from judderlab.progress import progress_callback

    files = {f"{m.name}.{c.name}": (m.file, f"conditions.{c.name}", "") for m in mats if m.file for c in m.conditions}
    files.update({f"{c.material}.{c.condition}": (None, "--law", f"{c.condition}: ") for c in cases
                  if c.material.startswith("law") and c.condition in [t.strip() for t in laws]})
    from judderlab._figure import PlotWorker

    # the plots' process imports matplotlib on the other core while the engagements run
    with PlotWorker(start=out is not None) as worker:
        with progress_callback("simulating engagements") as progress:
            try:
                # the time traces only for the run folder's trace files and plots (without --out
                # the generic kernel, loaded for the traces' re-run, is not needed at all)
                result = run_bench(cases, damping=fixed, estimator=estimator, progress=progress, traces=out is not None)
            except ModelError as exc:
                if exc.file is None and exc.field in files:  # a material's law: name its file and condition
                    file, field, prefix = files[exc.field]
                    raise ModelError(prefix + exc.message, file=file, field=field) from None
                raise
        omitted = [(m.name, name, reason) for m in mats for name, reason in m.omitted
                   if not conditions or name in conditions]

        if as_json:
            print(json.dumps(result.to_records(), indent=2))
            _report_omitted(omitted, sys.stderr)
        else:
            _print_table(result, fixed)
            _report_omitted(omitted, sys.stdout)
        if out is not None:  # the folder is built beside DIR and replaces it whole
            from judderlab.bench.result import bench_run_info

            info = bench_run_info([m.name for m in mats], material_files=materials, laws=laws, conditions=conditions,
                                  speeds=speed_values, damping=fixed, estimator=estimator, command_line=command)
            with flags(out="--out"):
                written = result.write(out, run_info=info, inputs=inputs, overwrite=overwrite,
                                       worker=worker)

            _done(f"results written to {out} ({len(written)} files)", as_json)
        if xlsx is not None:
            write_xlsx_summary(xlsx, result.to_frame(), overwrite=overwrite)
            _done(f"summary written to {xlsx}", as_json)
    from judderlab.bench.r_factor import VERDICT_LOW, VERDICT_PRONE

    prone = sum(c.verdict == VERDICT_PRONE for c in result.cases)
    other = sum(c.verdict != VERDICT_PRONE and (c.verdict != VERDICT_LOW or c.diverged) for c in result.cases)
    n = len(result.cases)
    parts = ([f"{prone} of {n} cases judder-prone"] * bool(prone)
             + [f"{other} of {n} cases not measurable or diverged"] * bool(other))
    return _fail_status(fail_on_judder, "; ".join(parts) or None)


def _speed(text, to_si):
    value = str(text).strip()
    try:
        float(value)
    except ValueError:
        w = to_si(value, "angular_velocity", field="--speed")
        if not w > 0:
            raise ModelError(f"expected a motor speed > 0, e.g. '500rpm', got {text!r}", field="--speed") from None
        return w
    raise ModelError(f"give the motor speed with its unit, e.g. '500rpm', got {text!r}", field="--speed")


def _fmt(x, digits=4):
    """A table cell: ``digits`` decimals, at most 4 significant digits, no -0 (judderlab.numfmt)."""
    from judderlab.numfmt import fixed

    return fixed(x, digits)


def _print_table(result, fixed):
    from rich.console import Console
    from judderlab.safetext import markup_safe as escape
    from rich.table import Table

    title = ("virtual judder bench, machine damping fixed at "
             f"{fixed:.3f} N*m*s/rad" if fixed is not None else
             "virtual judder bench, machine damping escalated 0.033 -> 0.363 N*m*s/rad")
    table = Table(title=escape(title))
    for name, justify in (("material", "left"), ("condition", "left"), ("speed [rpm]", "right"),
                          ("R [Nms]", "right"), ("R_lin [Nms]", "right"), ("damping [Nms]", "right"),
                          ("escalations", "right"), ("verdict", "left")):
        table.add_column(name, justify=justify, no_wrap=name in ("condition", "verdict"))
    notes = []
    for c in result.cases:
        text = c.verdict + (" (marginal)" if c.marginal else "")
        if fixed is not None:
            text += ", diverged" if c.diverged else ", converged"
        if c.flag or c.note:
            notes.append(f"{c.material} {c.condition} {c.speed_rpm:g} rpm: " + "; ".join(x for x in (c.flag, c.note) if x))
            text += " *"
        table.add_row(escape(c.material), escape(c.condition), f"{c.speed_rpm:g}", _fmt(c.R), _fmt(c.R_lin),
                      f"{c.damping:.3f}", str(c.escalations), escape(text))
    console = Console()
    if not console.is_terminal:  # piped or captured: do not squeeze the table into 80 columns
        console = Console(width=160)
    console.print(table)
    how = "least-squares fit" if result.metadata.get("estimator") == "fit" else "log decrement"
    console.print(escape(f"R = -(C_coupled - C_free) (thesis Eq. 5.8, {how}); R < 0.10 Nms: low judder "
                         "sensitivity; (marginal): 0.05 <= R < 0.10 Nms, the damping range of vehicle drivelines."),
                  soft_wrap=True)
    for n in notes:
        console.print(escape("* " + n), soft_wrap=True)


def _report_omitted(omitted, stream):
    for material, name, reason in omitted:
        print(terminal_safe(f"not simulated: {material} {name}: {reason}"), file=stream)
