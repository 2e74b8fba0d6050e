"""Helpers shared by the command modules of :mod:`judderlab.cli` (standard library and typer only).

Output checks that name ``--out``, the call rebuilt for ``run.json``, the "written to"
line, the exit status under ``--fail-on-judder`` and the summary table.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import typer

from judderlab.errors import ModelError

# click's exception module, whether typer runs on click or on its vendored copy of it.
_click_exceptions = sys.modules[typer.BadParameter.__module__]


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


def resolve_launch(path, preset):
    """(vehicle, scenario) of a vehicle file or of ``--preset NAME`` (default c180), from the
    one registry :func:`judderlab.vehicle.load_launch`; the scenario is the file's
    ``[launch]`` table, else the default. Errors name ``--preset``."""
    from judderlab.vehicle.preset import load_launch, preset_path
    from judderlab.vehicle.scenario import LaunchScenario

    if path is not None and preset is not None:
        raise ModelError("give a vehicle file or --preset, not both", field="--preset")
    if path is None:
        try:
            path = preset_path("c180" if preset is None else preset)
        except ModelError as exc:
            raise ModelError(exc.message, field="--preset") from None
    vehicle, scenario = load_launch(Path(path))
    return vehicle, scenario or LaunchScenario()


def vehicle_input(vehicle_path, preset):
    """(vehicle, scenario, provenance) of ``--vehicle FILE`` or ``--preset NAME`` (default
    c180), resolved as ``judderlab launch`` does; the provenance names the file with its
    SHA-256, or the preset."""
    vehicle, scenario = resolve_launch(vehicle_path, preset)
    if vehicle_path is not None:
        from judderlab.provenance import sha256_of

        return vehicle, scenario, {"path": str(vehicle_path), "sha256": sha256_of(vehicle_path)}
    return vehicle, scenario, {"preset": (preset or "c180").strip().lower()}


@contextmanager
def flags(**names: str):
    """Re-raise a library error whose field is a Python parameter with the command-line flag
    instead: ``with flags(law="--law"): map_preset(name, law)``.

    The library names its parameters (``law: maps vary ...``); the command line names its
    flags (``--law: maps vary ...``). A field ``"name entry"`` becomes ``"--flag entry"``;
    errors of other fields pass unchanged.
    """
    from judderlab.errors import OutputError

    try:
        yield
    except (ModelError, OutputError) as exc:
        head, sep, rest = (exc.field or "").partition(" ")  # "parameter tyre_damping": the flag and the entry
        if head not in names:
            raise
        raise type(exc)(exc.message, file=exc.file, field=names[head] + sep + rest) from None
