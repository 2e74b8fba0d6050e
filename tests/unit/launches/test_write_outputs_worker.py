"""write_outputs' plots: drawn by the plot worker as `judderlab rate --out` runs it, or in
the process; the same files either way, the same pixels as the notebook's plots."""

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


def test_the_plot_worker_writes_the_same_files_as_the_process(rated, tmp_path):
    from judderlab._figure import PlotWorker

    here = write_outputs([rated], tmp_path / "here")
    with PlotWorker() as worker:
        assert worker.running
        there = write_outputs([rated], tmp_path / "worker", worker=worker)
    assert [p.relative_to(tmp_path / "here") for p in here] == [p.relative_to(tmp_path / "worker") for p in there]
    assert [p.name for p in here] == ["launches.csv", "launches.json", "amplitude_vs_temperature.png",
                                      "worst_launch_four.png"]
    for a, b in zip(here, there):
        assert a.read_bytes() == b.read_bytes(), a.name


def _pixels(fig):
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba()).copy()


@pytest.mark.parametrize("number", [1, 4])
def test_run_folder_figures_are_the_notebook_plots(rated, number):
    """amplitude_temperature_figure / launch_trace_figure (no pyplot) of plot_view (the
    launches and, for a trace, only the samples it draws: far fewer than the record's)
    draw the pixels of rated.plot_amplitude_temperature() / rated.plot_launch(number)."""
    view = plot_view(rated, number)
    assert 0 < view.record.time.size < rated.record.time.size / 4
    notebook = rated.plot_launch(number)[0].figure
    assert np.array_equal(_pixels(launch_trace_figure(view, number)), _pixels(notebook))
    plt.close(notebook)
    notebook = rated.plot_amplitude_temperature().figure
    assert plot_view(rated).record is None
    assert np.array_equal(_pixels(amplitude_temperature_figure([plot_view(rated)])), _pixels(notebook))
    plt.close(notebook)
