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
deliver (it could not be started, died, failed, its job could not be pickled, or it had
not written it ``timeout`` seconds after the jobs were submitted) is drawn in the
command's own process: a plot is never missing without an error, and an error of the
drawing itself is raised where it belongs. The worker draws with the same code, so
its PNG is the same file, byte for byte, as one drawn in the process.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

__all__ = ["DPI", "PlotJob", "PlotWorker", "WORKER_TIMEOUT_S", "drawing", "fixed_margins", "new_figure", "overflows",
           "save_png"]

#: Resolution of every PNG judderlab writes [dots per inch].
DPI = 110

#: zlib level of the PNGs (Pillow's default: 6). A judder map at 3 is written in 0.02 s
#: rather than 0.035 s and is 3-11 % larger.
PNG_COMPRESS_LEVEL = 3

#: The longest a command waits, from ``submit``, for its worker's plots before it ends the
#: worker and draws the rest itself [s]. The worker normally needs about 1 s from its start
#: (0.5 s to import matplotlib, 0.3-0.55 s per map of up to 200 x 200 points, two at once)
#: and is done before the command has written its CSV and JSON: 15 s leave a margin of ten
#: and more for a machine loaded by other work.
WORKER_TIMEOUT_S = 15.0


def new_figure(figsize: tuple[float, float] = (6.4, 4.8), **kwargs):
    """A :class:`matplotlib.figure.Figure` on the Agg canvas (no pyplot); ``figsize`` [in],
    other keyword arguments as for ``Figure`` (``layout="constrained"``, ...)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, **kwargs)
    FigureCanvasAgg(fig)
    return fig


def fixed_margins(fig, margins: dict, layout: str) -> None:
    """Place ``fig``'s axes at ``margins`` (fractions of the figure, as ``subplots_adjust``
    takes them) instead of a layout pass, which costs a run folder's figure about 0.2 s.
    The margins are what the ``layout`` engine ("constrained", "tight") gives the usual
    labels; :func:`save_png` checks the drawn figure and, where a text reaches past its
    edge (a long title or name, wide tick labels), wraps the titles and axis labels at the
    figure's edges, lays it out with that engine and draws it again, so that nothing is
    clipped."""
    fig.subplots_adjust(**margins)
    fig._judderlab_layout = layout


def overflows(fig, dpi: float | None = None) -> bool:
    """Whether a text drawn on ``fig`` (a title, an axis label, a tick label in view, a
    legend, a figure text) reaches past the figure's edge by more than half a pixel at
    ``dpi`` [1/in] (default the figure's; text extents do not scale exactly with the
    resolution, so a PNG is checked at the one it is written at). The texts' extents
    only, not the whole figure's tight box (the lines' paths too, several times as long)."""
    old = fig.dpi
    if dpi is not None and dpi != old:
        fig.set_dpi(dpi)
    try:
        renderer = fig.canvas.get_renderer()
        width, height = fig.bbox.width, fig.bbox.height
        texts = list(fig.texts)
        legends = list(fig.legends)
        for ax in fig.axes:
            for axis in (ax.xaxis, ax.yaxis):
                if not axis.get_visible():
                    continue
                lo, hi = sorted(axis.get_view_interval())
                slack = (hi - lo) * 1e-9
                ticks = (*axis.get_major_ticks(len(axis.get_majorticklocs())),
                         *axis.get_minor_ticks(len(axis.get_minorticklocs())))  # the current ones
                for tick in ticks:
                    loc = tick.get_loc()
                    if loc is not None and lo - slack <= loc <= hi + slack:
                        texts += [tick.label1, tick.label2]
                texts.append(axis.label)
            texts += [*_titles(ax), *ax.texts]
            legends.append(ax.get_legend())
        boxes = [t.get_window_extent(renderer) for t in texts if t is not None and t.get_visible() and t.get_text()]
        boxes += [g.get_window_extent(renderer) for g in legends if g is not None and g.get_visible()]
        return any(b.x0 < -0.5 or b.y0 < -0.5 or b.x1 > width + 0.5 or b.y1 > height + 0.5 for b in boxes)
    finally:
        if fig.dpi != old:
            fig.set_dpi(old)


def _titles(ax) -> list:
    """The axes' three title texts (centre, left, right: matplotlib keeps the last two private)."""
    return [ax.title, getattr(ax, "_left_title", None), getattr(ax, "_right_title", None)]


def save_png(fig, path, *, dpi: int = DPI, field: str | None = "--out") -> Path:
    """Write ``fig`` as a PNG of ``dpi`` [1/in] to ``path`` atomically
    (:func:`judderlab.atomic.write_atomic`); returns the path written. A figure of
    :func:`fixed_margins` whose drawing reaches past its edge is laid out and written again."""
    from judderlab.atomic import write_atomic

    def write(tmp):
        fig.savefig(tmp, dpi=dpi, format="png", pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})
        layout = getattr(fig, "_judderlab_layout", None)
        if layout is not None and overflows(fig, dpi):  # laid out, titles and axis labels wrapped at the figure's edges
            fig._judderlab_layout = None
            for ax in fig.axes:
                for text in (*_titles(ax), ax.xaxis.label, ax.yaxis.label):
                    if text is not None:
                        text.set_wrap(True)
            for text in fig.texts:
                text.set_wrap(True)
            fig.set_layout_engine(layout)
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


# The worker's start (argv[1]: the folder holding the command's judderlab package): the
# current directory ('') off its path; that folder put on it only when it is not there
# already, and then after the standard library's entries (the folder of ``os`` and those
# below it but site-packages: for an installed judderlab that folder is site-packages,
# which must not shadow the standard library).
_BOOT = """\
import os, sys
root, std = sys.argv[1], os.path.dirname(os.__file__)
sys.path[:] = [p for p in sys.path if p]
if root not in sys.path:
    after = [i for i, p in enumerate(sys.path) if (p == std or p.startswith(std + os.sep))
             and os.path.basename(p) not in ("site-packages", "dist-packages")]
    sys.path.insert(after[-1] + 1 if after else len(sys.path), root)
from judderlab._figure import _worker_main
_worker_main()
"""


class PlotWorker:
    """A process that imports matplotlib now and draws :class:`PlotJob` s later.

    Use as a context manager around the command's work: ``submit`` the jobs when their
    data is ready, write the other files, then ``finish``, which returns the PNGs'
    paths once every job is written (by the worker, or here where it did not deliver).
    Leaving the context ends a worker that has not finished (an error in the command);
    so does :meth:`close`, which a caller must reach before it removes the folder the
    jobs write into.

    ``start=False`` starts no process (nor does a frozen executable, whose
    ``sys.executable`` runs the application, not ``-c``): ``finish`` then draws every job
    here, so that a command calls the same methods whether it writes plots or not.
    ``timeout`` [s]: see :data:`WORKER_TIMEOUT_S`.
    """

    def __init__(self, *, start: bool = True, timeout: float = WORKER_TIMEOUT_S):
        self.timeout = timeout
        self._jobs: list[PlotJob] = []
        self._sender: threading.Thread | None = None
        self._deadline: float | None = None
        self._proc = None
        if start and sys.executable and not getattr(sys, "frozen", False):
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
        """Hand ``jobs`` to the worker (returns at once; the worker draws them meanwhile).

        The worker gets each job's path made absolute; jobs that cannot be pickled end the
        worker, and ``finish`` draws them here."""
        self._jobs = list(jobs)
        self._deadline = time.monotonic() + self.timeout
        if self._proc is None:
            return
        try:
            data = pickle.dumps([replace(job, path=Path(os.path.abspath(job.path))) for job in self._jobs],
                                protocol=pickle.HIGHEST_PROTOCOL)
        except Exception:  # a local function, a lambda, an open file...: drawn here
            self.close()
            return

        def send(stream=self._proc.stdin):
            try:
                stream.write(data)
            except (OSError, ValueError):
                pass  # the worker is gone: finish() draws its jobs here
            finally:
                try:
                    stream.close()
                except (OSError, ValueError):
                    pass  # broken pipe on the flush: the same

        self._proc.stdin = None  # the sender's from now on (communicate() would flush it)
        self._sender = threading.Thread(target=send, name="judderlab-plot-send", daemon=True)
        self._sender.start()

    def finish(self) -> list[Path]:
        """Wait for the submitted jobs, at most until ``timeout`` seconds after ``submit``
        (then the worker is ended); draw here each one the worker did not write.
        Returns the PNGs' paths in the order of the jobs."""
        done = set()
        proc = self._proc
        if proc is not None:
            if self._deadline is None:  # finish() without submit(): no jobs, the worker's stdin ends
                self._deadline = time.monotonic() + self.timeout
            if self._sender is None and proc.stdin is not None:
                try:
                    proc.stdin.close()
                except (OSError, ValueError):
                    pass
                proc.stdin = None
            out, timed_out = b"", False
            if self._sender is not None:
                self._sender.join(max(0.0, self._deadline - time.monotonic()))
                timed_out = self._sender.is_alive()
            if not timed_out:
                try:
                    out, _err = proc.communicate(timeout=max(0.0, self._deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    timed_out = True
            if timed_out:
                self._kill(proc)
                try:  # what it wrote before: the pipes end with the killed group
                    out, _err = proc.communicate(timeout=5.0)
                except (subprocess.TimeoutExpired, OSError, ValueError):
                    out = b""
            self.close()
            pids = {proc.pid}
            for line in out.decode("ascii", "replace").splitlines():
                word, _, index = line.partition(" ")
                if word == "written" and index.isdigit():
                    done.add(int(index))
                elif word == "fork" and index.isdigit():
                    pids.add(int(index))
            if timed_out and len(done) < len(self._jobs):
                from judderlab.progress import info

                info(f"note: the plot worker had not written the plots {self.timeout:g} s after they were "
                     "submitted; drawing them here")
                _remove_temporaries([job for k, job in enumerate(self._jobs) if k not in done], pids)
        jobs, self._jobs = self._jobs, []
        self._deadline = None
        for k, job in enumerate(jobs):
            if k not in done:
                job.run()
        return [Path(job.path) for job in jobs]

    @staticmethod
    def _kill(proc) -> None:
        """Kill the worker and the processes it forked (its own session), unless reaped."""
        if proc.returncode is None:  # not reaped yet: its pid, the group's id, is not reused
            try:
                if os.name == "posix":
                    import signal

                    os.killpg(proc.pid, signal.SIGKILL)  # the worker's own session: it and its forks
                else:
                    proc.kill()
            except OSError:
                pass  # gone already

    def close(self) -> None:
        """End the worker (and the processes it forked) if it still runs."""
        proc, self._proc = self._proc, None
        if proc is None:
            return
        self._kill(proc)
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


@contextmanager
def drawing(jobs: Iterable[PlotJob], worker: PlotWorker | None = None) -> Iterator[PlotWorker]:
    """The writers' use of a plot worker: ``jobs`` handed to ``worker`` (None: a worker that
    starts no process, so that :meth:`PlotWorker.finish` draws them here), the worker given
    to the body, which writes the other files and calls ``finish``; on any error in the
    body the worker is ended before the error leaves, so that it writes nothing into the
    folder the caller then removes."""
    plots = worker if worker is not None else PlotWorker(start=False)
    jobs = list(jobs)
    if jobs:
        plots.submit(jobs)
    try:
        yield plots
    except BaseException:
        plots.close()
        raise


def _remove_temporaries(jobs: list[PlotJob], pids: set[int]) -> None:
    """Remove the temporaries of ``jobs``' PNGs that the killed processes ``pids`` left
    (:func:`judderlab.atomic.write_atomic`'s own clean-up of dead writers' files would take a
    fork not yet reaped by its new parent for alive)."""
    from judderlab.atomic import _clean_stale

    for job in jobs:
        path = Path(os.path.abspath(job.path))
        _clean_stale(path.parent, path.name, dead=pids)


def _import_matplotlib() -> None:
    """What every job needs: the figure, the Agg canvas, the axes, colour bars, contours.

    Without the ``set()`` signature and docstring matplotlib composes for each Artist class
    as the class is made (``Artist._update_set_signature_and_docstring``: a quarter of the
    import's CPU time): nobody reads them in this process, and ``set()`` works without them
    (a subclass's ``set`` is then its base class's, which calls ``Artist.set`` as its own
    would). The PNGs are the same bytes (tests/unit/test_figure.py). The method is private:
    where a matplotlib has none, or the imports fail with the patch in place
    (AttributeError, TypeError: a version that calls or reads it otherwise), it is put
    back and the modules are imported as they are.
    """
    import matplotlib.artist

    artist = matplotlib.artist.Artist
    original = artist.__dict__.get("_update_set_signature_and_docstring")
    if original is not None:
        try:
            artist._update_set_signature_and_docstring = classmethod(lambda cls, *args, **kwargs: None)
            _import_drawing_modules()
            return  # the patch stays for the classes the drawing imports later
        except (AttributeError, TypeError):
            artist._update_set_signature_and_docstring = original
    _import_drawing_modules()


def _import_drawing_modules() -> None:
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
    from judderlab._cores import cores

    n = max(1, min(cores(), len(jobs))) if hasattr(os, "fork") else 1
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
        os.write(1, f"fork {pid}\n".encode("ascii"))  # whose temporaries to remove if it is killed
    _run_jobs(jobs, here)
    for pid in forks:
        os.waitpid(pid, 0)
    sys.stderr.flush()
    os._exit(0)  # no teardown of matplotlib's modules: the command waits for this exit
