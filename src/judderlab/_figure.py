"""Figures without pyplot, and a process that draws them beside the work.

A PNG of judderlab is a :class:`matplotlib.figure.Figure` on the Agg canvas, made by
:func:`new_figure` and written atomically by :func:`save_png`; pyplot is not needed for
that (no backend to resolve, no global list of open figures to close).

Importing matplotlib costs about 0.45 s of CPU on the 2-core reference machine (most of
it the signature and docstring each Artist class builds for its ``set()`` as the class is
created), drawing and saving one judder map about 0.2 s: more than the map's simulation.
A command that writes plots after its computation therefore starts a :class:`PlotWorker`
when it starts: a Python process that imports matplotlib on the other core while the
command computes, then takes the figures to draw as :class:`PlotJob` s (a module-level
function, its arguments, the PNG's path), draws them - two at once on two cores - and
writes the PNGs while the command writes its other files. A job the worker does not
deliver (it could not be started, died, failed or took longer than ``timeout``) is drawn
in the command's own process: a plot is never missing without an error, and an error of
the drawing itself is raised where it belongs. The worker draws with the same code, so
its PNG is the same file, byte for byte, as one drawn in the process.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import threading
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

__all__ = ["DPI", "PlotJob", "PlotWorker", "new_figure", "save_png"]

#: Resolution of every PNG judderlab writes [dots per inch].
DPI = 110

#: zlib level of the PNGs (Pillow's default: 6). A judder map at 3 is written in 0.02 s
#: rather than 0.035 s and is 3-11 % larger.
PNG_COMPRESS_LEVEL = 3

#: The longest a command waits for its worker's plots before drawing the rest itself [s].
WORKER_TIMEOUT_S = 120.0


def new_figure(figsize: tuple[float, float] = (6.4, 4.8), **kwargs):
    """A :class:`matplotlib.figure.Figure` on the Agg canvas (no pyplot); ``figsize`` [in],
    other keyword arguments as for ``Figure`` (``layout="constrained"``, ...)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, **kwargs)
    FigureCanvasAgg(fig)
    return fig


def save_png(fig, path, *, dpi: int = DPI, field: str | None = "--out") -> Path:
    """Write ``fig`` as a PNG of ``dpi`` [1/in] to ``path`` atomically
    (:func:`judderlab.atomic.write_atomic`); returns the path written."""
    from judderlab.atomic import write_atomic

    def write(tmp):
        fig.savefig(tmp, dpi=dpi, format="png", pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})

    return write_atomic(path, write, field=field)


@dataclass(frozen=True)
class PlotJob:
    """One PNG to write: ``draw(*args)`` returns the figure, saved to ``path`` at ``dpi``.

    ``draw`` is a module-level function and ``args`` picklable, so that a
    :class:`PlotWorker` can run the job in its own process.
    """

    draw: Callable
    args: tuple
    path: Path
    dpi: int = DPI

    def run(self) -> None:
        """Draw and write the PNG here, in this process."""
        save_png(self.draw(*self.args), self.path, dpi=self.dpi)


# The worker's start: the directory holding this judderlab package first on its path (the
# command's own copy, wherever it was imported from), the current directory ('') not on it.
_BOOT = ("import sys; sys.path[:] = [sys.argv[1]] + [p for p in sys.path if p]; "
         "from judderlab._figure import _worker_main; _worker_main()")


class PlotWorker:
    """A process that imports matplotlib now and draws :class:`PlotJob` s later.

    Use as a context manager around the command's work: ``submit`` the jobs when their
    data is ready, write the other files, then ``finish``, which returns the PNGs'
    paths once every job is written (by the worker, or here where it did not deliver).
    Leaving the context ends a worker that has not finished (an error in the command).

    ``start=False`` starts no process: ``finish`` then draws every job here, so that a
    command calls the same methods whether it writes plots or not.
    """

    def __init__(self, *, start: bool = True, timeout: float = WORKER_TIMEOUT_S):
        self.timeout = timeout
        self._jobs: list[PlotJob] = []
        self._sender: threading.Thread | None = None
        self._proc = None
        if start and sys.executable:
            env = dict(os.environ)
            # the worker only draws: no thread pools of numerical libraries beside the command's
            env.update(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
            try:
                self._proc = subprocess.Popen(
                    [sys.executable, "-c", _BOOT, str(Path(__file__).resolve().parent.parent)],
                    stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                    start_new_session=os.name == "posix")  # its own group: ended with its children
            except OSError:
                self._proc = None  # no worker: finish() draws here

    def __enter__(self) -> PlotWorker:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def running(self) -> bool:
        """Whether a worker process was started and has not been ended."""
        return self._proc is not None

    def submit(self, jobs: Iterable[PlotJob]) -> None:
        """Hand ``jobs`` to the worker (returns at once; the worker draws them meanwhile)."""
        self._jobs = list(jobs)
        if self._proc is None:
            return
        data = pickle.dumps(self._jobs, protocol=pickle.HIGHEST_PROTOCOL)

        def send(stream=self._proc.stdin):
            try:
                stream.write(data)
                stream.close()
            except (OSError, ValueError):
                pass  # the worker is gone: finish() draws its jobs here

        self._sender = threading.Thread(target=send, name="judderlab-plot-send", daemon=True)
        self._sender.start()

    def finish(self) -> list[Path]:
        """Wait for the submitted jobs; draw here each one the worker did not write.
        Returns the PNGs' paths in the order of the jobs."""
        done = set()
        if self._proc is not None:
            out = b""
            if self._sender is not None:
                self._sender.join(self.timeout)
            if self._sender is None or not self._sender.is_alive():  # the jobs went out, stdin closed
                self._proc.stdin = None  # communicate() would flush the closed pipe
                try:
                    out, _err = self._proc.communicate(timeout=self.timeout)
                except subprocess.TimeoutExpired:
                    pass
            self.close()
            for line in out.decode("ascii", "replace").splitlines():
                word, _, index = line.partition(" ")
                if word == "written" and index.isdigit():
                    done.add(int(index))
        jobs, self._jobs = self._jobs, []
        for k, job in enumerate(jobs):
            if k not in done:
                job.run()
        return [Path(job.path) for job in jobs]

    def close(self) -> None:
        """End the worker (and the processes it forked) if it still runs."""
        proc, self._proc = self._proc, None
        if proc is None:
            return
        if proc.returncode is None:  # not reaped yet: its pid, the group's id, is not reused
            try:
                if os.name == "posix":
                    os.killpg(proc.pid, 9)  # the worker's own session: it and its forks
                else:
                    proc.kill()
            except OSError:
                pass  # gone already
        for stream in (proc.stdin, proc.stdout, proc.stderr):
            try:
                if stream is not None:
                    stream.close()
            except (OSError, ValueError):
                pass  # a pipe the sender still writes to is closed once it fails
        proc.wait()
        if self._sender is not None:
            self._sender.join()
            self._sender = None


def _import_matplotlib() -> None:
    """What every job needs: the figure, the Agg canvas, the axes, colour bars, contours.

    Without the ``set()`` signature and docstring matplotlib composes for each Artist class
    as the class is made (``Artist._update_set_signature_and_docstring``: a quarter of the
    import's CPU time): nobody reads them in this process, and ``set()`` works without them
    (a subclass's ``set`` is then its base class's, which calls ``Artist.set`` as its own
    would). The PNGs are the same bytes (tests/unit/test_figure.py).
    """
    import matplotlib.artist

    if hasattr(matplotlib.artist.Artist, "_update_set_signature_and_docstring"):
        matplotlib.artist.Artist._update_set_signature_and_docstring = classmethod(lambda cls: None)
    import matplotlib.backends.backend_agg  # noqa: F401
    import matplotlib.colorbar  # noqa: F401
    import matplotlib.contour  # noqa: F401
    import matplotlib.figure  # noqa: F401


def _run_jobs(jobs: list[PlotJob], indices: list[int]) -> None:
    """Run ``jobs[k]`` for k in ``indices``; report each one written as ``written k`` on stdout."""
    import traceback

    for k in indices:
        try:
            jobs[k].run()
        except Exception:  # the command draws it itself and raises the error there
            traceback.print_exc()
            continue
        os.write(1, f"written {k}\n".encode("ascii"))  # one write of a short line: whole


def _worker_main() -> None:
    """The worker process: import matplotlib while the jobs' data is computed, then draw them,
    one group of jobs per core (the others in forked copies of this process)."""
    data: list[bytes] = []
    reader = threading.Thread(target=lambda: data.append(sys.stdin.buffer.read()), daemon=True)
    reader.start()  # the command's pickle never waits for the imports
    _import_matplotlib()
    reader.join()
    if not data or not data[0]:
        return  # the command ended without jobs
    jobs = pickle.loads(data[0])
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    n = max(1, min(cores, len(jobs))) if hasattr(os, "fork") else 1
    groups = [list(range(g, len(jobs), n)) for g in range(n)]
    forks, here = [], groups[0]
    sys.stdout.flush()
    sys.stderr.flush()
    for group in groups[1:]:
        try:
            pid = os.fork()
        except OSError:
            here = here + group  # no copy: drawn by this process
            continue
        if pid == 0:
            try:
                _run_jobs(jobs, group)
            finally:
                os._exit(0)
        forks.append(pid)
    _run_jobs(jobs, here)
    for pid in forks:
        os.waitpid(pid, 0)
    sys.stderr.flush()
    os._exit(0)  # no teardown of matplotlib's modules: the command waits for this exit
