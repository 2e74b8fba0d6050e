"""Progress bars and informational messages on standard error, silenced by ``--quiet``.

Bars are shown only when standard error is a terminal, so pipes, ``--json`` output
captured by a script, and tests stay clean. rich is imported only when a bar is shown.

``judderlab --quiet <command>`` calls :func:`set_quiet` before the command runs: then
no bar is drawn and :func:`info` prints nothing. Errors are not affected (the CLI prints
them after the command). Library code never prints; only command implementations call
:func:`info`.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator

__all__ = ["compiling", "info", "is_quiet", "progress_callback", "set_compile_notice", "set_quiet"]

_quiet = False  # set by the CLI's --quiet for the duration of one command
_compile_notice = False  # set by the CLI: say when the kernels are compiled (a first run)


def set_quiet(quiet: bool) -> None:
    """Silence (True) or restore (False) progress bars and :func:`info` messages."""
    global _quiet
    _quiet = bool(quiet)


def is_quiet() -> bool:
    """Whether ``--quiet`` is in force."""
    return _quiet


def set_compile_notice(on: bool) -> None:
    """Whether :func:`compiling` prints its line (the command line turns it on for a command)."""
    global _compile_notice
    _compile_notice = bool(on)


def compiling() -> bool:
    """Called at the first compile of a judderlab kernel in a process
    (:mod:`judderlab._compile_watch`): a line on standard error if the command line asked
    for it and is not quiet; library calls stay silent. Returns whether the command line
    asked (then the watch does not call again)."""
    if _compile_notice:
        info("compiling judderlab's kernels for this machine (a first run of this version, model or law): "
             "a minute or more; later runs load them")
    return _compile_notice


def info(message: str) -> None:
    """An informational message on standard error, unless quiet."""
    if not _quiet:
        print(message, file=sys.stderr)


@contextlib.contextmanager
def progress_callback(description: str, *, enabled: bool | None = None) -> Iterator[Callable[[int, int], None] | None]:
    """Yield a ``callback(done, total)`` drawing a bar, or None (not a terminal, or quiet).

    ``enabled`` forces the bar on or off; quiet wins over it.
    """
    show = (sys.stderr.isatty() if enabled is None else enabled) and not _quiet
    if not show:
        yield None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                  console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task(description, total=None)

        def callback(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        yield callback
