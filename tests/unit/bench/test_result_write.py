"""BenchResult.write: the run folder of `judderlab bench --out`, written from a notebook."""

import json

import pytest

from judderlab.bench.result import bench_run_info
from judderlab.bench.run import BenchCase, run_bench
from judderlab.errors import OutputError
from judderlab.friction.laws import LinearFriction
from judderlab.report.inputs import classify, load_bench_dir
from judderlab.units import RPM

LAW = "linear(mu0=0.5, slope=-0.003)"


@pytest.fixture(scope="module")
def result():
    return run_bench([BenchCase("law", LAW, LinearFriction(0.5, -0.003), 500 * RPM)], damping=0.066)


def test_the_folder_is_one_the_report_reads(result, tmp_path):
    out = tmp_path / "bench-out"
    written = result.write(out)
    names = sorted(p.relative_to(out).as_posix() for p in written)
    assert names == ["bench_cases.csv", "bench_cases.json", "plots/engagement_01_law_linear_mu0_0.5_slope_-0.003_500rpm.png",
                     "plots/r_factor.png", "run.json", "traces/01_law_linear_mu0_0.5_slope_-0.003_500rpm.csv"]
    assert all(p.is_file() for p in written)
    assert classify(out) == "bench-dir"
    assert json.loads((out / "bench_cases.json").read_text()) == json.loads(json.dumps(result.to_records()))
    info = json.loads((out / "run.json").read_text())
    # the defaults come from the result: one material "law", 500 rpm, damping fixed at 0.066 N*m*s/rad
    assert info["command"] == "judderlab bench" and info["materials"] == ["law"]
    assert info["speeds_rad_s"] == [pytest.approx(500 * RPM, rel=1e-15)]
    assert info["damping_Nms"] == pytest.approx(0.066, rel=1e-15) and info["escalated"] is False
    assert load_bench_dir(out) is not None


def test_run_info_is_written_as_given_and_a_finished_run_is_kept(result, tmp_path):
    out = tmp_path / "bench-out"
    info = bench_run_info(["law"], laws=[LAW], speeds=[500 * RPM], damping=0.066, command_line="notebook")
    result.write(out, run_info=info)
    assert json.loads((out / "run.json").read_text()) == json.loads(json.dumps(info))
    with pytest.raises(OutputError) as err:  # a finished run folder is replaced only with overwrite
        result.write(out)
    assert err.value.field == "out"  # the library names its parameter, not the CLI's --out
    result.write(out, overwrite=True)
    assert json.loads((out / "run.json").read_text())["command_line"] == "judderlab bench"


def test_the_plot_worker_writes_the_same_folder(result, tmp_path, monkeypatch):
    """With a plot worker (as `judderlab bench --out` runs it) the folder holds the same
    files, byte for byte, in the same order as drawn in the process."""
    from judderlab._figure import PlotJob, PlotWorker

    here = result.write(tmp_path / "here")
    with PlotWorker() as worker:
        # a plot the worker did not deliver would be drawn here: fail then (its process is not patched)
        monkeypatch.setattr(PlotJob, "run", lambda job: pytest.fail(f"{job.path} drawn by the caller"))
        there = result.write(tmp_path / "worker", worker=worker)
    assert [p.relative_to(tmp_path / "here") for p in here] == [p.relative_to(tmp_path / "worker") for p in there]
    for a, b in zip(here, there):
        assert a.read_bytes() == b.read_bytes(), a.name
