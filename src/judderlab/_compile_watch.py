"""Say so when a command has to compile its kernels first (a new machine or version).

judderlab's kernels are numba functions cached on disk (:mod:`judderlab._codegen`,
numba's ``cache=True``). The first run of a command on a machine - or after an upgrade,
whose kernels have new sources, or with a model topology or friction law not run before
- compiles them: about 1.5 minutes on the 2-core machine of BENCHMARKS.md ("tenth part")
for the launch Monte Carlo, 45 s for the bench, during which the command printed
nothing. Later runs load them in well under a second.

:func:`install` registers a listener on numba's compile events (numba sends them on a
cache miss only, never for a load). At the first compile of one of judderlab's own
functions in the process it calls :func:`judderlab.progress.compiling`, which prints one
line on standard error when the command line asked for it (never from library calls, and
not with ``--quiet``). Nothing else changes: a failure to print never stops the compile.
The processes of a Dask cluster (``launch-mc --workers``) compile silently.
"""

from __future__ import annotations

from judderlab import progress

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
            if not _ours(getattr(py_func, "__module__", "") or ""):
                return
            try:
                # told once a command line has had its chance (said it, or was quiet); a
                # library compile before it leaves the line to the command's
                _STATE["told"] = progress.compiling()
            except Exception:  # noqa: BLE001 - a closed or broken stderr must not stop a compile
                _STATE["told"] = True

        def on_end(self, ev):
            pass

    event.register("numba:compile", _FirstCompile())
