"""Loading judderlab's cached numba kernels without numba's whole compiler set-up.

numba's ``Cache.load_overload`` refreshes the CPU target context before it reads a cached
kernel: it imports and installs every lowering registry numba has (``numba.np.arraymath``
among them, whose BLAS check imports ``scipy.linalg``). That is what a *compile* needs;
loading machine code from the cache needs only the NRT runtime (for kernels that allocate
arrays) and the library's own ``reload_init`` hooks, which the rebuild runs. Measured on
the 2-core machine of BENCHMARKS.md, the refresh is about 0.5 s of the first kernel call
of every command (about 0.8 s of ``load_additional_registries``, 0.4 s of it the
``scipy.linalg`` import), more than all of ``judderlab bench``'s work.

:func:`install` makes the load skip that refresh for functions defined in judderlab's
own modules and its generated ones (``_jlgen_*``, see :mod:`judderlab._codegen`); any
other numba function in the process keeps numba's behaviour. Nothing else changes: a
cache miss still compiles, and numba's compiler refreshes the context itself before it
compiles (``CompilerBase.__init__``), so a later compile in the same process sees every
registry. What the refresh does besides and a load skips - loading third-party numba
extensions (entry points) and the registries' import-time symbols - judderlab's kernels
do not use (they are numeric loops; a function's environment, rebuilt on load, imports
its own modules again).

The short load is taken only on the numba versions it was checked against
(:data:`TESTED_NUMBA`: ``Cache.load_overload``, ``CPUContext.load_additional_registries``
and the compiler's refresh read in 0.59.1, 0.62.1 and 0.68.1, the same code in each; the
tests run on the installed one) and when numba's internals have the names used below;
on any other numba, or with ``JUDDERLAB_NUMBA_LOAD=full`` in the environment, numba's own
load runs (about 0.5 s slower, the same results). ``JUDDERLAB_NUMBA_LOAD`` unset, empty
or ``short`` is the default; any other value is refused (:class:`~judderlab.errors.ModelError`
naming it), as ``$JUDDERLAB_KERNEL`` is.
"""

from __future__ import annotations

import os

__all__ = ["TESTED_NUMBA", "install"]

#: (major, minor) range of numba whose cache load this module was checked against
TESTED_NUMBA = ((0, 59), (0, 68))

_INSTALLED = False


def _ours(cache) -> bool:
    module = getattr(getattr(cache, "_py_func", None), "__module__", None) or ""
    return module == "judderlab" or module.startswith(("judderlab.", "_jlgen_"))


def install() -> None:
    """Patch numba's cache load once per process (idempotent); see the module docstring."""
    global _INSTALLED
    if _INSTALLED:
        return
    mode = os.environ.get("JUDDERLAB_NUMBA_LOAD", "").strip().lower()
    if mode not in ("", "short", "full"):
        from judderlab.errors import ModelError

        raise ModelError(f"unknown numba cache load {mode!r}; known: short (the default), full",
                         field="JUDDERLAB_NUMBA_LOAD")
    _INSTALLED = True
    if mode == "full":
        return
    try:
        import numba
        from numba.core import caching
        from numba.core.runtime import rtsys
    except ImportError:  # pragma: no cover - a numba without these modules
        return
    try:
        version = tuple(int(part) for part in numba.__version__.split(".")[:2])
    except ValueError:  # pragma: no cover - an unusual version string
        return
    if not TESTED_NUMBA[0] <= version <= TESTED_NUMBA[1]:
        return  # not checked against this numba: keep its own load
    original = getattr(caching.Cache, "load_overload", None)
    needed = ("_guard_against_spurious_io_errors", "_load_overload")
    if original is None or not all(hasattr(caching.Cache, name) for name in needed) \
            or not hasattr(rtsys, "initialize"):
        return  # pragma: no cover - numba's internals changed: keep its own load

    def load_overload(self, sig, target_context):
        if not _ours(self):
            return original(self, sig, target_context)
        rtsys.initialize(target_context)  # what the refresh did that a load needs
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)

    load_overload.__wrapped__ = original
    caching.Cache.load_overload = load_overload


install()  # on import: the kernel modules import this module next to numba

from judderlab import _compile_watch  # noqa: E402  (a first compile says so: see there)

_compile_watch.install()
