"""Say so when a command has to compile its kernels first (a new machine or version).

judderlab's kernels are numba functions cached on disk (:mod:`judderlab._codegen`,
numba's ``cache=True``). The first run of a command on a machine - or after an upgrade,
whose kernels have new sources - compiles them: about 1-4 minutes of CPU on the 2-core
machine of BENCHMARKS.md ("tenth part") for the launch Monte Carlo, 45 s for the bench,
during which the command printed nothing. Later runs load them in well under a second.

:func:`install` registers a listener on numba's compile events (numba sends them on a
cache miss only, never for a load). At the first compile of one of judderlab's own
functions in the process it calls :func:`judderlab.progress.compiling`, which prints one
line on standard error when the command line asked for it (never from library calls, and
not with ``--quiet``). Nothing else changes.
"""

from __future__ import annotations

__all__ = ["install"]

_STATE = {"installed": False, "told": False}


def _ours(module: str) -> bool:
    return module == "judderlab" or module.startswith(("judderlab.", "_jlgen_"))


def install() -> None:
    """Register the listener once per process (idempotent; a numba without the event API
    is left alone)."""
    if _STATE["installed"]:
        return
    _STATE["installed"] = True
    try:
        from numba.core import event
    except ImportError:  # pragma: no cover - a numba without the event API
        return

    class _FirstCompile(event.Listener):
        def on_start(self, ev):
            if _STATE["told"]:
                return
            py_func = getattr(ev.data.get("dispatcher"), "py_func", None)
            if _ours(getattr(py_func, "__module__", "") or ""):
                _STATE["told"] = True
                from judderlab.progress import compiling

                compiling()

        def on_end(self, ev):
            pass

    event.register("numba:compile", _FirstCompile())
