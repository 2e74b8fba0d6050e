"""``identify_records`` takes records already loaded as well as files: what
``judderlab.io.read`` returns, a ``Record``, a pandas DataFrame (columns named like a CSV
header, units from brackets or ``attrs``); anything else is a ModelError naming the item
and what was expected.

The reference is the same record identified from its file: the in-memory forms hold the
same float64 samples in SI, so their results are equal to the bit; a DataFrame in rpm, ms
and kN is converted back to SI (one rounding each way, ~1e-16 relative per sample), so its
law agrees to 1e-12 relative (measured: mu0 and gradient equal, interval ends 2.2e-16)."""

from __future__ import annotations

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
    for item in (pair, rec, frame):
        with warnings.catch_warnings():  # the frame's attrs units are read: no "read as SI" warning
            warnings.simplefilter("error", JudderlabWarning)
            result = identify_records([item], OPTIONS)
        assert _laws(result) == _laws(from_file), type(item).__name__
    # a single item is a list of one; the sources are named as they came
    result = identify_records([pair, rec, frame], OPTIONS)
    assert [f["path"] for f in result.files] == [str(record_file), "records[1]", "records[2]"]
    assert [f["format"] for f in result.files] == ["tdms", "Record", "DataFrame"]
    # the in-memory records hold the same samples: the same SHA-256 of their channels
    assert len({f["sha256"] for f in result.files}) == 1 and len(result.files[0]["sha256"]) == 64
    assert result.to_records()[0]["n_engagements"] == 3 * from_file.to_records()[0]["n_engagements"]
    assert _laws(identify_records(rec, OPTIONS)) == _laws(from_file)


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
    frame = pd.DataFrame({c: getattr(rec, c) for c in ("time", "motor_speed", "disc_speed", "torque", "condition")})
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
