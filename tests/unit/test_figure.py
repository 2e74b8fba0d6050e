"""judderlab._figure: figures without pyplot, and the worker process that draws them beside the work.

The worker draws the same figures with the same code, so its PNGs are compared with the
ones drawn in the test's process byte for byte (no tolerance: Agg and the PNG writer are
deterministic). A job the worker does not deliver (dead, hung past the deadline, not
picklable) must be drawn by the caller, and an error of the drawing must reach the caller;
no process of the worker may outlive it.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from judderlab import _figure
from judderlab._figure import PlotJob, PlotWorker, new_figure, save_png
from judderlab.analysis.maps import MapAxis, MapResult, map_figure


def _result(n=8):
    x = np.linspace(0.01, 0.4, n)  # damping [N m s/rad]
    y = np.linspace(-0.02, 0.02, n)  # gradient [s/m]
    X, Y = np.meshgrid(x, y)
    linear = -400.0 * Y - 5.0 * X  # [1/s]
    stick = linear > 2.0
    return MapResult(MapAxis("damping", "brake.damping", x, "N m s/rad"),
                     MapAxis("gradient", "clutch.friction.gradient", y, "s/m"),
                     np.where(stick, 0.07, linear), np.where(linear > 0, 1.0 + 0.01 * linear, 0.0), linear,
                     np.where(stick, "stick-slip", "ok").astype(object), "disc.phi", {"preset": "bench"})


def _jobs(folder, result=None):
    result = result if result is not None else _result()
    return [PlotJob(map_figure, (result, "growth_sim"), folder / "map.png"),
            PlotJob(map_figure, (result, "amplitude"), folder / "map_amplitude.png")]


def _drawn_here(folder, result=None):
    folder.mkdir()
    for job in _jobs(folder, result):
        job.run()
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_new_figure_is_on_the_agg_canvas_without_pyplot(tmp_path):
    fig = new_figure(figsize=(2.0, 1.5))
    fig.add_subplot().plot([0, 1], [1, 0])
    assert type(fig.canvas).__name__ == "FigureCanvasAgg"
    path = save_png(fig, tmp_path / "a.png", dpi=50)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert os.listdir(tmp_path) == ["a.png"]  # no temporary left beside it


def test_the_worker_writes_the_same_pngs_and_the_caller_draws_none(tmp_path, monkeypatch):
    here = _drawn_here(tmp_path / "here")
    out = tmp_path / "worker"
    out.mkdir()
    with PlotWorker() as worker:
        assert worker.running
        worker.submit(_jobs(out))

        def not_here(self):
            raise AssertionError(f"{self.path.name} drawn by the caller, not by the worker")

        monkeypatch.setattr(PlotJob, "run", not_here)  # the worker's process is not patched
        written = worker.finish()
        assert not worker.running
    assert [p.name for p in written] == ["map.png", "map_amplitude.png"]
    assert {p.name: p.read_bytes() for p in sorted(out.iterdir())} == here


def test_a_dead_worker_s_jobs_are_drawn_by_the_caller(tmp_path):
    here = _drawn_here(tmp_path / "here")
    out = tmp_path / "worker"
    out.mkdir()
    worker = PlotWorker()
    worker._proc.kill()  # the worker dies before it gets its jobs
    worker._proc.wait()
    worker.submit(_jobs(out))
    worker.finish()
    assert {p.name: p.read_bytes() for p in sorted(out.iterdir())} == here


def test_without_a_process_the_jobs_are_drawn_here(tmp_path):
    here = _drawn_here(tmp_path / "here")
    out = tmp_path / "none"
    out.mkdir()
    worker = PlotWorker(start=False)
    assert not worker.running
    worker.submit(_jobs(out))
    assert [p.name for p in worker.finish()] == ["map.png", "map_amplitude.png"]
    assert {p.name: p.read_bytes() for p in sorted(out.iterdir())} == here


def test_an_error_of_the_drawing_reaches_the_caller_and_leaves_no_file(tmp_path):
    with PlotWorker() as worker:
        worker.submit([PlotJob(map_figure, (_result(), "no such quantity"), tmp_path / "map.png")])
        with pytest.raises(KeyError, match="no such quantity"):
            worker.finish()
    assert os.listdir(tmp_path) == []


def _group_gone(pgid):
    """Whether no process of the group ``pgid`` is left (POSIX; elsewhere not checked)."""
    if os.name != "posix":
        return True
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return True
    return False


def test_leaving_the_context_ends_an_unfinished_worker(tmp_path):
    with PlotWorker() as worker:
        pgid = worker._proc.pid  # its own session: the group's id is its pid
        worker.submit(_jobs(tmp_path))
    assert not worker.running
    assert _group_gone(pgid)  # the worker and any copy it forked: no process left behind


def test_finish_without_jobs_ends_the_worker_s_input(tmp_path):
    with PlotWorker(timeout=60.0) as worker:
        proc = worker._proc
        t0 = time.monotonic()
        assert worker.finish() == []
    # the worker read the end of its input and left by itself (a killed one: -9), long
    # before the timeout (it needs about 1 s to import matplotlib; 30 s: a loaded machine)
    assert proc.returncode == 0
    assert time.monotonic() - t0 < 30.0


def test_a_worker_that_never_answers_is_ended_at_the_deadline_and_its_jobs_drawn_here(tmp_path, monkeypatch,
                                                                                        capsys):
    result = _result(120)  # its pickle (0.46 MB) more than a pipe holds (64 kB): the sender waits for the reader
    here = _drawn_here(tmp_path / "here", result)
    out = tmp_path / "worker"
    out.mkdir()
    # reads its jobs late (after 1.5 s), then neither draws nor exits
    monkeypatch.setattr(_figure, "_BOOT", "import sys, time; time.sleep(1.5); sys.stdin.buffer.read(); "
                                          "time.sleep(600)")
    timeout = 2.0
    started = []
    run = PlotJob.run

    def timed_run(self):
        started.append(time.monotonic())
        run(self)

    monkeypatch.setattr(PlotJob, "run", timed_run)
    with PlotWorker(timeout=timeout) as worker:
        pgid = worker._proc.pid
        t0 = time.monotonic()
        worker.submit(_jobs(out, result))
        worker.finish()
    assert {p.name: p.read_bytes() for p in sorted(out.iterdir())} == here
    # drawn here from the deadline on: one deadline from submit, not one per stage of the
    # wait (a wait for the pipe, then another for the answer: 3.5 s here); 1.5 s: the kill
    # and the reaping (milliseconds) on a loaded machine
    assert timeout <= started[0] - t0 < timeout + 1.5
    assert _group_gone(pgid)
    assert "note: the plot worker had not written the plots 2 s after" in capsys.readouterr().err


def test_jobs_that_cannot_be_pickled_are_drawn_here(tmp_path):
    here = _drawn_here(tmp_path / "here")
    out = tmp_path / "worker"
    out.mkdir()

    def draw(result, quantity):  # a local function: not picklable
        return map_figure(result, quantity)

    with PlotWorker() as worker:
        pgid = worker._proc.pid
        worker.submit([PlotJob(draw, job.args, job.path) for job in _jobs(out)])
        assert not worker.running and _group_gone(pgid)  # ended at once, not left to time out
        assert [p.name for p in worker.finish()] == ["map.png", "map_amplitude.png"]
    assert {p.name: p.read_bytes() for p in sorted(out.iterdir())} == here


def test_the_worker_gets_absolute_paths_and_the_caller_its_own(tmp_path, monkeypatch):
    here = _drawn_here(tmp_path / "here")
    (tmp_path / "worker").mkdir()
    monkeypatch.chdir(tmp_path)
    with PlotWorker() as worker:
        worker.submit(_jobs(Path("worker")))
        monkeypatch.chdir(tmp_path / "here")  # the worker's current directory is not the caller's
        assert worker.finish() == [Path("worker/map.png"), Path("worker/map_amplitude.png")]
    assert {p.name: p.read_bytes() for p in sorted((tmp_path / "worker").iterdir())} == here


def test_no_worker_for_a_frozen_executable(monkeypatch):
    monkeypatch.setattr(sys, "frozen", True, raising=False)
    worker = PlotWorker()
    assert not worker.running


def _boot_path(root, cwd):
    """sys.path of a worker started with ``root`` as its judderlab folder (its boot, up to the import)."""
    code = _figure._BOOT.split("from judderlab._figure")[0] + "print(repr(sys.path))"
    text = subprocess.run([sys.executable, "-c", code, str(root)], capture_output=True, text=True, check=True,
                          cwd=cwd).stdout
    return eval(text)  # a list of str, printed by repr


def test_the_worker_s_path_keeps_the_standard_library_first(tmp_path):
    plain = eval(subprocess.run([sys.executable, "-c", "import sys; print(repr(sys.path))"], capture_output=True,
                                text=True, check=True, cwd=tmp_path).stdout)
    std = os.path.dirname(os.__file__)
    # a folder already on the path (the one holding this judderlab): the path as it was, without ''
    root = str(Path(_figure.__file__).resolve().parent.parent)
    if root in plain:
        assert _boot_path(root, tmp_path) == [p for p in plain if p]
    # a folder not on it: after the standard library's entries, before site-packages
    path = _boot_path(tmp_path / "elsewhere", tmp_path)
    assert "" not in path and path.count(str(tmp_path / "elsewhere")) == 1
    k = path.index(str(tmp_path / "elsewhere"))
    assert std in path[:k]
    assert not any(p == std or p.startswith(std + os.sep) for p in path[k + 1:]
                   if os.path.basename(p) not in ("site-packages", "dist-packages"))
    assert [p for p in path if p != str(tmp_path / "elsewhere")] == [p for p in plain if p]


def test_a_matplotlib_that_needs_the_set_signature_gets_a_normal_import():
    import matplotlib.artist

    if "__init_subclass__" not in matplotlib.artist.Artist.__dict__:
        pytest.skip("this matplotlib's Artist has no __init_subclass__ to wrap")
    # a matplotlib whose class creation reads what _update_set_signature_and_docstring made
    # (the patch's no-op leaves nothing): the worker's import falls back to the normal one
    code = """\
import matplotlib.artist as artist
base = artist.Artist.__dict__["__init_subclass__"].__func__
def init_subclass(cls, **kwargs):
    base(cls, **kwargs)
    if "set" in cls.__dict__:
        cls.set.__signature__
artist.Artist.__init_subclass__ = classmethod(init_subclass)
from judderlab._figure import _import_matplotlib
_import_matplotlib()
import matplotlib.figure, matplotlib.lines
print(matplotlib.lines.Line2D.set.__signature__ is not None)
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "True"


def test_the_temporaries_of_a_worker_killed_at_the_deadline_are_removed(tmp_path, monkeypatch):
    out = tmp_path / "worker"
    out.mkdir()
    # a worker whose forked copy hangs in the middle of writing map.png (its temporary made
    # as judderlab.atomic.write_atomic names it): the copy is killed with the worker, and a
    # killed fork is not yet reaped by its new parent when the caller draws the map itself
    boot = ("import os, pickle, sys, time\n"
            "jobs = pickle.loads(sys.stdin.buffer.read())\n"
            "pid = os.fork()\n"
            "if pid == 0:\n"
            "    open(os.path.join(os.path.dirname(jobs[0].path), f'.map.png.{os.getpid()}-x1y2z3w4.tmp'), 'wb').close()\n"
            "    time.sleep(600)\n"
            "os.write(1, f'fork {pid}\\n'.encode())\n"
            "time.sleep(600)\n")
    monkeypatch.setattr(_figure, "_BOOT", boot)
    if not hasattr(os, "fork"):
        pytest.skip("no fork on this system")
    with PlotWorker(timeout=2.0) as worker:
        worker.submit(_jobs(out))
        assert [p.name for p in worker.finish()] == ["map.png", "map_amplitude.png"]
    assert sorted(os.listdir(out)) == ["map.png", "map_amplitude.png"]


def test_drawing_ends_the_worker_when_the_writer_fails_and_submits_no_empty_batch(tmp_path):
    """_figure.drawing, the writers' use of a worker: an error while the other files are
    written ends the worker (it must not write into the folder the caller then removes)
    and leaves; without jobs nothing is submitted and finish returns no paths."""
    worker = PlotWorker()
    with pytest.raises(OSError, match="disk full"):
        with _figure.drawing(_jobs(tmp_path), worker):
            assert worker.running
            raise OSError("disk full")
    assert not worker.running
    with _figure.drawing([], None) as plots:
        assert plots.finish() == []
    with _figure.drawing(_jobs(tmp_path / "here"), None) as plots:  # no worker given: drawn here
        written = plots.finish()
    assert [p.name for p in written] == [job.path.name for job in _jobs(tmp_path / "here")]
    assert all(p.is_file() for p in written)


def test_a_fixed_margins_figure_is_laid_out_where_its_texts_do_not_fit(tmp_path):
    """fixed_margins' figures are checked after their draw: one whose tick labels reach past
    the left edge is laid out with its layout engine and written again (nothing outside
    then); one that fits keeps its margins, and a figure without fixed margins is never
    laid out by save_png."""
    from judderlab._figure import fixed_margins, new_figure, overflows, save_png

    def figure(labels):
        fig = new_figure(figsize=(4, 3))
        fixed_margins(fig, {"left": 0.12, "right": 0.98, "bottom": 0.12, "top": 0.9}, "constrained")
        ax = fig.add_subplot()
        ax.plot([0, 1], [0, 1])
        ax.set_yticks([0, 1], labels)
        ax.set_title("t")
        return fig

    fits = figure(["0", "1"])
    save_png(fits, tmp_path / "fits.png")
    assert fits.get_layout_engine() is None and not overflows(fits)
    assert fits.axes[0].get_position().x0 == pytest.approx(0.12)
    wide = figure(["a label wider than its margin", "1"])
    wide.canvas.draw()
    assert overflows(wide)
    save_png(wide, tmp_path / "wide.png")
    assert wide.get_layout_engine() is not None and not overflows(wide)
    assert wide.axes[0].get_position().x0 > 0.25  # moved right of its labels
    plain = new_figure(figsize=(4, 3))
    ax = plain.add_subplot()
    ax.set_yticks([0, 1], ["a tick label far wider than the margin", "1"])
    save_png(plain, tmp_path / "plain.png")
    assert plain.get_layout_engine() is None and overflows(plain)  # as drawn: not this function's figure


def test_a_map_whose_axis_names_do_not_fit_its_margins_is_laid_out(tmp_path):
    """map_figure's fixed margins (MAP_MARGINS) with an x axis named at length (a model
    file's parameter described in full): its label reaches past the figure's edges, so
    save_png wraps it, lays the map out (tight_layout, as the margins stand for) and writes
    it again, nothing outside then; the usual names keep the margins."""
    from judderlab._figure import overflows
    from judderlab.analysis.maps import MAP_MARGINS

    usual = map_figure(_result(), "growth_sim")
    save_png(usual, tmp_path / "usual.png")
    assert usual.get_layout_engine() is None and usual.axes[0].get_position().x0 == pytest.approx(
        MAP_MARGINS["left"])
    r = _result()
    long_x = MapAxis("damping of the eddy-current brake between the disc and the ground of the judder bench",
                     "brake.damping", r.x.values, "N m s/rad")
    fig = map_figure(MapResult(long_x, r.y, *[getattr(r, f) for f in ("growth_sim", "amplitude", "growth_linear",
                                                                         "status", "column", "metadata")]),
                     "growth_sim")
    fig.canvas.draw()
    assert overflows(fig, _figure.DPI)
    save_png(fig, tmp_path / "long.png")
    assert type(fig.get_layout_engine()).__name__ == "TightLayoutEngine"
    assert not overflows(fig, _figure.DPI)  # the label wrapped, the axes moved up to make room
