"""CSV reader and writer: round trips, units, errors, NaN runs, chunks.

write_csv writes 17 significant digits, enough to give back every float64 exactly, so
the round trip is compared with atol=0.  Converted values are compared with rel=1e-12
against factors written out from the unit definitions (1 rpm = 2*pi/60 rad/s).
"""

import math
import os

import numpy as np
import pytest

from judderlab.errors import InputFileError
from judderlab.io import Record, read_csv, write_csv
from judderlab.io import csv as csvio
from judderlab.io.record import build, windows

RPM = 2 * math.pi / 60


def write_text(path, text):
    path.write_text(text, encoding="utf-8")
    return path


def test_round_trip_is_exact(tmp_path, record, assert_same):
    path = write_csv(tmp_path / "run.csv", record)
    read, meta = read_csv(path)
    assert_same(read, record, atol=0.0)
    assert meta["format"] == "csv" and meta["file"] == str(path)
    assert meta["sample_rate"] == pytest.approx(50.0, rel=1e-12)
    assert meta["n_samples"] == len(record) and meta["nonfinite"] == {}
    assert meta["units"]["motor_speed"] == "rad/s" and meta["units_assumed_si"] == []


def test_writer_refuses_to_overwrite_and_leaves_no_temporary(tmp_path, record):
    path = write_csv(tmp_path / "run.csv", record)
    before = path.read_bytes()
    with pytest.raises(FileExistsError, match="run.csv exists; not overwriting"):
        write_csv(path, record)
    assert path.read_bytes() == before
    write_csv(path, record.slice(0, 3), overwrite=True)
    assert len(read_csv(path)[0]) == 3
    assert os.listdir(tmp_path) == ["run.csv"]


CSV_RPM = "t,n_motor,n_disc,M,T_plate\n{units}0.0,1500,0,100,60\n0.02,1499.5,12.25,101.5,60.5\n"


@pytest.mark.parametrize("how", ["units row", "comment", "argument", "brackets"])
def test_units_converted_exactly(tmp_path, how):
    if how == "units row":
        text = CSV_RPM.format(units="s,rpm,U/min,kN*m,K\n")
    elif how == "comment":
        text = "# units: t=s, n_motor=rpm, n_disc=1/min, M=kN*m, T_plate=K\n" + \
            CSV_RPM.format(units="")
    elif how == "argument":
        text = CSV_RPM.format(units="")
    else:
        text = "t [s],n_motor [rpm],n_disc [rpm],M [kN*m],T_plate [K]\n" + \
            CSV_RPM.format(units="").split("\n", 1)[1]
    path = write_text(tmp_path / "run.csv", text)
    units = {"n_motor": "rpm", "disc_speed": "rpm", "M": "kN*m", "T_plate": "K"} \
        if how == "argument" else None
    rec, meta = read_csv(path, {"M": "torque", "T_plate": "temperature"}, units=units)
    np.testing.assert_allclose(rec.motor_speed, np.array([1500, 1499.5]) * RPM, rtol=1e-12)
    np.testing.assert_allclose(rec.disc_speed, np.array([0, 12.25]) * RPM, rtol=1e-12)
    np.testing.assert_allclose(rec.torque, [100e3, 101.5e3], rtol=1e-12)
    np.testing.assert_allclose(rec.temperature, [60 - 273.15, 60.5 - 273.15], rtol=1e-12)
    np.testing.assert_array_equal(rec.time, [0.0, 0.02])
    assert meta["channels"]["motor_speed"] == "n_motor"
    assert meta["units_source"] == how


def test_missing_units_assumed_si_and_reported(tmp_path):
    path = write_text(tmp_path / "run.csv", CSV_RPM.format(units=""))
    rec, meta = read_csv(path, {"M": "torque"})
    assert rec.motor_speed[0] == 1500.0
    assert meta["units_assumed_si"] == ["time", "motor_speed", "disc_speed", "torque"]


def test_semicolon_delimiter_and_quoted_labels(tmp_path):
    text = 'time;motor_speed;disc_speed;torque;condition\n0;1;0;2;"60 C; new"\n1;1;1;0;b\n'
    rec, _ = read_csv(write_text(tmp_path / "run.csv", text), delimiter=";")
    np.testing.assert_array_equal(rec.condition, ["60 C; new", "b"])


def test_columns_selection_loads_only_those(tmp_path, record):
    path = write_csv(tmp_path / "run.csv", record)
    rec, meta = read_csv(path, columns=["torque", "temperature"])
    assert rec.channels == ("time", "torque", "temperature")
    assert set(meta["channels"]) == {"time", "torque", "temperature"}
    np.testing.assert_array_equal(rec.torque, record.torque)
    with pytest.raises(ValueError, match="unknown canonical channel"):
        read_csv(path, columns=["torq"])


def test_nan_and_inf_runs_are_reported_not_raised(tmp_path, record):
    torque = record.torque.copy()
    torque[10:13] = np.nan
    torque[50] = np.inf
    temperature = record.temperature.copy()
    temperature[-2:] = np.nan
    bad = Record(**{**{n: getattr(record, n) for n in record.channels},
                    "torque": torque, "temperature": temperature})
    rec, meta = read_csv(write_csv(tmp_path / "run.csv", bad))
    assert meta["nonfinite"] == {"torque": [(10, 13), (50, 51)],
                                 "temperature": [(len(record) - 2, len(record))]}
    assert np.isnan(rec.torque[11]) and np.isinf(rec.torque[50])


def test_empty_fields_read_as_nan(tmp_path):
    text = "time,motor_speed,disc_speed,torque\ns,rpm,rpm,N*m\n0,1,2,3\n0.1,,2,3\n0.2,1,2,\n"
    rec, meta = read_csv(write_text(tmp_path / "run.csv", text))
    assert meta["nonfinite"] == {"motor_speed": [(1, 2)], "torque": [(2, 3)]}


# ----- errors: each names the file, and the channel where there is one -----

def test_missing_channel_lists_the_channels_found(tmp_path):
    path = write_text(tmp_path / "run.csv", "time,motor_speed,Moment\n0,1,2\n")
    with pytest.raises(InputFileError) as info:
        read_csv(path)
    message = str(info.value)
    assert message.startswith(f"{path}: disc_speed: required channel not found")
    assert "channels found: 'time', 'motor_speed', 'Moment'" in message


@pytest.mark.parametrize(("times", "expect"), [
    ("0,0.02,0.02,0.06", r"duplicate time at sample 2 \(t = 0.02 s"),
    ("0,0.02,0.04,0.03", r"time goes backwards at sample 3 \(t = 0.03 s after 0.04 s\)"),
    ("0,0.02,nan,0.06", r"time is not finite at sample 2"),
])
def test_bad_time_says_where(tmp_path, times, expect):
    rows = "".join(f"{t},1,1,1\n" for t in times.split(","))
    path = write_text(tmp_path / "run.csv", "Zeit,motor_speed,disc_speed,torque\n" + rows)
    with pytest.raises(InputFileError, match=expect) as info:
        read_csv(path)
    assert str(info.value).startswith(f"{path}: Zeit: ")


def test_bad_time_across_blocks_counts_from_file_start(tmp_path):
    rows = "".join(f"{t},1,1,1\n" for t in [0, 1, 2, 3, 4, 4.5, 4.5, 7])
    path = write_text(tmp_path / "run.csv", "time,motor_speed,disc_speed,torque\n" + rows)
    source = csvio._CsvSource(path, None, None, None, ",")
    with pytest.raises(InputFileError, match=r"duplicate time at sample 6 \(t = 4.5 s"):
        list(source.blocks(block_rows=3))


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n",
                                  "time,motor_speed,disc_speed,torque\ns,rpm,rpm,N*m\n"])
def test_empty_file(tmp_path, text):
    path = write_text(tmp_path / "run.csv", text)
    with pytest.raises(InputFileError, match="empty file") as info:
        read_csv(path)
    assert str(info.value).startswith(str(path))


@pytest.mark.parametrize(("unit", "expect"), [
    ("blorps", "unknown unit 'blorps'"), ("N", "expected an angular velocity"),
    ("Hz", "ambiguous"),
])
def test_wrong_or_unknown_unit_names_the_channel(tmp_path, unit, expect):
    text = f"time,Drehzahl Motor,disc_speed,torque\ns,{unit},rpm,N*m\n0,1,1,1\n"
    path = write_text(tmp_path / "run.csv", text)
    with pytest.raises(InputFileError, match=expect) as info:
        read_csv(path)
    assert str(info.value).startswith(f"{path}: Drehzahl Motor: unit {unit!r} (motor_speed)")


def test_unreadable_number_names_channel_and_line(tmp_path):
    text = "time,motor_speed,disc_speed,torque\n0,1,1,1\n0.1,1,1,12,5\n"
    path = write_text(tmp_path / "run.csv", text)
    with pytest.raises(InputFileError, match="line 3 has 5 fields, the header has 4"):
        read_csv(path)
    path = write_text(tmp_path / "run2.csv", text.replace("12,5", "12;5"))
    with pytest.raises(InputFileError, match="cannot read '12;5' on line 3") as info:
        read_csv(path)
    assert info.value.channel == "torque" and info.value.file == str(path)


def test_unreadable_file(tmp_path):
    with pytest.raises(InputFileError, match="cannot open") as info:
        read_csv(tmp_path / "absent.csv")
    assert info.value.file == str(tmp_path / "absent.csv")
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81garbage\x00")
    with pytest.raises(InputFileError, match="not a UTF-8 text file"):
        read_csv(binary)


def test_duplicate_column_names(tmp_path):
    path = write_text(tmp_path / "run.csv", "time,torque,torque,motor_speed,disc_speed\n")
    with pytest.raises(InputFileError, match="appears twice") as info:
        read_csv(path)
    assert info.value.channel == "torque"


# ----- long records -----

def test_chunks_cover_the_record(tmp_path, make_record):
    record = make_record(n=1000)
    torque = record.torque.copy()
    torque[498:503] = np.nan  # a run across a chunk boundary (t = 10 s is sample 500)
    record = Record(**{**{n: getattr(record, n) for n in record.channels}, "torque": torque})
    path = write_csv(tmp_path / "long.csv", record)
    chunks = list(csvio.iter_chunks(path, chunk_seconds=2.5, columns=["torque"]))
    assert [len(c) for c, _ in chunks] == [125] * 8
    assert [m["first_sample"] for _, m in chunks] == list(range(0, 1000, 125))
    np.testing.assert_array_equal(np.concatenate([c.torque for c, _ in chunks]), torque)
    assert chunks[3][1]["nonfinite"] == {"torque": [(498, 500)]}
    assert chunks[4][1]["nonfinite"] == {"torque": [(500, 503)]}
    assert all(c.channels == ("time", "torque") for c, _ in chunks)


def test_chunks_across_blocks_and_gaps(tmp_path):
    time = np.concatenate([np.arange(0, 5, 0.5), np.arange(20, 22, 0.5)])
    record = Record(time=time, motor_speed=time, disc_speed=time, torque=time)
    path = write_csv(tmp_path / "gap.csv", record)
    source = csvio._CsvSource(path, None, None, None, ",")
    blocks = (build(p, file=source.file, fmt="csv", channels=source.channels,
                          units=source.units, offset=o) for p, o in source.blocks(block_rows=3))
    chunks = list(windows(blocks, 2.0))
    assert [list(c.time) for c, _ in chunks] == [
        [0, 0.5, 1, 1.5], [2, 2.5, 3, 3.5], [4, 4.5], [20, 20.5, 21, 21.5]]
    assert [m["first_sample"] for _, m in chunks] == [0, 4, 8, 10]


def test_windows_export_bom_crlf_semicolons(tmp_path):
    path = tmp_path / "export.csv"
    path.write_bytes("\ufefftime;Drehzahl Motor;disc_speed;torque\r\ns;U/min;U/min;Nm\r\n"
                     "0;1500;0;1.5\r\n0.02;1500;1;1.5\r\n\r\n".encode("utf-8"))
    rec, meta = read_csv(path, delimiter=";")
    np.testing.assert_allclose(rec.motor_speed, [1500 * RPM] * 2, rtol=1e-12)
    np.testing.assert_allclose(rec.disc_speed, [0.0, RPM], rtol=1e-12)
    assert meta["channels"]["time"] == "time" and len(rec) == 2


def test_chunk_seconds_must_be_positive(tmp_path, record):
    path = write_csv(tmp_path / "run.csv", record)
    with pytest.raises(ValueError, match="chunk_seconds must be positive"):
        csvio.iter_chunks(path, chunk_seconds=0)


def test_rows_of_other_widths_are_refused_even_when_their_delimiters_add_up(tmp_path):
    # one short and one long row in the same block: the block's delimiter count equals
    # rows x (header width - 1), so only a per-row check can see them (the fast path's
    # whole-block parse must not accept it)
    text = "time,motor_speed,disc_speed,torque\n0,1,1,1\n0.1,1,1\n0.2,1,1,1,7\n"
    path = write_text(tmp_path / "run.csv", text)
    with pytest.raises(InputFileError, match="line 3 has 3 fields, the header has 4"):
        read_csv(path)


def test_large_plain_file_reads_the_same_as_the_careful_path(tmp_path):
    # the fast path (one loadtxt per block) against the line-aware path, forced by a
    # comment line in the block: equal to the last bit
    n = 20_000
    t = np.arange(n) * 1e-3
    rows = "".join(f"{a:.3f},{np.sin(a):.9g},{np.cos(a):.9g},{a * a:.9g}\n" for a in t)
    plain = write_text(tmp_path / "plain.csv", "time,motor_speed,disc_speed,torque\n" + rows)
    commented = write_text(tmp_path / "commented.csv", "time,motor_speed,disc_speed,torque\n"
                           + rows.replace("\n", "\n# c\n", 1).replace("\n5.000,", "\n# x\n5.000,"))
    a, _ = read_csv(plain)
    b, _ = read_csv(commented)
    for name in ("time", "motor_speed", "disc_speed", "torque"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
