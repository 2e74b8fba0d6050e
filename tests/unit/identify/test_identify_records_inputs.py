"""``identify_records`` takes records already loaded as well as files: what
``judderlab.io.read`` returns, a ``Record``, a pandas DataFrame (columns named like a CSV
header, units from brackets or ``attrs``); anything else is a ModelError naming the item
and what was expected.

The reference is the same record identified from its file: the in-memory forms hold the
same float64 samples in SI, so their results are equal to the bit; a DataFrame in rpm, ms
and kN is converted back to SI (one rounding each way, ~1e-16 relative per sample), so its
law agrees to 1e-12 relative (measured: mu0 and gradient equal, interval ends 2.2e-16)."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pandas as pd
import pytest

from judderlab.errors import InputFileError, JudderlabWarning, ModelError
from judderlab.friction.materials import load_material
from judderlab.identify import identify_records
from judderlab.identify.pipeline import IdentifyOptions, synthesize_material_record
from judderlab.io import Record, read, write

OPTIONS = IdentifyOptions(n_resamples=50, seed=2)  # 50 resamples: the intervals are compared, not judged
RPM = 2.0 * np.pi / 60.0


@pytest.fixture(scope="module")
def record_file(tmp_path_factory):
    rec, _ = synthesize_material_record(load_material("F8"), ["60C", "150C"], 4, seed=3)
    return write(tmp_path_factory.mktemp("rec") / "F8.tdms", rec)


def _laws(result):
    return [(r["condition"], r["n_engagements"], r["mu0"], r["slope"], tuple(r["slope_ci95"]))
            for r in result.to_records()]


def test_loaded_records_identify_like_their_file(record_file):
    from_file = identify_records([record_file], OPTIONS)
    pair = read(record_file)
    rec = pair[0]
    frame = pd.DataFrame({c: getattr(rec, c) for c in rec.channels})
    frame.attrs["units"] = {"time": "s", "motor_speed": "rad/s", "disc_speed": "rad/s", "torque": "N*m",
                            "normal_force": "N", "temperature": "degC"}
    digests = set()
    for item in (pair, rec, frame):
        with warnings.catch_warnings():  # the frame's attrs units are read: no "read as SI" warning
            warnings.simplefilter("error", JudderlabWarning)
            result = identify_records([item], OPTIONS)
        assert _laws(result) == _laws(from_file), type(item).__name__
        digests.add(result.files[0]["sha256"])
    # the in-memory records hold the same samples: the same SHA-256 of their channels
    assert len(digests) == 1 and len(digests.pop()) == 64
    # a single item is a list of one
    assert _laws(identify_records(rec, OPTIONS)) == _laws(from_file)
    # the sources are named as they came (three different records)
    others = [synthesize_material_record(load_material("F8"), ["60C", "150C"], 4, seed=s)[0] for s in (4, 5)]
    other_frame = pd.DataFrame({c: getattr(others[1], c) for c in others[1].channels})
    other_frame.attrs["units"] = frame.attrs["units"]
    result = identify_records([pair, others[0], other_frame], OPTIONS)
    assert [f["path"] for f in result.files] == [str(record_file), "records[1]", "records[2]"]
    assert [f["format"] for f in result.files] == ["tdms", "Record", "DataFrame"]
    assert result.to_records()[0]["n_engagements"] == 3 * from_file.to_records()[0]["n_engagements"]


def test_one_record_given_twice_is_refused(record_file):
    # its engagements would be counted twice and the bootstrap intervals come out too
    # narrow (what judderlab identify refuses for files): a file and what was read from it,
    # a Record and its pair, a Record and a DataFrame of the same samples
    pair = read(record_file)
    rec = pair[0]
    frame = pd.DataFrame({c: getattr(rec, c) for c in rec.channels})
    frame.attrs["units"] = {"time": "s", "motor_speed": "rad/s", "disc_speed": "rad/s", "torque": "N*m",
                            "normal_force": "N", "temperature": "degC"}
    for records, where, first in (([record_file, pair], "records[1]", f"records[0] ({record_file})"),
                                  ([pair, rec], "records[1]", f"records[0] ({record_file})"),
                                  ([rec, frame], "records[1]", "records[0]"),
                                  # a file is named too (judderlab identify a.tdms a.csv)
                                  ([rec, record_file, rec], f"{record_file}: records[1]", "records[0]"),
                                  # some of its channels only: the same engagements
                                  ([pair, frame[["time", "motor_speed", "disc_speed", "torque", "condition"]]],
                                   "records[1]", f"records[0] ({record_file})")):
        with pytest.raises(ModelError) as err:
            identify_records(records, OPTIONS)
        assert err.value.field == where.split(": ")[-1] and str(err.value) == (
            f"{where}: the same samples as {first}: its engagements would be counted twice; give each record once")


def test_a_frame_with_units_in_its_column_names_and_a_time_index(record_file):
    rec = read(record_file)[0]
    frame = pd.DataFrame({"t [ms]": rec.time * 1e3, "motor_speed [rpm]": rec.motor_speed / RPM,
                          "disc_rpm": rec.disc_speed / RPM, "M_Welle [N*m]": rec.torque,
                          "normal_force [kN]": rec.normal_force / 1e3, "temperature [degC]": rec.temperature,
                          "condition": rec.condition}).set_index("t [ms]")
    options = IdentifyOptions(n_resamples=50, seed=2,  # disc_rpm: the unit its name states
                              channel_map={"t": "time", "M_Welle": "torque", "disc_rpm": "disc_speed"})
    got, want = _laws(identify_records(frame, options)), _laws(identify_records([record_file], OPTIONS))
    assert [g[:2] for g in got] == [w[:2] for w in want]
    for g, w in zip(got, want):
        assert g[2:4] == pytest.approx(w[2:4], rel=1e-12)
        assert g[4] == pytest.approx(w[4], rel=1e-12)


def test_other_items_are_refused_naming_the_item():
    expected = "a record file path, a judderlab.io.Record, the (Record, metadata) pair"
    # each item is checked before any is read: the missing x.tdms is not reached
    for records, where, got in (([5], "records[0]", "got int 5"), (5, "records", "got int 5"),
                                (["x.tdms", None], "records[1]", "got NoneType None"),
                                ([{"time": [0.0]}], "records[0]", "got dict {'time': [0.0]}")):
        with pytest.raises(ModelError) as err:
            identify_records(records, OPTIONS)
        assert err.value.field == where and expected in str(err.value) and str(err.value).endswith(got)


@pytest.mark.filterwarnings("ignore:records.0.*no unit given")
def test_a_frame_or_record_without_the_channels_names_what_is_missing(record_file):
    rec = read(record_file)[0]
    frame = pd.DataFrame({c: getattr(rec, c) for c in ("time", "motor_speed", "disc_speed")})
    with pytest.raises(InputFileError, match=r"^records\[0\]: torque: required channel not found"):
        identify_records([frame], OPTIONS)
    with pytest.raises(InputFileError, match=r"^records\[0\]: torque: required channel not in the record"):
        identify_records([Record(time=rec.time, motor_speed=rec.motor_speed, disc_speed=rec.disc_speed)], OPTIONS)
    text = pd.DataFrame({"time": [0.0, 0.1], "motor_speed": [1.0, 1.0], "disc_speed": [0.0, 0.0],
                         "torque": ["1.0", "ten"]})
    with pytest.raises(InputFileError, match=r"^records\[0\]: torque: expected numbers, got 'ten'"):
        identify_records([text], OPTIONS)
    backwards = pd.DataFrame({"time": [0.0, 0.2, 0.1], "motor_speed": [1.0] * 3, "disc_speed": [0.0] * 3,
                              "torque": [1.0] * 3})
    with pytest.raises(InputFileError, match=r"^records\[0\]: time: time goes backwards at sample 2"):
        identify_records([backwards], OPTIONS)


def test_reports_of_loaded_records_are_named_by_file_or_position(record_file, tmp_path):
    from judderlab.identify.pipeline import report_paths, write_reports

    rec = read(record_file)[0]
    other = synthesize_material_record(load_material("F8"), ["60C", "150C"], 4, seed=4)[0]  # another record
    frame = pd.DataFrame({c: getattr(other, c) for c in ("time", "motor_speed", "disc_speed", "torque",
                                                          "condition")})
    frame.attrs["units"] = {"time": "s", "motor_speed": "rad/s", "disc_speed": "rad/s", "torque": "N*m"}
    records = [read(record_file), frame]
    out = tmp_path / "F8_id.toml"
    paths = report_paths(out, records)
    assert [p.name for p in paths["csv"]] == ["F8_id_engagements_F8.csv", "F8_id_engagements_record2.csv"]
    written = write_reports(identify_records(records, OPTIONS), out, records, overwrite=False)
    assert [p.name for p in written] == ["F8_id_engagements_F8.csv", "F8_id_engagements_record2.csv",
                                         "F8_id_mu_v.png"]
    assert all(p.stat().st_size > 0 for p in written)
    # a record's own file is never written over (the read pair names it)
    own = write(tmp_path / "F8_id_engagements.csv", rec)
    pair = read(own)
    with pytest.raises(FileExistsError, match="is an input record"):
        write_reports(identify_records([pair], OPTIONS), out, [pair], overwrite=True)


def test_no_records_or_a_container_that_is_no_list_of_records_is_refused(record_file):
    # [] used to reach "no condition with at least 2 complete engagements in " (naming
    # nothing); a dict iterated to its keys (read as file paths), bytes to ints
    frame = pd.DataFrame({"time": [0.0]})
    for records, got in (([], "got none"), ({"F8": frame}, "; pass list(records.values())"),
                         (b"F8.tdms", "got bytes b'F8.tdms'"), (np.array([str(record_file)]), "got ndarray"),
                         (pd.Series([str(record_file)]), "got Series")):
        with pytest.raises(ModelError) as err:
            identify_records(records, OPTIONS)
        assert err.value.field == "records" and got in str(err.value), records


def test_a_missing_label_of_a_frame_is_no_label_not_a_condition(record_file):
    # pandas holds an empty text cell as NaN (or pd.NA): it must not become a condition
    # "nan" / "NA" - an empty CSV cell is no label (engagements not assigned, reported)
    rec = read(record_file)[0]
    frame = pd.DataFrame({c: getattr(rec, c) for c in rec.channels})
    frame.attrs["units"] = {"time": "s", "motor_speed": "rad/s", "disc_speed": "rad/s", "torque": "N*m",
                            "normal_force": "N", "temperature": "degC"}
    first = frame["condition"].to_numpy() == "60C"
    want = None
    for missing in ("", np.nan, None, pd.NA):
        frame["condition"] = np.where(first, missing, frame["condition"]) if missing is not pd.NA else \
            pd.array(np.where(first, None, frame["condition"]), dtype="string")
        result = identify_records(frame, OPTIONS)
        got = ([c.name for c in result.conditions], result.skipped, _laws(result))
        assert got[0] == ["150C"] and any("no condition label" in s for s in got[1]), repr(missing)
        want = got if want is None else want
        assert got == want, repr(missing)  # every missing label reads as the empty one


def test_in_memory_records_say_their_digest_is_of_the_channels(record_file, tmp_path):
    from judderlab.provenance import sha256_of

    others = [synthesize_material_record(load_material("F8"), ["60C"], 3, seed=s)[0] for s in (6, 7)]
    pair = read(write(tmp_path / "other.tdms", others[0]))
    result = identify_records([record_file, pair, others[1]], OPTIONS)
    record_file_of_pair = pair[1]["file"]

    assert result.files[0]["sha256"] == sha256_of(record_file) and "sha256_of" not in result.files[0]
    # the pair names its file, but its digest is not the file's: it is labelled as the samples'
    assert result.files[1]["path"] == str(record_file_of_pair)
    assert result.files[1]["sha256"] != sha256_of(record_file_of_pair)
    assert [f.get("sha256_of") for f in result.files] == [None, "channels", "channels"]
    assert [f["sha256_of"] for f in result.provenance()["files"][1:]] == ["channels", "channels"]


def test_report_names_stay_unique(tmp_path):
    from judderlab.identify.pipeline import report_paths

    def names(*records):
        return [p.name for p in report_paths(tmp_path / "m.toml", [tmp_path / r for r in records])["csv"]]

    # a/F8 and b/F8 take their positions; the second of them would be F8_2, another record's name
    assert names("a/F8.csv", "b/F8.csv", "F8_2.csv") == ["m_engagements_F8_1.csv", "m_engagements_F8_2_2.csv",
                                                         "m_engagements_F8_2.csv"]
    # F8 and f8 are one file where names are compared without case (Windows, macOS)
    assert names("F8.csv", "f8.tdms") == ["m_engagements_F8_1.csv", "m_engagements_f8_2.csv"]
    assert names("day1/run.csv", "day2/run.csv", "x.csv") == ["m_engagements_run_1.csv", "m_engagements_run_2.csv",
                                                              "m_engagements_x.csv"]
    for records in (["a/F8.csv", "b/F8.csv", "F8_2.csv"], ["F8.csv", "f8.tdms"], ["r.csv", "R_2.csv", "r.mf4"]):
        got = names(*records)
        assert len({n.casefold() for n in got}) == len(got), got


def test_write_reports_refuses_records_that_are_not_the_results(record_file, tmp_path):
    from judderlab.identify.pipeline import write_reports

    result = identify_records([record_file], OPTIONS)
    with pytest.raises(ModelError, match=r"^records: expected the 1 record\(s\) the result was identified from, "
                                         r"got 2"):
        write_reports(result, tmp_path / "m.toml", [record_file, record_file], overwrite=False)
    assert list(tmp_path.iterdir()) == []


def test_a_timedelta_or_datetime_time_is_read_in_seconds_and_a_bool_channel_refused(record_file):
    # numpy turned a timedelta or datetime column into nanoseconds, which the header's
    # "[s]" then took for seconds: a record 1e9 times too long, silently; and a bool
    # column into 0/1. A notebook's time often is a timedelta or a DatetimeIndex.
    rec = read(record_file)[0]
    frame = pd.DataFrame({c: getattr(rec, c) for c in rec.channels})
    frame.attrs["units"] = {"time": "s", "motor_speed": "rad/s", "disc_speed": "rad/s", "torque": "N*m",
                            "normal_force": "N", "temperature": "degC"}

    def starts(result):
        return [e.start_time for e in result.analyses[0][1].segmentation.engagements]

    want = identify_records([record_file], OPTIONS)
    as_timedelta = frame.assign(time=pd.to_timedelta(frame["time"], unit="s"))
    as_datetime = frame.assign(time=pd.Timestamp("2026-12-17 08:00") + pd.to_timedelta(frame["time"], unit="s"))
    for item in (as_timedelta, as_datetime.set_index("time")):
        got = identify_records(item, OPTIONS)
        # the samples are whole nanoseconds: seconds to 1e-9 s (a 50 Hz record)
        assert starts(got) == pytest.approx(starts(want), abs=1e-9) and len(starts(got)) == 8
        assert [g[:2] for g in _laws(got)] == [w[:2] for w in _laws(want)]
    for channel in ("torque", "motor_speed"):
        with pytest.raises(InputFileError, match=rf"^records\[0\]: {channel}: expected numbers, got a column of bool"):
            identify_records(frame.assign(**{channel: frame[channel] > 0}), OPTIONS)
    with pytest.raises(InputFileError, match=r"^records\[0\]: torque: expected numbers, got a column of timedelta"):
        identify_records(frame.assign(torque=pd.to_timedelta(frame["torque"], unit="s")), OPTIONS)


def test_an_index_that_is_also_a_column_is_that_column(record_file):
    # set_index("time", drop=False) keeps time both as the index and as a column:
    # reset_index raised "ValueError: cannot insert time, already exists"
    rec = read(record_file)[0]
    frame = pd.DataFrame({c: getattr(rec, c) for c in rec.channels})
    frame.attrs["units"] = {"time": "s", "motor_speed": "rad/s", "disc_speed": "rad/s", "torque": "N*m",
                            "normal_force": "N", "temperature": "degC"}
    want = _laws(identify_records([record_file], OPTIONS))
    assert _laws(identify_records(frame.set_index("time", drop=False), OPTIONS)) == want
    # a MultiIndex: the named level not among the columns becomes one, the other is its column
    two = frame.set_index("condition").set_index("time", drop=False, append=True)
    assert list(two.index.names) == ["condition", "time"] and "condition" not in two.columns
    assert _laws(identify_records(two, OPTIONS)) == want


def test_a_records_time_is_checked_as_a_files_is(record_file):
    # a Record built by hand is not read: a time that repeats, goes backwards or is not
    # finite was identified silently (the segmentation does not look at it); a file's or a
    # DataFrame's is refused by its reader, and now a Record's the same way
    rec = read(record_file)[0]
    channels = {c: getattr(rec, c) for c in rec.channels}
    for change, message in (((100, np.nan), r"time is not finite at sample 100 \(nan\)"),
                            ((100, rec.time[99]), r"duplicate time at sample 100"),
                            ((100, rec.time[98]), r"time goes backwards at sample 100")):
        time = rec.time.copy()
        time[change[0]] = change[1]
        bad = Record(**{**channels, "time": time})
        for item in (bad, (bad, {"file": "F8.tdms", "format": "tdms"})):
            where = "records[0]" if isinstance(item, Record) else "F8.tdms"
            with pytest.raises(InputFileError, match=rf"^{re.escape(where)}: time: {message}"):
                identify_records(item, OPTIONS)
