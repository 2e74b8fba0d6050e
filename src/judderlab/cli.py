"""Command line: ``judderlab <subcommand>``.

Thin on purpose: each subcommand parses its arguments, calls the library and prints.
Nothing heavy (numpy, scipy, numba, matplotlib, pint) is imported at module level, so
``judderlab --help`` is instant; subcommands import what they need when they run.

Exit status: 0 success, 2 for a usage error or any :class:`JudderlabError` (bad model
file, unit, input file, failed simulation).  Anything else is a bug and shows a traceback.
"""

from __future__ import annotations

import enum
import json
import os
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Annotated, Any

import typer

from judderlab import __version__
from judderlab.errors import JudderlabError

# click's exception module, whether typer runs on click or on its vendored copy of it.
_click_exceptions = sys.modules[typer.BadParameter.__module__]

_HELP = """\
Predict clutch judder from friction laws.

judderlab models a driveline as rotating inertias joined by shafts, dampers, gears and
friction clutches, integrates it through the stick, slip and free modes of the clutches,
and judges from the friction law mu(v) of a lining whether an engagement will judder,
following Gregori (2010, MSc thesis, FEI / ZF Sachs). This release contains the
drivetrain engine (`simulate`) and the virtual judder bench (`bench`); friction
identification, the vehicle driveline, measured-launch analysis and reports are under
way.

\b
Examples:
  judderlab simulate examples/wear_dyno_engagement.toml --out result.csv
  judderlab simulate examples/wear_dyno_engagement.toml --out result.csv --json
  judderlab simulate MODEL.toml --out result.csv --solver batch
  judderlab bench --json
  judderlab bench my_facing.toml --speed 200rpm --speed 500rpm --speed 800rpm --out bench-out
  judderlab --version
"""

app = typer.Typer(
    name="judderlab",
    help=_HELP,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


class Solver(str, enum.Enum):
    """Integrators offered by the drivetrain engine."""

    reference = "reference"
    batch = "batch"


def _print_version(value: bool) -> None:
    if value:
        typer.echo(f"judderlab {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option(
        "--version", is_eager=True, callback=_print_version,
        help="Print the version and exit.")] = False,
) -> None:
    """Options common to all subcommands."""


@app.command()
def simulate(
    model: Annotated[Path, typer.Argument(
        metavar="MODEL.toml", exists=True, dir_okay=False, readable=True,
        help="Model file describing the network, its inputs and the run length.")],
    out: Annotated[Path, typer.Option(
        "--out", "-o", metavar="RESULT.csv",
        help="Where to write the time history (CSV, one column per quantity).")],
    solver: Annotated[Solver, typer.Option(
        help="reference: adaptive, event-located integrator; "
             "batch: fixed-step compiled kernel.")] = Solver.reference,
    as_json: Annotated[bool, typer.Option(
        "--json", help="Print the summary as JSON on stdout.")] = False,
) -> None:
    """Simulate a model file and write its time history to CSV.

    \b
    Example:
      judderlab simulate examples/wear_dyno_engagement.toml --out result.csv --json
    """
    if _same_file(model, out):
        raise typer.BadParameter(
            f"{out} is the model file; judderlab never overwrites an input",
            param_hint="'--out'")

    from judderlab.drivetrain.modelfile import load_model
    from judderlab.drivetrain.simulate import simulate as run_simulation

    loaded = load_model(model)
    result = run_simulation(loaded.network, t_end=loaded.t_end,
                            output_interval=loaded.output_interval, solver=solver.value)
    # the inputs that made the result travel with it (CSV header line and summary)
    import hashlib

    result.metadata["model_file"] = str(model)
    result.metadata["model_sha256"] = hashlib.sha256(model.read_bytes()).hexdigest()
    out.parent.mkdir(parents=True, exist_ok=True)
    result.write_csv(out)
    summary = result.summary()

    if as_json:
        typer.echo(json.dumps(summary, indent=2, default=_json_default))
        typer.echo(f"result written to {out}", err=True)  # keep stdout pure JSON
    else:
        _print_summary_table(summary, title=f"{model.name} ({solver.value} solver)")
        typer.echo(f"result written to {out}")


class Estimator(str, enum.Enum):
    """Damping estimators of the judder bench."""

    fit = "fit"
    log_decrement = "log-decrement"


@app.command()
def bench(
    materials: Annotated[list[Path] | None, typer.Argument(
        metavar="[MATERIAL.toml ...]", exists=True, dir_okay=False, readable=True, show_default=False,
        help="Material files (name, provenance, conditions with friction laws). "
             "Default, when neither these nor --law are given: the shipped thesis materials F6, F8, F9.")] = None,
    law: Annotated[list[str] | None, typer.Option(
        "--law", metavar="LAW", show_default=False,
        help='A friction law to run as well, e.g. "linear(mu0=0.5, slope=-0.003)", '
             '"polynomial(coefficients=[0.45, -0.02, 0.002])"; v in m/s, slope in s/m. Repeatable.')] = None,
    condition: Annotated[list[str] | None, typer.Option(
        "--condition", metavar="NAME", show_default=False,
        help="Run only these conditions of the materials (e.g. 60C, after-cooling-250C). "
             "Repeatable; default: all.")] = None,
    speed: Annotated[list[str] | None, typer.Option(
        "--speed", metavar="SPEED", show_default=False,
        help="Motor speed with its unit, e.g. 500rpm. Repeatable; default: 500rpm "
             "(the thesis's comparison speed; the bench programme runs 200, 500 and 800 rpm).")] = None,
    damping: Annotated[str | None, typer.Option(
        "--damping", metavar="C", show_default=False,
        help="Fix the machine damping [N*m*s/rad] (no escalation) and report whether each "
             "engagement diverged. Default: escalate 0.033 -> 0.363 in 0.033 steps.")] = None,
    estimator: Annotated[Estimator, typer.Option(
        help="Damping estimator R is computed from (both are reported).")] = Estimator.fit,
    as_json: Annotated[bool, typer.Option(
        "--json", help="Print one JSON record per case on stdout.")] = False,
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", metavar="DIR", show_default=False,
        help="Write per-case CSV/JSON, time traces and plots (thesis Figs. 51, 63/71) to DIR.")] = None,
) -> None:
    """Virtual judder bench: R factor per material, condition and speed, with damping escalation.

    Simulates the ZF Sachs judder bench (thesis §5): clutch slip of 2 s on a torsion bar,
    then a free ring-down; R = -(C_coupled - C_free) from the bar's damping in both
    phases; R < 0.10 Nms means low judder sensitivity. All cases run as one batch.

    \b
    Examples:
      judderlab bench
      judderlab bench --condition 60C --speed 200rpm --speed 500rpm --speed 800rpm
      judderlab bench --law "linear(mu0=0.5, slope=-0.003)" --damping 0.066 --json
      judderlab bench my_facing.toml --out bench-out
    """
    from judderlab.bench.cli_impl import run_bench_command

    run_bench_command(materials, law, condition, speed, damping, as_json, out, estimator=estimator.value)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI in-process and return the exit status (the console-script entry)."""
    command = typer.main.get_command(app)
    try:
        status = command.main(args=None if argv is None else list(argv),
                              prog_name="judderlab", standalone_mode=False)
    except JudderlabError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except _click_exceptions.ClickException as exc:  # usage errors have exit_code 2
        exc.show()
        return exc.exit_code
    except typer.Abort:
        print("aborted", file=sys.stderr)
        return 1
    return status if isinstance(status, int) else 0


def _same_file(a: Path, b: Path) -> bool:
    if a.resolve() == b.resolve():
        return True
    try:
        return os.path.samefile(a, b)  # hard links
    except OSError:
        return False


def _json_default(value: Any) -> Any:
    """Serialise numpy scalars and arrays that slip into a summary."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} in the summary is not JSON-serialisable")


def _summary_rows(value: Any, key: str = "") -> Iterator[tuple[str, str]]:
    """Flatten a nested summary into (dotted key, text) rows."""
    if isinstance(value, dict):
        for name, item in value.items():
            yield from _summary_rows(item, f"{key}.{name}" if key else str(name))
    elif isinstance(value, (list, tuple)):
        if len(value) <= 6 and not any(isinstance(v, (dict, list, tuple)) for v in value):
            yield key, ", ".join(_format_scalar(v) for v in value)
        else:
            yield key, f"{len(value)} entries (see --json)"
    else:
        yield key, _format_scalar(value)


def _format_scalar(value: Any) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def _print_summary_table(summary: dict, title: str) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    table = Table(title=escape(title))
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for key, text in _summary_rows(summary):
        table.add_row(escape(key), escape(text))
    Console().print(table)
