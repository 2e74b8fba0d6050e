"""judderlab._figure: figures without pyplot, and the worker process that draws them beside the work.

The worker draws the same figures with the same code, so its PNGs are compared with the
ones drawn in the test's process byte for byte (no tolerance: Agg and the PNG writer are
deterministic). A job the worker does not deliver must be drawn by the caller, and an
error of the drawing must reach the caller.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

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


def test_leaving_the_context_ends_an_unfinished_worker(tmp_path):
    with PlotWorker() as worker:
        proc = worker._proc
        worker.submit(_jobs(tmp_path))
    assert proc.returncode is not None  # ended and waited for: no process left behind
    assert not worker.running
