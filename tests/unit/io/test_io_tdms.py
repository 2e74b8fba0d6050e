"""TDMS reader and writer (nptdms): round trips, waveform time, units, errors, chunks.

write_tdms stores float64 channels, so round trips compare with atol=0; converted
values with rel=1e-12 against factors from the unit definitions (1 rpm = 2*pi/60 rad/s).
"""

import math

import numpy as np
import pytest
from nptdms import ChannelObject, GroupObject, TdmsWriter

from judderlab.errors import InputFileError
from judderlab.io import read_tdms, write_tdms
from judderlab.io import tdms as tdmsio

RPM = 2 * math.pi / 60


def native_file(path, channels, group="Messung", extra_group=None):
    """Write ``{name: (values, unit or None, extra properties)}`` as a TDMS file."""
    objects = [GroupObject(group)]
    if extra_group:
        objects += [GroupObject(extra_group), ChannelObject(extra_group, "x", np.zeros(3))]
    for name, (values, unit, props) in channels.items():
        properties = dict(props)
        if unit is not None:
            properties["unit_string"] = unit
        objects.append(ChannelObject(group, name, np.asarray(values), properties=properties))
    with TdmsWriter(str(path)) as writer:
        writer.write_segment(objects)
    return path


def test_round_trip_is_exact(tmp_path, record, assert_same):
    path = write_tdms(tmp_path / "run.tdms", record)
    read, meta = read_tdms(path)
    assert_same(read, record, atol=0.0)
    assert meta["format"] == "tdms" and meta["group"] == "judderlab"
    assert meta["sample_rate"] == pytest.approx(50.0, rel=1e-12)


def test_writer_refuses_to_overwrite(tmp_path, record):
    path = write_tdms(tmp_path / "run.tdms", record)
    with pytest.raises(FileExistsError):
        write_tdms(path, record)
    write_tdms(path, record.slice(0, 5), overwrite=True)
    assert len(read_tdms(path)[0]) == 5


def test_waveform_time_and_units(tmp_path):
    wf = {"wf_start_offset": 2.0, "wf_increment": 0.02}
    path = native_file(tmp_path / "native.tdms", {
        "Drehzahl Motor": ([1500.0, 1499.0, 1498.5], "rpm", wf),
        "Drehzahl Schwungmasse": ([0.0, 10.0, 20.5], "U/min", wf),
        "Drehmoment": ([0.1, 0.2, 0.3], "kN*m", wf),
        "Temperatur": ([400.0, 401.0, 402.0], "K", wf),
    }, extra_group="Info")
    rec, meta = read_tdms(path)
    np.testing.assert_allclose(rec.time, [2.0, 2.02, 2.04], rtol=1e-12)
    np.testing.assert_allclose(rec.motor_speed, np.array([1500, 1499, 1498.5]) * RPM, rtol=1e-12)
    np.testing.assert_allclose(rec.disc_speed, np.array([0, 10, 20.5]) * RPM, rtol=1e-12)
    np.testing.assert_allclose(rec.torque, [100.0, 200.0, 300.0], rtol=1e-12)
    np.testing.assert_allclose(rec.temperature, [126.85, 127.85, 128.85], rtol=1e-12)
    assert meta["group"] == "Messung" and meta["channels"]["torque"] == "Drehmoment"


def test_group_selection(tmp_path, record):
    path = write_tdms(tmp_path / "run.tdms", record, group="dyno")
    assert read_tdms(path, group="dyno")[1]["group"] == "dyno"
    with pytest.raises(InputFileError, match="group 'bench' not found; groups found: 'dyno'"):
        read_tdms(path, group="bench")


def test_columns_selection(tmp_path, record):
    path = write_tdms(tmp_path / "run.tdms", record)
    rec, _ = read_tdms(path, columns=["torque"])
    assert rec.channels == ("time", "torque")
    np.testing.assert_array_equal(rec.torque, record.torque)


def test_nan_runs_reported(tmp_path):
    path = native_file(tmp_path / "nan.tdms", {
        "time": ([0, 1, 2, 3], "s", {}), "motor_speed": ([1, np.nan, np.nan, 1], None, {}),
        "disc_speed": ([0, 0, 0, np.inf], None, {}), "torque": ([1, 1, 1, 1], None, {}),
    })
    _, meta = read_tdms(path)
    assert meta["nonfinite"] == {"motor_speed": [(1, 3)], "disc_speed": [(3, 4)]}
    assert meta["units_assumed_si"] == ["motor_speed", "disc_speed", "torque"]


def test_missing_channel_lists_found(tmp_path):
    path = native_file(tmp_path / "run.tdms", {
        "time": ([0, 1], "s", {}), "motor_speed": ([1, 1], "rpm", {}), "M": ([1, 1], "N*m", {}),
    })
    with pytest.raises(InputFileError) as info:
        read_tdms(path)
    assert str(info.value).startswith(f"{path}: disc_speed: required channel not found")
    assert "channels found: 'time', 'motor_speed', 'M'" in str(info.value)


def test_missing_time_without_waveform(tmp_path):
    path = native_file(tmp_path / "run.tdms", {
        "motor_speed": ([1, 1], None, {}), "disc_speed": ([1, 1], None, {}),
        "torque": ([1, 1], None, {})})
    with pytest.raises(InputFileError, match="no waveform timing") as info:
        read_tdms(path)
    assert info.value.channel == "time" and info.value.file == str(path)


def test_duplicate_time_says_where(tmp_path):
    path = native_file(tmp_path / "run.tdms", {
        "t": ([0, 0.02, 0.04, 0.04], "s", {}), "motor_speed": ([1] * 4, None, {}),
        "disc_speed": ([1] * 4, None, {}), "torque": ([1] * 4, None, {})})
    with pytest.raises(InputFileError, match=r"duplicate time at sample 3 \(t = 0.04 s"):
        read_tdms(path)
    with pytest.raises(InputFileError) as info:
        read_tdms(path)
    assert str(info.value).startswith(f"{path}: t: ")


def test_wrong_unit_names_channel(tmp_path):
    path = native_file(tmp_path / "run.tdms", {
        "time": ([0, 1], "s", {}), "motor_speed": ([1, 1], "N", {}),
        "disc_speed": ([1, 1], None, {}), "torque": ([1, 1], None, {})})
    with pytest.raises(InputFileError, match="expected an angular velocity") as info:
        read_tdms(path)
    assert str(info.value).startswith(f"{path}: motor_speed: unit 'N'")


def test_unequal_lengths(tmp_path):
    path = native_file(tmp_path / "run.tdms", {
        "time": ([0, 1, 2], "s", {}), "motor_speed": ([1, 1, 1], None, {}),
        "disc_speed": ([1, 1], None, {}), "torque": ([1, 1, 1], None, {})})
    with pytest.raises(InputFileError, match="channel has 2 samples, others have 3") as info:
        read_tdms(path)
    assert info.value.channel == "disc_speed"


def test_empty_and_unreadable_files(tmp_path):
    empty = tmp_path / "empty.tdms"
    empty.write_bytes(b"")
    with pytest.raises(InputFileError, match="empty file") as info:
        read_tdms(empty)
    assert info.value.file == str(empty)
    no_samples = native_file(tmp_path / "zero.tdms", {
        "time": ([], "s", {}), "motor_speed": ([], None, {}), "disc_speed": ([], None, {}),
        "torque": ([], None, {})})
    with pytest.raises(InputFileError, match="empty file: no data samples") as info:
        read_tdms(no_samples)
    assert str(info.value).startswith(f"{no_samples}: time: ")
    garbage = tmp_path / "garbage.tdms"
    garbage.write_bytes(b"this is not a TDMS file at all" * 10)
    with pytest.raises(InputFileError, match="not a readable TDMS file") as info:
        read_tdms(garbage)
    assert info.value.file == str(garbage)
    with pytest.raises(InputFileError, match="cannot open"):
        read_tdms(tmp_path / "absent.tdms")


def test_chunks_read_blockwise(tmp_path, make_record):
    record = make_record(n=1000)
    path = write_tdms(tmp_path / "long.tdms", record)
    source = tdmsio._TdmsSource(path, None, None, ["torque", "condition"])
    blocks = list(source.blocks(block_rows=300))
    assert [o for _, o in blocks] == [0, 300, 600, 900]
    chunks = list(tdmsio.iter_chunks(path, chunk_seconds=4.0, columns=["torque", "condition"]))
    assert [len(c) for c, _ in chunks] == [200] * 5
    np.testing.assert_array_equal(np.concatenate([c.condition for c, _ in chunks]),
                                  record.condition)
