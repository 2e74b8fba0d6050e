"""ProgrammeResult.write's plots: drawn by the plot worker as `judderlab programme --out`
runs it, or in the process; the same files either way, the same pixels as the notebook's."""

import warnings

import numpy as np
import pytest

from judderlab.friction.materials import shipped_material_paths, load_material
from judderlab.programme.runner import run_programme


def _result():
    f6 = next(p for p in shipped_material_paths() if p.name.endswith("F6.toml"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_programme(load_material(f6), engagements=300, seed=3)


def test_the_plot_worker_writes_the_same_files_as_the_process(tmp_path, monkeypatch):
    from judderlab._figure import PlotJob, PlotWorker

    result = _result()
    here = result.write(tmp_path / "here")
    with PlotWorker() as worker:
        # a plot the worker did not deliver would be drawn here: fail then (its process is not patched)
        monkeypatch.setattr(PlotJob, "run", lambda job: pytest.fail(f"{job.path} drawn by the caller"))
        there = result.write(tmp_path / "worker", worker=worker)
    assert [p.relative_to(tmp_path / "here") for p in here] == [p.relative_to(tmp_path / "worker") for p in there]
    assert [p.name for p in here][-2:] == ["stages.png", "history.png"]
    for a, b in zip(here, there):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_run_folder_figures_are_the_notebook_plots():
    """stages_figure / history_figure (no pyplot; the worker gets only HISTORY_KEYS of the
    engagement columns) draw the pixels of result.plot() / result.plot_history()."""
    from dataclasses import replace

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from judderlab.programme.plots import HISTORY_KEYS, history_figure, stages_figure

    result = _result()
    slim = replace(result, engagements={k: result.engagements[k] for k in HISTORY_KEYS})
    for own, notebook in ((stages_figure(slim), result.plot()), (history_figure(slim), result.plot_history())):
        fig = notebook[0].figure
        fig.canvas.draw()
        own.canvas.draw()
        assert np.array_equal(np.asarray(own.canvas.buffer_rgba()), np.asarray(fig.canvas.buffer_rgba()))
        plt.close(fig)
