"""Command line: ``judderlab <subcommand>``.

Thin on purpose: each subcommand parses its arguments, calls the library and prints.
Nothing heavy (numpy, scipy, numba, matplotlib, pint) is imported at module level, so
``judderlab --help`` is instant; subcommands import what they need when they run.

Exit status (docs/cli.md): 0 success; 1 judder found under --fail-on-judder; 2 a usage
error, any :class:`JudderlabError` (bad model file, unit, input file, failed simulation,
refused output) or an operating-system failure (read-only folder, full disk); 3 an
internal error (a bug: a one-line message and where to report it; the traceback with
``--debug`` or ``JUDDERLAB_DEBUG=1``); 130 interrupted (Ctrl-C).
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
from judderlab.errors import JudderlabError, ModelError

# click's exception module, whether typer runs on click or on its vendored copy of it.
_click_exceptions = sys.modules[typer.BadParameter.__module__]

_HELP = """\
Predict clutch judder from friction laws.

judderlab models a driveline as rotating inertias joined by shafts, dampers, gears and
friction clutches, integrates it through the stick, slip and free modes of the clutches,
and judges from the friction law mu(v) of a lining whether an engagement will judder,
following Gregori (2010, MSc thesis, FEI / ZF Sachs): friction identification from
wear-dynamometer records (`dyno-synth`, `identify`), the virtual judder bench (`bench`,
`programme`), the vehicle launch (`launch`, `modes`, `launch-mc`), measured launches
(`vehicle-synth`, `rate`), stability analysis (`stability`, `map`, `pca`) and the HTML report
(`report`), all on one drivetrain engine (`simulate`).

Exit status: 0 finished; 1 finished, but --fail-on-judder was given and a result is
judder-prone or failed; 2 bad input or environment (the message names the file, field or
channel; a read-only folder, a full disk); 3 internal error (a bug: please report it;
--debug or JUDDERLAB_DEBUG=1 shows the traceback); 130 interrupted.

\b
Examples:
  judderlab simulate examples/wear_dyno_engagement.toml --out result.csv --json
  judderlab dyno-synth --material src/judderlab/friction/data/gregori2010_F8.toml --engagements 10 --out F8.tdms
  judderlab identify F8.tdms --out F8_identified.toml --json
  judderlab bench F8_identified.toml --speed 200rpm --speed 500rpm --speed 800rpm --out bench-out
  judderlab programme F8_identified.toml --engagements 6000 --out programme-out
  judderlab launch --preset c180 --law "linear(mu0=0.43, slope=-0.0015)" --out launch-out
  judderlab modes --preset c180 --json
  judderlab vehicle-synth --launches 30 --out campaign.tdms
  judderlab rate campaign.tdms --out rate-out
  judderlab stability --preset bench --law "linear(mu0=0.5, slope=-0.003)" --json
  judderlab map --preset bench --x damping=0.01:0.4:50 --y slope=-0.02:0.02:50 --out map-out
  judderlab report bench-out launch-out rate-out --out report-out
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
    ctx: typer.Context,
    version: Annotated[bool, typer.Option(
        "--version", is_eager=True, callback=_print_version,
        help="Print the version and exit.")] = False,
    quiet: Annotated[bool, typer.Option(
        "--quiet", "-q", help="No progress bars or informational messages on stderr (errors still show).")]
        = False,
    debug: Annotated[bool, typer.Option(
        "--debug", help="On an internal error (exit status 3) print the whole traceback.")] = False,
) -> None:
    """Options common to all subcommands."""
    from judderlab.progress import set_quiet

    _DEBUG[0] = debug
    ctx.call_on_close(lambda: _DEBUG.__setitem__(0, False))

    set_quiet(quiet)
    ctx.call_on_close(lambda: set_quiet(False))  # in-process callers (tests) start afresh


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
    overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an existing RESULT.csv.")] = False,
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
    --keep-failed is given, and exits with status 1.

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
                            output_interval=loaded.output_interval, solver=solver.value)
    # the inputs that made the result travel with it (CSV header line and summary)
    from judderlab.provenance import sha256_of

    result.metadata["model_file"] = str(model)
    result.metadata["model_sha256"] = sha256_of(model)
    summary = result.summary()
    finished = summary.get("status", "ok") == "ok"
    if finished or keep_failed:
        out.parent.mkdir(parents=True, exist_ok=True)  # only now: a refused run leaves no folder either
        result.write_csv(out)

    if as_json:
        typer.echo(json.dumps(summary, indent=2, default=_json_default))
    else:
        _print_summary_table(summary, title=f"{model.name} ({solver.value} solver)")
    if finished or keep_failed:
        _done(f"result written to {out}", as_json)  # with --json on stderr: stdout stays pure JSON
    if not finished:  # the run stopped early: status 1, the reason on stderr
        typer.echo(f"error: the run stopped early ({summary['status']}): {summary.get('message', '')}"
                   + ("" if keep_failed else f"; no result written to {out} (--keep-failed writes it)"), err=True)
        raise typer.Exit(code=1)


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
    fail_on_judder: Annotated[bool, typer.Option(
        "--fail-on-judder",
        help="Exit with status 1 when a case is not of low judder sensitivity (judder-prone, or not "
             "measurable / diverged at the design limit); outputs are still written.")] = False,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an existing output folder DIR.")] = False,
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
      judderlab bench src/judderlab/friction/data/gregori2010_F8.toml --fail-on-judder --out bench-out
    """
    from judderlab.bench.cli_impl import run_bench_command

    status = run_bench_command(materials, law, condition, speed, damping, as_json, out, estimator=estimator.value,
                               fail_on_judder=fail_on_judder, command=_command_line(), overwrite=overwrite)
    if status:
        raise typer.Exit(status)


class FitModel(str, enum.Enum):
    """Friction-law model of ``identify``."""

    auto = "auto"
    linear = "linear"
    polynomial = "polynomial"


@app.command()
def identify(
    records: Annotated[list[Path], typer.Argument(
        metavar="RECORD ...", exists=True, dir_okay=False, readable=True,
        help="Wear-dynamometer records (.csv, .tdms, .mf4): time, motor and disc speed, torque; "
             "normal force, temperature and a condition label if recorded.")],
    out: Annotated[Path, typer.Option(
        "--out", "-o", metavar="MATERIAL.toml",
        help="Material file to write (the format `judderlab bench` reads), with provenance.")],
    channel_map: Annotated[Path | None, typer.Option(
        "--channel-map", metavar="MAP.toml", exists=True, dir_okay=False, readable=True, show_default=False,
        help="Native channel names and units, facing geometry, grouping targets (see docs/identify.md).")] = None,
    model: Annotated[FitModel, typer.Option(
        help="auto: linear unless the F-test (5 %) finds curvature; or impose linear / polynomial.")]
        = FitModel.auto,
    name: Annotated[str | None, typer.Option(
        "--name", metavar="NAME", show_default=False, help="Material name (default: the file stem).")] = None,
    seed: Annotated[int, typer.Option(min=0, help="Seed of the bootstrap over engagements.")] = 0,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an existing MATERIAL.toml.")] = False,
    as_json: Annotated[bool, typer.Option(
        "--json", help="Print one JSON record per condition on stdout.")] = False,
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
    from judderlab.identify.cli_impl import run_identify_command

    run_identify_command(records, out, channel_map, as_json, name=name, model=model.value, seed=seed,
                         overwrite=overwrite)


@app.command("dyno-synth")
def dyno_synth(
    material: Annotated[Path, typer.Option(
        "--material", metavar="M.toml", exists=True, dir_okay=False, readable=True,
        help="Material file whose laws the engagements follow.")],
    engagements: Annotated[int, typer.Option(
        "--engagements", "-n", metavar="N", min=1, help="Engagements per condition.")],
    out: Annotated[Path, typer.Option(
        "--out", "-o", metavar="FILE.{csv,mf4,tdms}", help="Record to write (format from the suffix).")],
    condition: Annotated[list[str] | None, typer.Option(
        "--condition", metavar="NAME", show_default=False,
        help="Only these conditions (repeatable); default: every condition of the material.")] = None,
    seed: Annotated[int, typer.Option(min=0, help="Seed of all scatter and noise.")] = 0,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an existing record file.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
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
    from judderlab.identify.cli_impl import run_dyno_synth_command

    run_dyno_synth_command(material, condition, engagements, out, seed, overwrite=overwrite, as_json=as_json)


# Subcommands defined beside their packages. Each module listed here imports only the
# standard library, typer and judderlab.cli-level helpers at its top (so --help stays
# fast) and has ``register(app)``, which adds its commands with ``app.command(...)``.
# Keep one module per package and add new ones in one line here.
_COMMAND_MODULES: tuple[str, ...] = (
    "judderlab.report.commands",
    "judderlab.analysis.commands",
    "judderlab.programme.commands",
    "judderlab.launches.commands",
    "judderlab.vehicle.commands",
)


def _register_command_modules() -> None:
    import importlib

    for name in _COMMAND_MODULES:
        importlib.import_module(name).register(app)


_register_command_modules()


#: Exit statuses (docs/cli.md): one meaning each, so that CI can tell a verdict from a failure.
EXIT_OK, EXIT_JUDDER, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
#: Where an internal error is to be reported (the project has no public tracker address yet).
REPORT_TO = "the judderlab maintainers (the project's issue tracker)"
_DEBUG = [False]  # --debug of the running command (reset when it closes)


def _debug_wanted(argv) -> bool:
    if os.environ.get("JUDDERLAB_DEBUG", "").strip() not in ("", "0"):
        return True
    return _DEBUG[0] or "--debug" in (sys.argv[1:] if argv is None else list(argv))


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI in-process and return the exit status (the console-script entry).

    0 ok; 1 judder found (``--fail-on-judder``); 2 bad input or environment (every
    :class:`JudderlabError`, usage errors, operating-system errors such as a read-only
    folder or a full disk); 3 internal error (message and where to report it; the
    traceback only with ``--debug`` or ``JUDDERLAB_DEBUG=1``); 130 interrupted.
    """
    import warnings

    from judderlab.safetext import terminal_safe

    command = typer.main.get_command(app)
    shown_before = warnings.showwarning
    warnings.showwarning = _warning_printer(_debug_wanted(argv))
    try:
        status = command.main(args=None if argv is None else list(argv),
                              prog_name="judderlab", standalone_mode=False)
    except JudderlabError as exc:
        print(f"error: {terminal_safe(str(exc))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except _click_exceptions.ClickException as exc:  # usage errors have exit_code 2
        exc.message = terminal_safe(exc.format_message())
        exc.show()
        return exc.exit_code
    except (typer.Abort, KeyboardInterrupt):
        print("aborted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (MemoryError, RecursionError) as exc:
        return _internal_error(exc, argv, hint="the input is too large or too deeply nested for this machine; "
                                               "if it is a legitimate input, ")
    except OSError as exc:  # the environment: read-only folder, full disk, vanished file
        from judderlab.atomic import os_error_text

        where = getattr(exc, "filename", None)
        print(f"error: {terminal_safe(str(where)) + ': ' if where else ''}{os_error_text(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # noqa: BLE001 - the last line of defence: a bug
        return _internal_error(exc, argv)
    finally:
        _DEBUG[0] = False
        warnings.showwarning = shown_before
    return status if isinstance(status, int) else 0


def _warning_printer(debug: bool):
    """How warnings reach stderr while a command runs: judderlab's own as ``warning: <message>``
    (escaped, no source path); those of numpy, matplotlib and other libraries (RuntimeWarning
    with a path into site-packages) only with --debug."""
    from judderlab.errors import JudderlabWarning
    from judderlab.safetext import terminal_safe

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, JudderlabWarning) or getattr(category, "__module__", "").startswith("judderlab"):
            print(f"warning: {terminal_safe(str(message))}", file=sys.stderr)
        elif debug:
            print(f"warning ({category.__name__}, {filename}:{lineno}): {terminal_safe(str(message))}",
                  file=sys.stderr)

    return show


def _internal_error(exc: BaseException, argv, hint: str = "") -> int:
    """Exit status 3: one line naming the error and where to report it (traceback with --debug)."""
    import traceback

    from judderlab.safetext import terminal_safe

    debug = _debug_wanted(argv)
    if debug:
        traceback.print_exception(exc, file=sys.stderr)
    frame = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    where = f" (in {Path(frame.filename).name}:{frame.lineno})" if frame else ""
    print(f"internal error: {type(exc).__name__}: {terminal_safe(str(exc))[:500]}{where}", file=sys.stderr)
    print(f"{hint}this is a bug in judderlab {__version__}; please report it to {REPORT_TO} with the command "
          f"line{'' if debug else ' and the traceback that --debug (or JUDDERLAB_DEBUG=1) prints'}",
          file=sys.stderr)
    return EXIT_INTERNAL


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.resolve() == b.resolve():
            return True
        return os.path.samefile(a, b)  # hard links
    except (OSError, RuntimeError):  # RuntimeError: a symbolic link loop (Path.resolve)
        return False


def _refuse_input(path: Path, inputs) -> None:
    """ModelError (--out) if ``path`` is one of the ``inputs``: judderlab never overwrites an input."""
    for p in inputs:
        if _same_file(Path(path), Path(p)):
            raise ModelError(f"{path} is an input file; judderlab never overwrites an input", field="--out")


def _check_out_dir(out: Path, inputs=()) -> None:
    """OutputError / ModelError (--out) if the output directory ``out`` exists as a file (or a
    device, FIFO, link to one) or is one of the ``inputs``.

    The check of the commands that do not yet commit their folder whole; the others use
    :func:`judderlab.atomic.check_output_directory`.
    """
    from judderlab.errors import OutputError

    if os.path.lexists(out) and not out.is_dir():
        raise OutputError("exists and is not a directory", file=out, field="--out")
    _refuse_input(out, inputs)


def _command_line() -> str:
    """The running subcommand's call rebuilt from its parsed parameters, for run.json.

    Not ``sys.argv``: that is the caller's when the CLI runs in-process (tests, the
    report). Only parameters given on the command line (or from the environment) are
    written, in declaration order: ``judderlab bench F8.toml --speed 500rpm --json``.
    Empty outside a command.
    """
    import importlib
    import shlex

    click_globals = importlib.import_module(_click_exceptions.__name__.rsplit(".", 1)[0] + ".globals")
    ctx = click_globals.get_current_context(silent=True)
    if ctx is None:
        return ""
    arguments: list[str] = []
    options: list[str] = []
    for param in ctx.command.params:
        source = ctx.get_parameter_source(param.name)
        if source is None or source.name in ("DEFAULT", "DEFAULT_MAP"):
            continue
        value = ctx.params.get(param.name)
        values = list(value) if isinstance(value, (list, tuple)) else [value]
        words = [str(getattr(v, "value", v)) for v in values if v is not None]
        if param.param_type_name == "argument":
            arguments += words
        elif getattr(param, "is_flag", False) and not getattr(param, "count", False):
            names = param.opts if value else getattr(param, "secondary_opts", [])
            options += names[:1]
        else:
            name = max(param.opts, key=len)  # the long name
            for word in words:
                options += [name, word]
    return shlex.join(["judderlab", ctx.info_name or ctx.command.name or "", *arguments, *options])


def _fail_status(fail_on_judder: bool, reason: str | None) -> int:
    """Exit status of a finished command: 1 (with ``reason`` on stderr) under --fail-on-judder."""
    if fail_on_judder and reason:
        print(f"{reason} (--fail-on-judder)", file=sys.stderr)
        return 1
    return 0


def _done(message: str, as_json: bool) -> None:
    """A "written to ..." line: on stdout with a table, else on stderr unless --quiet (stdout stays JSON)."""
    if as_json:
        from judderlab.progress import info

        info(message)
    else:
        print(message)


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
    from judderlab.numfmt import scalar  # people read the table: 4 significant digits, no -0

    return scalar(value)


def _print_summary_table(summary: dict, title: str) -> None:
    from rich.console import Console
    from judderlab.safetext import markup_safe as escape
    from rich.table import Table

    table = Table(title=escape(title))
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for key, text in _summary_rows(summary):
        table.add_row(escape(key), escape(text))
    Console().print(table)
