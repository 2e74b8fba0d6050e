"""write_outputs' plots: drawn by the plot worker as `judderlab rate --out` runs it, or in
the process; the same files either way; what the notebook's plots draw, inside the figure."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from judderlab.launches.campaign import rate_record, write_outputs
from judderlab.launches.plots import amplitude_temperature_figure, launch_trace_figure, plot_view
from judderlab.launches.synth import drop_channel


@pytest.fixture(scope="module")
def rated(four):
    record, truth = four  # launch 4 not rated (accelerometer drop-out): its trace says why
    return rate_record(drop_channel(record, "longitudinal_acceleration", truth[3]["t_start_s"] + 0.5,
                                    truth[3]["t_start_s"] + 0.6), file="four.tdms")


def test_the_plot_worker_writes_the_same_files_as_the_process(rated, tmp_path, monkeypatch):
    from judderlab._figure import PlotJob, PlotWorker

    here = write_outputs([rated], tmp_path / "here")
    with PlotWorker() as worker:
        # a plot the worker did not deliver would be drawn here: fail then (its process is not patched)
        monkeypatch.setattr(PlotJob, "run", lambda job: pytest.fail(f"{job.path} drawn by the caller"))
        assert worker.running
        there = write_outputs([rated], tmp_path / "worker", worker=worker)
    assert [p.relative_to(tmp_path / "here") for p in here] == [p.relative_to(tmp_path / "worker") for p in there]
    assert [p.name for p in here] == ["launches.csv", "launches.json", "amplitude_vs_temperature.png",
                                      "worst_launch_four.png"]
    for a, b in zip(here, there):
        assert a.read_bytes() == b.read_bytes(), a.name


def _inside(fig):
    """Every text of every axes inside the figure (half a pixel of rounding), the panels apart."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [ax.get_tightbbox(renderer) for ax in fig.axes]
    for box in boxes:
        assert box.x0 >= -0.5 and box.y0 >= -0.5 and box.x1 <= fig.bbox.x1 + 0.5 and box.y1 <= fig.bbox.y1 + 0.5
    for upper, lower in zip(boxes, boxes[1:]):
        assert upper.y0 >= lower.y1 - 0.5


@pytest.mark.parametrize("number", [1, 4])
def test_run_folder_figures_fit_and_draw_what_the_notebook_plots_draw(rated, number):
    """amplitude_temperature_figure / launch_trace_figure (no pyplot, fixed margins in place
    of the constrained layout) keep every text inside the figure, for a rated launch and one
    not rated (its title says why); on plot_view (the launches and, for a trace, only the
    samples it draws: far fewer than the record's) they draw the lines of the notebook's
    rated.plot_launch(number) and the points of rated.plot_amplitude_temperature()."""
    view = plot_view(rated, number)
    assert 0 < view.record.time.size < rated.record.time.size / 4
    own = launch_trace_figure(view, number)
    _inside(own)
    notebook = rated.plot_launch(number)[0].figure
    for a, b in zip(own.axes, notebook.axes):
        assert a.get_title() == b.get_title()
        assert len(a.get_lines()) == len(b.get_lines()) > 0
        for la, lb in zip(a.get_lines(), b.get_lines()):
            assert np.array_equal(la.get_xydata(), lb.get_xydata(), equal_nan=True)  # launch 4: a drop-out
    plt.close(notebook)
    assert plot_view(rated).record is None
    own = amplitude_temperature_figure([plot_view(rated)])
    _inside(own)
    notebook = rated.plot_amplitude_temperature().figure
    for a, b in zip(own.axes[0].collections, notebook.axes[0].collections):
        assert np.array_equal(a.get_offsets(), b.get_offsets())
    plt.close(notebook)
