"""MDF4 reader and writer (asammdf, optional): round trips, units, errors, chunks.

Skipped when asammdf is not installed.  write_mdf4 stores float64 signals and a float64
time master, so round trips compare with atol=0; converted values with rel=1e-12.
"""

import gc
import math

import numpy as np
import pytest

from judderlab.errors import InputFileError
from judderlab.io import iter_chunks, read, read_mdf4, write_mdf4

asammdf = pytest.importorskip("asammdf")

RPM = 2 * math.pi / 60


def native_file(path, signals, timestamps):
    """Write ``{name: (values, unit)}`` on one time base as MDF 4.10."""
    mdf = asammdf.MDF(version="4.10")
    mdf.append([asammdf.Signal(np.asarray(v, dtype=np.float64), np.asarray(timestamps, float),
                               name=n, unit=u or "") for n, (v, u) in signals.items()])
    mdf.save(str(path), overwrite=True)
    mdf.close()
    return path


def test_round_trip_is_exact(tmp_path, record, assert_same):
    path = write_mdf4(tmp_path / "run.mf4", record)
    rec, meta = read_mdf4(path)
    assert_same(rec, record, atol=0.0)
    assert meta["format"] == "mdf4" and meta["units"]["torque"] == "N*m"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mf4"]


def test_writer_refuses_to_overwrite(tmp_path, record):
    path = write_mdf4(tmp_path / "run.mf4", record)
    with pytest.raises(FileExistsError):
        write_mdf4(path, record)


def test_units_converted_exactly(tmp_path):
    path = native_file(tmp_path / "native.mf4", {
        "n_motor": ([1500.0, 1499.25], "rpm"), "n_disc": ([0.0, 3.5], "1/min"),
        "clutch_torque": ([0.125, 0.25], "kNm"), "clamp_force": ([1.8, 1.75], "kN"),
        "Temperatur": ([212.0, 302.0], "degF")}, [0.0, 0.02])
    rec, meta = read_mdf4(path)
    np.testing.assert_allclose(rec.motor_speed, np.array([1500, 1499.25]) * RPM, rtol=1e-12)
    np.testing.assert_allclose(rec.disc_speed, np.array([0, 3.5]) * RPM, rtol=1e-12)
    np.testing.assert_allclose(rec.torque, [125.0, 250.0], rtol=1e-12)
    np.testing.assert_allclose(rec.normal_force, [1800.0, 1750.0], rtol=1e-12)
    np.testing.assert_allclose(rec.temperature, [100.0, 150.0], rtol=1e-12)
    np.testing.assert_array_equal(rec.time, [0.0, 0.02])
    assert meta["channels"]["torque"] == "clutch_torque"


def test_missing_channel_lists_found(tmp_path):
    path = native_file(tmp_path / "run.mf4", {"motor_speed": ([1, 1], "rpm"),
                                              "Moment": ([1, 2], "N*m")}, [0, 1])
    with pytest.raises(InputFileError) as info:
        read_mdf4(path)
    assert str(info.value).startswith(f"{path}: disc_speed: required channel not found")
    assert "'motor_speed', 'Moment'" in str(info.value)


def test_duplicate_time_and_nan_runs(tmp_path):
    signals = {"motor_speed": ([1, 1, 1], None), "disc_speed": ([1, np.nan, 1], None),
               "torque": ([1, 1, 1], None)}
    _, meta = read_mdf4(native_file(tmp_path / "nan.mf4", signals, [0, 1, 2]))
    assert meta["nonfinite"] == {"disc_speed": [(1, 2)]}
    path = native_file(tmp_path / "dup.mf4", signals, [0, 1, 1])
    with pytest.raises(InputFileError, match=r"duplicate time at sample 2 \(t = 1.0 s") as info:
        read_mdf4(path)
    assert info.value.file == str(path) and info.value.channel == "(master time)"


def test_different_time_bases(tmp_path):
    mdf = asammdf.MDF(version="4.10")
    mdf.append([asammdf.Signal(np.ones(3), np.arange(3.0), name="motor_speed"),
                asammdf.Signal(np.ones(3), np.arange(3.0), name="disc_speed")])
    mdf.append([asammdf.Signal(np.ones(4), np.arange(4.0) / 2, name="torque")])
    path = tmp_path / "bases.mf4"
    mdf.save(str(path))
    mdf.close()
    with pytest.raises(InputFileError, match="different time base") as info:
        read_mdf4(path)
    assert info.value.channel == "torque"


def test_wrong_unit_names_channel(tmp_path):
    path = native_file(tmp_path / "run.mf4", {"motor_speed": ([1, 1], "rpm"),
                                              "disc_speed": ([1, 1], "rpm"),
                                              "torque": ([1, 1], "bar")}, [0, 1])
    with pytest.raises(InputFileError, match="expected a torque") as info:
        read_mdf4(path)
    assert str(info.value).startswith(f"{path}: torque: unit 'bar'")


# asammdf's MDF4.__del__ fails on an object whose opening failed; collect it here
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_empty_and_unreadable_files(tmp_path):
    empty = tmp_path / "empty.mf4"
    empty.write_bytes(b"")
    with pytest.raises(InputFileError, match="empty file") as info:
        read_mdf4(empty)
    assert info.value.file == str(empty)
    garbage = tmp_path / "garbage.mf4"
    garbage.write_bytes(b"MDF     4.10    " + b"\x00" * 100)
    with pytest.raises(InputFileError, match="not a readable MDF file|empty file") as info:
        read_mdf4(garbage)
    assert info.value.file == str(garbage)
    with pytest.raises(InputFileError, match="cannot open"):
        read_mdf4(tmp_path / "absent.mf4")
    gc.collect()


def test_dispatch_and_chunks(tmp_path, make_record):
    record = make_record(n=500)
    path = write_mdf4(tmp_path / "long.mf4", record)
    np.testing.assert_array_equal(read(path)[0].torque, record.torque)
    chunks = list(iter_chunks(path, chunk_seconds=2.0, columns=["disc_speed"]))
    assert [len(c) for c, _ in chunks] == [100] * 5
    assert [m["first_sample"] for _, m in chunks] == [0, 100, 200, 300, 400]
