"""``judderlab simulate``: a model file through the drivetrain engine to a CSV time history."""

from __future__ import annotations

import enum
import json
from pathlib import Path
from typing import Annotated

import typer

from judderlab.cli._options import InputFile, Json, Overwrite
from judderlab.cli._common import _done, _json_default, _print_summary_table, _same_file

__all__ = ["register", "simulate"]


class Solver(str, enum.Enum):
    """Integrators offered by the drivetrain engine."""

    reference = "reference"
    batch = "batch"


def simulate(
    model: InputFile(
        Path, metavar="MODEL.toml", argument=True,
        help="Model file describing the network, its inputs and the run length."),
    out: Annotated[Path, typer.Option(
        "--out", "-o", metavar="RESULT.csv",
        help="Where to write the time history (CSV, one column per quantity; a .mat suffix writes "
             "a MATLAB v5 MAT-file with the same columns and a units struct).")],
    solver: Annotated[Solver, typer.Option(
        help="reference: adaptive, event-located integrator; "
             "batch: fixed-step compiled kernel.")] = Solver.reference,
    as_json: Json("Print the summary as JSON on stdout.") = False,
    overwrite: Overwrite("Replace an existing RESULT.csv.") = False,
    max_work: Annotated[float | None, typer.Option(
        "--max-work", metavar="N", show_default=False,
        help="Raise the limit on the estimated work (state-steps) and output samples of the run.")] = None,
    keep_failed: Annotated[bool, typer.Option(
        "--keep-failed",
        help="Write RESULT.csv up to where the run stopped even when it did not reach its end "
             "(status not ok); by default such a run writes no result file.")] = False,
) -> None:
    """Simulate a model file and write its time history to CSV.

    A run that stops before its end time (status diverged, tie-up, too-many-events or
    failed) prints its summary with the reason, writes no result file unless
    --keep-failed is given, and exits with status 4 (1 means judder found).

    \b
    Example:
      judderlab simulate examples/wear_dyno_engagement.toml --out result.csv --json
    """
    if _same_file(model, out):
        raise typer.BadParameter(
            f"{out} is the model file; judderlab never overwrites an input",
            param_hint="'--out'")

    from judderlab.atomic import check_output_target

    check_output_target(out, overwrite=overwrite)  # before the work: a device, folder or existing file
    from judderlab.drivetrain.modelfile import load_model
    from judderlab.drivetrain.simulate import simulate as run_simulation
    from judderlab.limits import check_simulation

    loaded = load_model(model)
    check_simulation(loaded.network, t_end=loaded.t_end, output_interval=loaded.output_interval,
                     solver=solver.value, limit=max_work, file=model)
    result = run_simulation(loaded.network, t_end=loaded.t_end,
                            output_interval=loaded.output_interval, solver=solver.value, max_work=max_work)
    # the inputs that made the result travel with it (CSV header line and summary)
    from judderlab.provenance import sha256_of

    result.metadata["model_file"] = str(model)
    result.metadata["model_sha256"] = sha256_of(model)
    summary = result.summary()
    finished = summary.get("status", "ok") == "ok"
    if finished or keep_failed:
        out.parent.mkdir(parents=True, exist_ok=True)  # only now: a refused run leaves no folder either
        if out.suffix.lower() == ".mat":  # MATLAB v5: the CSV's columns, SI units in a units struct
            result.write_mat(out)
        else:
            result.write_csv(out)

    if as_json:
        typer.echo(json.dumps(summary, indent=2, default=_json_default))
    else:
        _print_summary_table(summary, title=f"{model.name} ({solver.value} solver)")
    if finished or keep_failed:
        _done(f"result written to {out}", as_json)  # with --json on stderr: stdout stays pure JSON
    if not finished:  # the run stopped early: status 4 (docs/cli.md), the reason on stderr
        typer.echo(f"error: the run stopped early ({summary['status']}): {summary.get('message', '')}"
                   + ("" if keep_failed else f"; no result written to {out} (--keep-failed writes it)"), err=True)
        from judderlab.cli import EXIT_STOPPED

        raise typer.Exit(code=EXIT_STOPPED)


def register(app: typer.Typer) -> None:
    """Add ``simulate`` to the judderlab CLI."""
    app.command()(simulate)
