"""Input classification and the readers of saved bench runs."""

import json
from types import SimpleNamespace

import numpy as np
import pytest

from judderlab.errors import InputFileError
from judderlab.report.inputs import classify, load_bench_dir, read_trace_csv


def test_classify_by_kind(tmp_path):
    from judderlab.friction.materials import shipped_material_paths

    assert classify(shipped_material_paths()[0]) == "material"
    (tmp_path / "rec.tdms").write_bytes(b"")
    assert classify(tmp_path / "rec.tdms") == "record"
    run = tmp_path / "bench"
    run.mkdir()
    (run / "bench_cases.json").write_text("[]")
    assert classify(run) == "bench-dir"


@pytest.mark.parametrize("name, content, message", [
    ("notes.txt", "x", "unknown input kind '.txt'"),
    ("vehicle.toml", "mass = 1", "material file"),
])
def test_unknown_inputs_are_named_errors(tmp_path, name, content, message):
    p = tmp_path / name
    p.write_text(content)
    with pytest.raises(InputFileError, match=message) as err:
        classify(p)
    assert str(p) in str(err.value)


def test_plain_directory_and_missing_path_are_refused(tmp_path):
    with pytest.raises(InputFileError, match="saved by a judderlab command"):
        classify(tmp_path)
    with pytest.raises(InputFileError, match="no such file"):
        classify(tmp_path / "missing")


def test_trace_csv_round_trip(tmp_path):
    from judderlab.bench.result import EngagementTrace

    t = np.linspace(0.0, 1.0, 11)
    windows = SimpleNamespace(coupled=(0.4, 2.3), free=(2.36, 4.31))
    tr = EngagementTrace("F8", "60C", 500.0, 0.363, t, np.sin(t), np.cos(t), t * 0, t * 0 + 1800, t * 0 + 4.4,
                         t * 0 - 1, windows, 2.2)
    path = tmp_path / "01_F8_60C_500rpm.csv"
    path.write_text(tr.to_csv_text())
    back = read_trace_csv(path)
    assert (back.material, back.condition, back.speed_rpm, back.damping) == ("F8", "60C", 500.0, 0.363)
    np.testing.assert_array_equal(back.angle, np.sin(t))  # repr(float) round-trips exactly
    assert back.coupled == (0.4, 2.2) and back.free == (2.36, 4.31)


def test_bench_dir_records_need_the_summary_keys(tmp_path):
    (tmp_path / "bench_cases.json").write_text(json.dumps([{"material": "F8"}]))
    with pytest.raises(InputFileError, match="record 0 has no 'condition'"):
        load_bench_dir(tmp_path)
