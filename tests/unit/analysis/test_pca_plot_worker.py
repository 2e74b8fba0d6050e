"""PCAResult.write's biplot: drawn by the plot worker as `judderlab pca --out` runs it, or
in the process; the same files either way, the same pixels as the notebook's plot."""

import numpy as np
import pytest

from judderlab.analysis.pca import RValue, pca_figure, pca_r_values

# this small synthetic biplot is too crowded for tight_layout, which says so and leaves the
# layout as it is: in every figure alike, which is what is compared
pytestmark = pytest.mark.filterwarnings("ignore:Tight layout not applied")


def _result():
    rng = np.random.default_rng(3)
    values = [RValue(m, c, src, r0 + 0.1 * k + rng.normal(0, 0.01))
              for m, r0 in (("F6", 0.05), ("F8", 0.2), ("F9", -0.1))
              for src in ("bench", "simulation")
              for k, c in enumerate(("60C", "150C", "250C"))]
    return pca_r_values(values)


def test_the_plot_worker_writes_the_same_files_as_the_process(tmp_path, monkeypatch):
    from judderlab._figure import PlotJob, PlotWorker

    result = _result()
    here = result.write(tmp_path / "here")
    with PlotWorker() as worker:
        # a plot the worker did not deliver would be drawn here: fail then (its process is not patched)
        monkeypatch.setattr(PlotJob, "run", lambda job: pytest.fail(f"{job.path} drawn by the caller"))
        assert worker.running
        there = result.write(tmp_path / "worker", worker=worker)
    assert [p.name for p in here] == [p.name for p in there] == ["pca.json", "scores.csv", "pca.png"]
    for a, b in zip(here, there):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_the_run_folder_figure_is_the_notebook_plot():
    """pca_figure (no pyplot) draws the pixels of result.plot() laid out by tight_layout."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    result = _result()
    notebook = result.plot().figure
    notebook.tight_layout()
    own = pca_figure(result)
    for fig in (notebook, own):
        fig.canvas.draw()
    assert np.array_equal(np.asarray(own.canvas.buffer_rgba()), np.asarray(notebook.canvas.buffer_rgba()))
    plt.close(notebook)
