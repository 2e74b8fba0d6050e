"""write_launch_dir: the run folder of `judderlab launch --out`, written from a notebook."""

import json

import pytest

from judderlab.errors import OutputError
from judderlab.friction.laws import LinearFriction
from judderlab.report.inputs import classify
from judderlab.vehicle import load_vehicle, simulate_launches
from judderlab.vehicle.launch import LaunchCase
from judderlab.vehicle.rundir import write_launch_dir


def test_a_launch_folder_the_report_reads(tmp_path):
    results = simulate_launches(load_vehicle("c180"), [LaunchCase(LinearFriction(0.43, -0.0015), label="law")])
    out = tmp_path / "launch-out"
    written = write_launch_dir(out, results)
    assert sorted(p.relative_to(out).as_posix() for p in written) == [
        "launches.json", "plots/01_law.png", "run.json", "series/01_law.csv"]
    assert classify(out) == "run-dir:judderlab launch"
    info = json.loads((out / "run.json").read_text())
    assert info["preset"] == "c180" and info["cases"] == [{"label": "law", "law": results[0].law}]
    assert json.loads((out / "launches.json").read_text()) == json.loads(json.dumps(
        [r.to_dict() for r in results], default=lambda v: v.tolist()))
    with pytest.raises(OutputError) as err:  # a finished run is replaced only with overwrite
        write_launch_dir(out, results)
    assert err.value.field == "out"


def test_the_plot_worker_writes_the_same_folder_and_the_figure_fits(tmp_path, monkeypatch):
    """With a plot worker (as `judderlab launch --out` runs it) the folder holds the same
    files, byte for byte, in the same order as drawn in the process; the launch figure's
    fixed margins (LAUNCH_MARGINS, in place of tight_layout) keep every text of a rated
    launch's two-line title, legends and labels inside the figure and the panels apart."""
    from judderlab._figure import PlotJob, PlotWorker
    from judderlab.vehicle.plots import launch_figure

    results = simulate_launches(load_vehicle("c180"), [LaunchCase(LinearFriction(0.43, -0.0015), label="a"),
                                                       LaunchCase(LinearFriction(0.30, -0.004), label="b")])
    here = write_launch_dir(tmp_path / "here", results)
    with PlotWorker() as worker:
        # a plot the worker did not deliver would be drawn here: fail then (its process is not patched)
        monkeypatch.setattr(PlotJob, "run", lambda job: pytest.fail(f"{job.path} drawn by the caller"))
        there = write_launch_dir(tmp_path / "worker", results, worker=worker)
    assert [p.relative_to(tmp_path / "here") for p in here] == [p.relative_to(tmp_path / "worker") for p in there]
    for a, b in zip(here, there):
        assert a.read_bytes() == b.read_bytes(), a.name
    for r in results:
        fig = launch_figure(r)
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        upper, lower = (ax.get_tightbbox(renderer) for ax in fig.axes)
        for box in (upper, lower):  # half a pixel of rounding
            assert box.x0 >= -0.5 and box.y0 >= -0.5 and box.x1 <= fig.bbox.x1 + 0.5 and box.y1 <= fig.bbox.y1 + 0.5
        assert upper.y0 >= lower.y1 - 0.5
    assert "\n" in launch_figure(results[0]).axes[0].get_title()  # a rated launch's two-line title was checked


def test_the_worker_is_sent_only_what_the_plot_draws():
    """plot_view keeps the series plot_launch draws (LAUNCH_PLOT_SERIES) and drops the events:
    the same pixels from a pickle less than half the whole result's."""
    import pickle

    import numpy as np

    from judderlab.vehicle.plots import LAUNCH_PLOT_SERIES, launch_figure, plot_view

    r = simulate_launches(load_vehicle("c180"), [LaunchCase(LinearFriction(0.43, -0.0015), label="a")])[0]
    view = plot_view(r)
    assert set(view.series) == set(LAUNCH_PLOT_SERIES) and view.events == [] and r.events
    assert len(pickle.dumps(view)) < 0.5 * len(pickle.dumps(r))
    whole, slim = launch_figure(r), launch_figure(view)
    whole.canvas.draw()
    slim.canvas.draw()
    assert np.array_equal(np.asarray(whole.canvas.buffer_rgba()), np.asarray(slim.canvas.buffer_rgba()))
