"""The report's figures drawn by a FigureBatch (its plot worker, as `judderlab report` runs
it) or in the process: the same page, byte for byte, and the same PNGs in the data."""

import numpy as np
import pytest

from judderlab.analysis.maps import MapAxis, MapResult
from judderlab.report.build import _rate_recording, _redraw_maps, build_report, draw_figures
from judderlab.report.model import ReportData, TraceData
from judderlab.report.plots import FigureBatch, FigurePNG, PendingPNG, _ReportFigureJob, figure_png, r_factor_figure
from judderlab.report.sections import all_sections


def _case(material, condition, R, verdict):
    return {"material": material, "condition": condition, "speed_rpm": 500.0, "R_Nms": R, "R_lin_Nms": R,
            "C_coupled_Nms": 0.033 - R, "C_free_Nms": 0.033, "damping_Nms": 0.033, "verdict": verdict,
            "margin_Nms": 0.10 - R, "marginal": False, "flag": "", "source": "test"}


@pytest.fixture(scope="module")
def map_dir(tmp_path_factory):
    """A saved 5 x 4 map run folder (growth changing sign across it, two stick-slip points)."""
    x, y = np.linspace(0.01, 0.4, 5), np.linspace(-0.02, 0.02, 4)
    growth = np.subtract.outer(y * 100.0, x * 5.0)  # (4, 5), negative to positive
    status = np.where(growth > 1.2, "stick-slip", "ok")
    result = MapResult(MapAxis("damping", "damping", x, "N*m*s/rad"), MapAxis("gradient", "gradient", y, "s/m"),
                       growth, np.abs(growth) * 1e-3, growth + 0.1, status, "disc.phi", {"preset": "bench"})
    folder = tmp_path_factory.mktemp("map")
    result.write(folder)
    return folder, result.summary()


def _data(map_dir):
    folder, summary = map_dir
    t = np.linspace(0.0, 4.3, 431)
    data = ReportData(created="2026-01-01T00:00:00+00:00", command="judderlab report (test)", bench_cases=[
        _case("F8", "60C", 0.334, "judder-prone"), _case("F9", "150C", -0.28, "low judder sensitivity")])
    data.bench_traces = [TraceData("F8", "60C", 500.0, 0.363, t, 0.1 * np.sin(50 * t), 5 * np.cos(50 * t),
                                   (0.4, 2.3), (2.36, 4.31))]
    data.maps.append({"directory": str(folder), "summary": summary, "png": b"saved map.png"})
    return data


def _page(data, batch=None):
    _redraw_maps(data)
    if batch is None:
        return build_report(data)
    return build_report(data, sections=draw_figures(batch, data, all_sections(data)))


@pytest.mark.parametrize("start", [True, False])
def test_the_batch_draws_the_same_page_as_the_process(map_dir, tmp_path, start, monkeypatch):
    here = _data(map_dir)
    page = _page(here)
    there = _data(map_dir)
    with FigureBatch(tmp_path, start=start) as batch:
        assert batch._worker.running == start
        if start:  # a figure the worker did not deliver would be drawn here: fail then (its process is not patched)
            monkeypatch.setattr(_ReportFigureJob, "run", lambda job: pytest.fail(f"{job.path} drawn by the caller"))
        assert page == _page(there, batch)
    assert page.count("data:image/png;base64,") == 4  # R factor, trace, growth and amplitude map
    for m_here, m_there in zip(here.maps, there.maps):  # the data holds the drawn PNGs, colour bars and all
        for key in ("png", "amplitude_png"):
            assert type(m_there[key]) is FigurePNG and m_there[key] == m_here[key]
            assert m_there[key].colorbars == m_here[key].colorbars and len(m_there[key].colorbars) == 1
    assert list(tmp_path.iterdir()) == []  # the batch's folder is removed


def test_a_figure_asked_for_in_a_batch_is_pending_until_finish(tmp_path):
    cases = [_case("F8", "60C", 0.334, "judder-prone")]
    with FigureBatch(tmp_path, start=False) as batch:
        pending = figure_png(r_factor_figure, cases)
        assert isinstance(pending, PendingPNG)
        with pytest.raises(IndexError):  # a marker the batch did not hand out is not replaced
            batch.resolve("<!--" + batch._marker + " 0-->")
        drawn = batch.png(pending)
        with pytest.raises(RuntimeError):
            batch.add(r_factor_figure, (cases,))
    assert drawn == figure_png(r_factor_figure, cases)  # after the batch: drawn at once, the same bytes


def test_a_rated_recording_gives_the_same_figures_in_a_batch(tmp_path, monkeypatch):
    """A launch recording given to the report is rated and its two plots drawn; in a batch
    the worker gets the launches and the worst launch's samples, and draws the same PNGs."""
    from judderlab.io import write
    from judderlab.launches.synth import LaunchSpec, synthetic_launch_record

    record, _ = synthetic_launch_record([LaunchSpec(10.0, 1.5, 10.0), LaunchSpec(50.0, 2.5, 11.0)], seed=1)
    path = write(tmp_path / "campaign.tdms", record)
    here, there = ReportData(), ReportData()
    _rate_recording(path, here, None)
    with FigureBatch(tmp_path, start=True) as batch:
        monkeypatch.setattr(_ReportFigureJob, "run", lambda job: pytest.fail(f"{job.path} drawn by the caller"))
        _rate_recording(path, there, None)
        assert all(isinstance(p, PendingPNG) for p in there.measured[0]["plots"].values())
        draw_figures(batch, there, [])
    assert list(here.measured[0]["plots"]) == ["amplitude_vs_temperature.png", "worst_launch.png"]
    for name, png in here.measured[0]["plots"].items():
        assert there.measured[0]["plots"][name] == png, name
