"""Compile a topology's generated kernel in the background, for the runs that follow.

``simulate_batch(kernel="auto")`` runs a batch on the kernel generated for its topology
when that kernel is compiled on disk and the run is large enough (a hundredth of
:data:`~judderlab.drivetrain.simulate.GENERATED_KERNEL_MIN_WORK`, 1e6 member-steps), or
when the run alone is large enough to pay for the compile (1e8). Between the two the run
takes the generic kernel - and every later run of that size did too, since nothing ever
compiled the generated one: a ``launch-mc -n 10000`` on a new machine ran generic (about
3.5x the CPU per launch) however often it was repeated.

Such a run, from the command line, now asks for the generated kernel to be compiled for
later (:func:`request`); when the run has finished its kernel calls (:func:`start`,
called by ``run_setup``) a separate process at the lowest CPU priority (``nice 19``, its
own session, no terminal) compiles it into the cache folder - with the generic kernel's
argument types, which the generated one shares - while the command goes on and after it
has ended. The run itself is unchanged (generic, its numbers as before: the process
that asked keeps the generic kernel for that topology, :func:`asked`); the next command
loads the generated kernel. A marker file (``<module>.compiling``, made exclusively,
removed when the compile ends, ignored after an hour) keeps two commands from compiling
the same kernel. All of it is best effort: nothing it meets fails the run.

Off for library calls (the command line turns it on, :func:`enable`), with
``JUDDERLAB_BACKGROUND_COMPILE=0`` in the environment (the test suite sets it), on a
system without ``os.nice`` and sessions (not POSIX), and for a law set the child cannot
rebuild (laws registered at run time: its kernel module has another name, so it stops).
"""

from __future__ import annotations

import os
import sys
import threading
import time

__all__ = ["asked", "enable", "main", "request", "start"]

_STATE = {"enabled": False}  # the command line's choice (enable)
_LOCK = threading.Lock()
_PENDING: dict = {}  # generated module name -> the law kernel module it was asked on, by this process
_DONE: set = set()
STALE_S = 3600.0  # a marker older than this is a compile that died: ignored


def enable(on: bool) -> None:
    """Whether :func:`request` may start a background compile (the command line's choice)."""
    _STATE["enabled"] = bool(on)


def _allowed() -> bool:
    """Enabled, and ``$JUDDERLAB_BACKGROUND_COMPILE`` unset, empty or 1 (0 turns it off; any
    other value is refused, naming the variable, as ``$JUDDERLAB_KERNEL``'s are), on POSIX."""
    if not _STATE["enabled"]:
        return False
    value = os.environ.get("JUDDERLAB_BACKGROUND_COMPILE", "").strip()
    if value not in ("", "0", "1"):
        from judderlab.errors import ModelError

        raise ModelError(f"unknown value {value!r}; known: 1 (the default: compile the generated kernel for "
                         "the next runs), 0 (do not)", field="JUDDERLAB_BACKGROUND_COMPILE")
    return value != "0" and os.name == "posix" and hasattr(os, "nice")


def asked(topo, kmod) -> bool:
    """Whether this process asked for ``topo``'s generated kernel: then its runs stay on the
    generic kernel even once the background compile has written it (a run cut into chunks
    picks its kernel per chunk, and must not change kernels halfway: the two agree to
    round-off, not to the bit)."""
    if not (_PENDING or _DONE):
        return False
    from judderlab._codegen import module_name
    from judderlab.drivetrain import _topology

    name = module_name("topology", _topology.generated_source(topo, kmod))
    with _LOCK:
        return name in _PENDING or name in _DONE


def request(topo, kmod) -> None:
    """Ask for the generated kernel of ``topo`` to be compiled for later (once per process).
    Best effort: a failure here (a full disk) never fails the run."""
    if not _allowed():
        return
    try:
        from judderlab.drivetrain import _topology

        module = _topology.generated_module(topo, kmod)  # its file written (no compile: a load)
    except Exception:  # noqa: BLE001 - the compile for later is optional
        return
    with _LOCK:
        if module.__name__ not in _DONE:
            _PENDING[module.__name__] = kmod


def start() -> None:
    """Start the compiles asked for, each with the argument types the generic kernel it was
    asked on ran with (its ``_jl_run``'s one compiled signature; none yet, or several: left
    pending). Cheap when nothing was asked (``run_setup`` calls it after every run). Best
    effort: nothing it meets fails the run that has just finished."""
    if not _PENDING:
        return
    try:
        _start()
    except Exception:  # noqa: BLE001 - the compile for later is optional
        pass


def _start() -> None:
    with _LOCK:  # those whose generic kernel has run (another thread's may not have yet)
        ready = {name: kmod for name, kmod in _PENDING.items()
                 if len(getattr(kmod._jl_run, "signatures", [])) == 1}
        for name in ready:
            del _PENDING[name]
        _DONE.update(ready)
    import pickle
    import subprocess
    import warnings

    from judderlab._codegen import cache_dir

    folder = cache_dir()
    for name, kmod in ready.items():
        signatures = list(kmod._jl_run.signatures)
        marker = folder / f"{name}.compiling"
        try:
            if time.time() - marker.stat().st_mtime >= STALE_S:
                marker.unlink()  # a compile that died
        except OSError:
            pass
        try:
            os.close(os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600))
        except OSError:
            continue  # another command is compiling it (or the folder cannot be written)
        try:
            child = subprocess.Popen([sys.executable, "-m", "judderlab._compile_later", str(marker)],
                                     stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                     start_new_session=True, close_fds=True)
            with child.stdin:
                pickle.dump({"kernel": kmod.__name__, "topology": name, "signature": signatures[0]}, child.stdin)
            with warnings.catch_warnings():  # it runs on, detached: no "still running" warning
                warnings.simplefilter("ignore", ResourceWarning)
                del child
        except BaseException:
            try:
                marker.unlink()
            except OSError:
                pass
            raise


def main() -> int:
    """The background process: compile one generated kernel for the given signature."""
    import pickle

    try:
        os.nice(19)
    except OSError:
        pass
    marker = sys.argv[1] if len(sys.argv) > 1 else None
    try:
        job = pickle.load(sys.stdin.buffer)
        from judderlab._codegen import cache_dir, load_generated
        from judderlab.drivetrain._kernel import for_registered_laws

        if for_registered_laws().__name__ != job["kernel"]:
            return 0  # laws this process does not have: nothing to compile
        module = load_generated("topology", (cache_dir() / f"{job['topology']}.py").read_text(encoding="utf-8"))
        if module.__name__ == job["topology"]:
            module._jl_run.compile(job["signature"])
        return 0
    finally:
        if marker:
            try:
                os.unlink(marker)
            except OSError:
                pass


if __name__ == "__main__":
    raise SystemExit(main())
