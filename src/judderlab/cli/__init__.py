"""Command line: ``judderlab <subcommand>``.

Thin on purpose: each subcommand parses its arguments, calls the library and prints.
Nothing heavy (numpy, scipy, numba, matplotlib, pint) is imported at module level, so
``judderlab --help`` is instant; subcommands import what they need when they run.

This package is the only code that imports typer, and nothing outside it imports it
(tests/unit/test_architecture.py). One module per command group:

=============  ==========================================================
``simulate``   ``judderlab simulate``
``bench``      ``judderlab bench`` (run folder: ``BenchResult.write``)
``identify``   ``identify``, ``dyno-synth`` (``judderlab.identify.pipeline``)
``report``     ``report``
``analysis``   ``stability``, ``map``, ``pca``
``programme``  ``programme``, ``launch-mc``
``vehicle``    ``rate``, ``vehicle-synth`` (measured and synthetic vehicle tests)
``launch``     ``launch``, ``modes`` (run folder: ``judderlab.vehicle.rundir``)
``calibrate``  ``calibrate``
``_options``   the shared option types (``--json``, ``--out``, ``--law``, ...)
``_common``    shared helpers: the rebuilt call, "written to" lines, ``--fail-on-judder``,
               vehicle file or ``--preset``, library parameter -> flag in errors (``flags``)
=============  ==========================================================

Exit status (docs/cli.md): 0 success; 1 judder found under --fail-on-judder; 2 a usage
error, any :class:`JudderlabError` (bad model file, unit, input file, failed simulation,
refused output) or an operating-system failure (read-only folder, full disk); 3 an
internal error (a bug: a one-line message and where to report it; the traceback with
``--debug`` or ``JUDDERLAB_DEBUG=1``); 4 ``simulate``'s run stopped early (diverged,
tie-up, mode switching that cannot go on: the model's property, not a verdict); 130
interrupted (Ctrl-C).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated

import typer

from judderlab import __version__
from judderlab.cli._common import _click_exceptions
from judderlab.errors import JudderlabError

__all__ = ["EXIT_BAD_INPUT", "EXIT_INTERNAL", "EXIT_INTERRUPTED", "EXIT_JUDDER", "EXIT_OK", "EXIT_STOPPED", "app",
           "main"]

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
--debug or JUDDERLAB_DEBUG=1 shows the traceback); 4 the simulation could not finish
(simulate: diverged, tie-up; the reason on stderr); 130 interrupted.

\b
Examples:
  judderlab simulate examples/wear_dyno_engagement.toml --out result.csv --json
  judderlab dyno-synth --material src/judderlab/friction/data/gregori2010_F8.toml --engagements 10 --out F8.tdms
  judderlab identify F8.tdms --out F8_identified.toml --json
  judderlab bench F8_identified.toml --speed 200rpm --speed 500rpm --speed 800rpm --out bench-out
  judderlab programme F8_identified.toml --engagements 6000 --out programme-out
  judderlab launch --preset c180 --law "linear(mu0=0.43, gradient=-0.0015)" --out launch-out
  judderlab modes --preset c180 --json
  judderlab vehicle-synth --launches 30 --out campaign.tdms
  judderlab rate campaign.tdms --out rate-out
  judderlab stability --preset bench --law "linear(mu0=0.5, gradient=-0.003)" --json
  judderlab map --preset bench --x damping=0.01:0.4:50 --y gradient=-0.02:0.02:50 --out map-out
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
    from judderlab._compile_later import enable as background_compile
    from judderlab.progress import set_compile_notice, set_quiet

    _DEBUG[0] = debug
    ctx.call_on_close(lambda: _DEBUG.__setitem__(0, False))

    set_quiet(quiet)
    set_compile_notice(True)  # a first run's compile says so (judderlab._compile_watch)
    background_compile(True)  # a generated kernel asked for is compiled for the next runs
    ctx.call_on_close(lambda: (set_quiet(False), set_compile_notice(False), background_compile(False)))


# One module per command group (judderlab/cli/<group>.py), each with ``register(app)``;
# they import only the standard library, typer and judderlab.cli._common at their top (so
# --help stays fast). Listed in the order of ``judderlab --help``; a new group is one more
# import and one more entry here.
from judderlab.cli import (  # noqa: E402 - after app, which they register on
    analysis, bench, calibrate, identify, launch, programme, report, simulate, vehicle,
)

for _module in (simulate, bench, identify, report, analysis, programme, vehicle, launch, calibrate):
    _module.register(app)
del _module


#: Exit statuses (docs/cli.md): one meaning each, so that CI can tell a verdict from a failure.
EXIT_OK, EXIT_JUDDER, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_STOPPED, EXIT_INTERRUPTED = 0, 1, 2, 3, 4, 130
#: Where an internal error is to be reported (the project has no public tracker address yet).
REPORT_TO = "the judderlab maintainers (the project's issue tracker)"
_DEBUG = [False]  # --debug of the running command (reset when it closes)


def _debug_wanted(argv) -> bool:
    if os.environ.get("JUDDERLAB_DEBUG", "").strip() not in ("", "0"):
        return True
    return _DEBUG[0] or "--debug" in (sys.argv[1:] if argv is None else list(argv))


_ROOT_FLAGS = frozenset(("--quiet", "-q", "--debug"))


def _click_command(args: list[str]):
    """The click group to run ``args``: with only the named subcommand when ``args`` name
    one after the root flags (building every command's parameters costs about 0.08 s of
    each run; one takes 6 ms), else the whole application (root help, version, a
    mistyped name: click's own message lists every command)."""
    import copy

    import typer.main

    name = next((a for a in args if a not in _ROOT_FLAGS), None)
    only = [info for info in app.registered_commands
            if (info.name or typer.main.get_command_name(info.callback.__name__)) == name]
    if not only:
        return typer.main.get_command(app)
    one = copy.copy(app)
    one.registered_commands = only
    return typer.main.get_command(one)


_PROCESS_ENTRY: list = []  # main() has set up the process (argv None: sys.argv's command)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI in-process and return the exit status (the console-script entry).

    0 ok; 1 judder found (``--fail-on-judder``); 2 bad input or environment (every
    :class:`JudderlabError`, usage errors, operating-system errors such as a read-only
    folder or a full disk); 3 internal error (message and where to report it; the
    traceback only with ``--debug`` or ``JUDDERLAB_DEBUG=1``); 4 the simulation could not
    finish (``simulate``); 130 interrupted.

    Without ``argv`` (the process's entry: the command from ``sys.argv``) it also sets up the
    garbage collector, once, for a process that exits after the command: young collections
    every 10,000 allocations and the heap frozen at exit (objects left in reference cycles
    are then not finalised at exit). From a notebook or a script pass ``argv`` as a list,
    which leaves the interpreter's settings alone.
    """
    import warnings

    from judderlab.safetext import terminal_safe

    if argv is None and not _PROCESS_ENTRY:  # the process's entry (console script, python -m)
        import atexit
        import gc

        _PROCESS_ENTRY.append(True)  # once per process, however often main() is called so
        # run last at exit: the interpreter's teardown then skips the cyclic collection of
        # every object numba, pydantic and the command made (0.1-0.3 s on the 2-core machine)
        atexit.register(gc.freeze)
        # young collections every 10,000 allocations, not 700: the imports make few cycles
        # (programme F6 --json: 209 collections, 0.12 s -> 14, 0.05 s)
        gc.set_threshold(10_000, 10, 10)
    command = _click_command(sys.argv[1:] if argv is None else list(argv))
    shown_before = warnings.showwarning
    warnings.showwarning = _warning_printer(_debug_wanted(argv))
    try:
        status = command.main(args=None if argv is None else list(argv),
                              prog_name="judderlab", standalone_mode=False)
    except JudderlabError as exc:
        print(f"error: {terminal_safe(str(exc))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except _click_exceptions.ClickException as exc:  # usage errors have exit_code 2
        # the text the user typed reaches the message, not the parameter hints (ours);
        # show() composes hint and message itself (a formatted message set here would be
        # shown twice: "Missing option '--out'. Missing option '--out'.")
        exc.message = terminal_safe(exc.message or "")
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

        if _debug_wanted(argv):  # where it was raised, for a report if it is ours after all
            import traceback

            traceback.print_exception(exc, file=sys.stderr)
        where = getattr(exc, "filename", None)
        print(f"error: {terminal_safe(str(where)) + ': ' if where else ''}{os_error_text(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # noqa: BLE001 - the last line of defence: a bug
        return _internal_error(exc, argv)
    finally:
        _DEBUG[0] = False
        warnings.showwarning = shown_before
    if status == EXIT_INTERRUPTED:  # typer (>= 0.20) turns Ctrl-C into Exit(130), without a word
        print("aborted", file=sys.stderr)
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


