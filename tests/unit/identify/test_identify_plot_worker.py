"""write_reports' mu(v) plot: drawn by the plot worker as `judderlab identify` runs it, or in
the process; the same files either way, the pixels of plot_conditions' figure."""

import io

import numpy as np
import pytest

from judderlab.cli import main


@pytest.fixture(scope="module")
def identified(tmp_path_factory):
    from judderlab.identify.pipeline import IdentifyOptions, identify_records

    rec = tmp_path_factory.mktemp("rec") / "rec.csv"
    assert main(["-q", "dyno-synth", "--material", "F8", "--condition", "60C", "--condition", "150C", "-n", "3",
                 "--out", str(rec)]) == 0
    return rec, identify_records([rec], IdentifyOptions())


def test_the_plot_worker_writes_the_same_files_as_the_process(identified, tmp_path, monkeypatch):
    from judderlab._figure import PlotJob, PlotWorker
    from judderlab.identify.pipeline import write_reports

    rec, result = identified
    here = write_reports(result, tmp_path / "here" / "m.toml", [rec], overwrite=False)
    with PlotWorker() as worker:
        # a plot the worker did not deliver would be drawn here: fail then (its process is not patched)
        monkeypatch.setattr(PlotJob, "run", lambda job: pytest.fail(f"{job.path} drawn by the caller"))
        assert worker.running
        there = write_reports(result, tmp_path / "worker" / "m.toml", [rec], overwrite=False, worker=worker)
    assert [p.name for p in here] == [p.name for p in there] == ["m_engagements.csv", "m_mu_v.png"]
    for a, b in zip(here, there):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_the_plot_has_the_pixels_of_the_figure(identified, tmp_path):
    from PIL import Image

    from judderlab.identify.pipeline import condition_curves, write_reports
    from judderlab.identify.plots import plot_conditions

    rec, result = identified
    png = write_reports(result, tmp_path / "m.toml", [rec], overwrite=False)[-1]
    buf = io.BytesIO()
    plot_conditions(condition_curves(result)).savefig(buf, format="png", dpi=150)  # the plot as saved before
    assert np.array_equal(np.asarray(Image.open(png)), np.asarray(Image.open(buf)))


def test_a_failure_after_the_plot_was_handed_over_ends_the_worker_and_leaves_no_folder(identified, tmp_path,
                                                                                       monkeypatch):
    """A CSV that exists (no overwrite) is refused after the plot went to the worker: the worker
    is ended before the error leaves, so it does not write the plot into its temporary folder
    again once that is removed."""
    import tempfile

    from judderlab._figure import PlotWorker
    from judderlab.errors import OutputExistsError
    from judderlab.identify.pipeline import write_reports

    rec, result = identified
    system = tmp_path / "system"
    system.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(system))  # the plot's temporary folder in here
    (tmp_path / "m_engagements.csv").write_text("mine\n")
    with PlotWorker() as worker:
        with pytest.raises(OutputExistsError):
            write_reports(result, tmp_path / "m.toml", [rec], overwrite=False, worker=worker)
        assert not worker.running
    assert list(system.iterdir()) == []
    assert (tmp_path / "m_engagements.csv").read_text() == "mine\n"
