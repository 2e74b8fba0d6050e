"""MATLAB .mat records: v5 round trip, v7.3 (HDF5) in MATLAB's layout, the units struct,
damage as input errors, a launch recording rated the same as its TDMS, ``simulate --out r.mat``.

The v5 files of the reading tests are written here with scipy.io.savemat and the v7.3 files
with h5py in the layout MATLAB itself writes (a 512-byte text header as user block, arrays
transposed because MATLAB is column-major, a ``MATLAB_class`` attribute on every dataset,
strings as uint16 ``char`` arrays, structs as groups), independently of judderlab's writer.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.io import loadmat, savemat

from judderlab.cli import main
from judderlab.errors import InputFileError, JudderlabWarning
from judderlab.io import read, read_mat, write, write_mat

h5py = pytest.importorskip("h5py")

RPM = 2 * np.pi / 60  # rad/s per rpm, exact by definition

REPO = __import__("pathlib").Path(__file__).resolve().parents[3]
MODEL = REPO / "examples" / "wear_dyno_engagement.toml"


def _savemat(path, variables):
    with open(path, "wb") as fh:
        savemat(fh, variables, format="5", oned_as="column")
    return path


def _h5_char(parent, name, text):
    codes = np.array([[ord(c)] for c in text], dtype=np.uint16)  # MATLAB 1×k stored k×1 (transposed)
    ds = parent.create_dataset(name, data=codes)
    ds.attrs["MATLAB_class"] = np.bytes_("char")
    ds.attrs["MATLAB_int_decode"] = np.int32(2)
    return ds


def _write_v73(path, channels, units=None, *, struct=None):
    """A MATLAB v7.3 file: each channel an n×1 double column (HDF5 shape (1, n))."""
    with h5py.File(path, "w", userblock_size=512) as h5:
        parent = h5
        if struct is not None:
            parent = h5.create_group(struct)
            parent.attrs["MATLAB_class"] = np.bytes_("struct")
        for name, values in channels.items():
            values = np.asarray(values, dtype=np.float64)
            data = values.reshape(1, -1) if values.ndim == 1 else values.T
            ds = parent.create_dataset(name, data=data)
            ds.attrs["MATLAB_class"] = np.bytes_("double")
        if units:
            group = h5.create_group("units")
            group.attrs["MATLAB_class"] = np.bytes_("struct")
            for name, unit in units.items():
                _h5_char(group, name, unit)
    header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Thu Dec 17 09:00:00 2026 HDF5 schema 1.00 ."
    with open(path, "r+b") as fh:  # the user block: MATLAB's 128-byte header, version 0x0200, "IM"
        fh.write(header.ljust(116, b" ") + b"\0" * 8 + b"\x00\x02" + b"IM")
    return path


# --- round trips ---------------------------------------------------------------------------

def test_v5_round_trip_to_the_bit(tmp_path, record, assert_same):
    path = write_mat(tmp_path / "run.mat", record)
    got, meta = read_mat(path)
    assert_same(got, record)  # atol 0: float64 doubles written and read unchanged
    assert meta["format"] == "mat" and meta["mat_version"] == "5"
    assert meta["units_source"] == "units struct" and meta["units_assumed_si"] == []
    raw = loadmat(path, squeeze_me=True, struct_as_record=False)  # what MATLAB users see
    assert raw["torque"].shape == (len(record),) and raw["units"].motor_speed == "rad/s"
    assert list(raw["condition"][:1]) == ["150C"]


def test_dispatch_by_suffix_and_overwrite(tmp_path, record, assert_same):
    path = write(tmp_path / "run.mat", record)
    assert_same(read(path)[0], record)
    with pytest.raises(FileExistsError):
        write(path, record)
    write(path, record, overwrite=True)
    with pytest.raises(ValueError, match="only MAT v5"):
        write_mat(tmp_path / "b.mat", record, version="7.3")


def test_chunks_equal_the_whole(tmp_path, record, assert_same):
    from judderlab.io import iter_chunks

    path = write_mat(tmp_path / "run.mat", record)
    chunks = list(iter_chunks(path, chunk_seconds=1.0))
    assert len(chunks) == 4  # 200 samples at 50 Hz: 4 s
    joined = {n: np.concatenate([getattr(c, n) for c, _ in chunks]) for n in record.channels}
    for n in record.channels:
        np.testing.assert_array_equal(joined[n], getattr(record, n))


# --- v7.3 ----------------------------------------------------------------------------------

def test_v73_in_matlab_layout_reads_equal(tmp_path, record):
    numeric = {n: getattr(record, n) for n in ("time", "motor_speed", "disc_speed", "torque")}
    path = _write_v73(tmp_path / "run73.mat", numeric,
                      {"time": "s", "motor_speed": "rad/s", "disc_speed": "rad/s", "torque": "N*m"})
    got, meta = read_mat(path)
    assert meta["mat_version"] == "7.3"
    for n, values in numeric.items():
        np.testing.assert_array_equal(getattr(got, n), values, err_msg=n)


def test_v73_struct_of_channels_and_units(tmp_path, record):
    rpm = record.motor_speed / RPM
    path = _write_v73(tmp_path / "s73.mat", {"t": record.time, "Motor_Speed": rpm,
                                             "disc_speed": record.disc_speed, "torque": record.torque},
                      {"Motor_Speed": "rpm", "t": "s", "disc_speed": "rad/s", "torque": "Nm"}, struct="rec")
    got, meta = read_mat(path)
    assert meta["struct"] == "rec" and meta["channels"]["motor_speed"] == "rec.Motor_Speed"
    np.testing.assert_allclose(got.motor_speed, record.motor_speed, rtol=1e-15, atol=0)  # one rounding


def test_v73_matrix_refused_naming_variable(tmp_path, record):
    path = _write_v73(tmp_path / "m73.mat", {"time": record.time, "motor_speed": np.ones((3, len(record))),
                                             "disc_speed": record.disc_speed, "torque": record.torque})
    with pytest.raises(InputFileError, match=r"m73\.mat: motor_speed: expected a vector.*3×200"):
        read_mat(path)


# --- units ---------------------------------------------------------------------------------

def test_units_struct_rpm_to_rad_s(tmp_path, record):
    path = _savemat(tmp_path / "u.mat", {
        "time": record.time, "motor_speed": record.motor_speed / RPM, "disc_speed": record.disc_speed / RPM,
        "torque": record.torque / 1000.0,
        "units": {"motor_speed": "rpm", "disc_speed": "U/min", "torque": "kN*m", "time": "s"}})
    got, meta = read_mat(path)
    # x / (2π/60) * (2π/60) and x / 1000 * 1000 differ from x by at most a rounding or two
    np.testing.assert_allclose(got.motor_speed, record.motor_speed, rtol=4e-16, atol=0)
    np.testing.assert_allclose(got.disc_speed, record.disc_speed, rtol=4e-16, atol=0)
    np.testing.assert_allclose(got.torque, record.torque, rtol=4e-16, atol=0)
    assert meta["units"]["motor_speed"] == "rpm"


def test_units_argument_overrides_the_struct_and_names_state_units(tmp_path, record):
    path = _savemat(tmp_path / "u.mat", {
        "time": record.time, "engine_rpm": record.motor_speed / RPM, "disc_speed": record.disc_speed / RPM,
        "torque": record.torque, "units": {"disc_speed": "rad/s", "torque": "N*m"}})
    got, _ = read_mat(path, {"engine_rpm": "motor_speed"}, units={"disc_speed": "rpm"})
    np.testing.assert_allclose(got.motor_speed, record.motor_speed, rtol=4e-16, atol=0)  # the name says rpm
    np.testing.assert_allclose(got.disc_speed, record.disc_speed, rtol=4e-16, atol=0)  # the argument wins


def test_no_unit_is_si_and_warned(tmp_path, record):
    path = _savemat(tmp_path / "n.mat", {n: getattr(record, n) for n in ("time", "motor_speed", "disc_speed",
                                                                        "torque")})
    with pytest.warns(JudderlabWarning, match="n.mat: torque: no unit given"):
        got, meta = read_mat(path)
    assert "torque" in meta["units_assumed_si"]
    np.testing.assert_array_equal(got.torque, record.torque)


def test_wrong_unit_refused(tmp_path, record):
    path = _savemat(tmp_path / "w.mat", {**{n: getattr(record, n) for n in ("time", "motor_speed", "disc_speed",
                                                                           "torque")},
                                         "units": {"torque": "rpm"}})
    with pytest.raises(InputFileError, match="w.mat: torque: unit 'rpm'"):
        read_mat(path)
    path = _savemat(tmp_path / "x.mat", {**{n: getattr(record, n) for n in ("time", "motor_speed", "disc_speed",
                                                                           "torque")},
                                         "units": {"torque": 3.0}})
    with pytest.raises(InputFileError, match=r"x.mat: units.torque: expected a unit string"):
        read_mat(path)


# --- damage --------------------------------------------------------------------------------

def _base(record):
    return {n: getattr(record, n) for n in ("time", "motor_speed", "disc_speed", "torque")}


@pytest.mark.parametrize("change, message", [
    ({"torque": np.ones((4, 50))}, r"torque: expected a vector for torque, found a 4×50 numeric array"),
    ({"torque": "135 Nm"}, r"torque: expected a numeric vector for torque, found the string '135 Nm'"),
    ({"torque": np.ones(199)}, r"torque: variable has 199 samples, time has 200"),
    ({"torque": {"a": 1.0}}, r"torque: expected a numeric vector for torque, found a struct"),
])
def test_wrong_shapes_name_file_and_variable(tmp_path, record, change, message):
    path = _savemat(tmp_path / "bad.mat", {**_base(record), **change})
    with pytest.raises(InputFileError, match=r"bad\.mat: " + message):
        read_mat(path)


def test_unused_variables_of_any_shape_are_ignored(tmp_path, record):
    path = _savemat(tmp_path / "extra.mat", {**_base(record), "calibration": np.eye(3), "note": "rig 4"})
    with pytest.warns(JudderlabWarning):
        got, _ = read_mat(path)
    np.testing.assert_array_equal(got.torque, record.torque)


def test_truncations_and_non_mat_are_input_errors(tmp_path, record):
    whole = write_mat(tmp_path / "whole.mat", record).read_bytes()
    cut = tmp_path / "cut.mat"
    for n in (0, 10, 127, 128, 200, len(whole) // 2, len(whole) - 1):
        cut.write_bytes(whole[:n])
        with pytest.raises(InputFileError, match="cut.mat"):
            read_mat(cut)
    notmat = tmp_path / "notes.mat"
    notmat.write_text("time,torque\n0,1\n")
    with pytest.raises(InputFileError, match="notes.mat: not a readable MAT file"):
        read_mat(notmat)
    with pytest.raises(InputFileError, match="missing.mat: cannot open"):
        read_mat(tmp_path / "missing.mat")


def test_truncated_v73_is_an_input_error(tmp_path, record):
    whole = _write_v73(tmp_path / "w73.mat", _base(record)).read_bytes()
    cut = tmp_path / "cut73.mat"
    for n in (520, 1024, len(whole) // 2, len(whole) - 1):
        cut.write_bytes(whole[:n])
        with pytest.raises(InputFileError, match="cut73.mat"):
            read_mat(cut)


def test_missing_h5py_names_the_extra(tmp_path, record, monkeypatch):
    import builtins

    path = _write_v73(tmp_path / "h.mat", _base(record))
    real_import = builtins.__import__

    def no_h5py(name, *args, **kwargs):
        if name == "h5py":
            raise ImportError("no h5py")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_h5py)
    # the environment, not a bug: an input error (exit status 2) naming the file and the extra
    with pytest.raises(InputFileError, match=r"v7\.3 .*judderlab\[mat\]") as err:
        read_mat(path)
    assert err.value.file == str(path)


def test_cli_exit_2_naming_the_file(tmp_path, record, capsys):
    bad = _savemat(tmp_path / "bad.mat", {**_base(record), "torque": np.ones((2, 200)), "units": {"time": "s"}})
    assert main(["identify", str(bad), "--out", str(tmp_path / "m.toml")]) == 2
    assert "bad.mat" in capsys.readouterr().err


# --- the checks --------------------------------------------------------------------

def test_launch_recording_rates_the_same_as_its_tdms(tmp_path):
    """vehicle-synth → TDMS; converted to v5 (write_mat) and v7.3 (h5py, MATLAB layout, the TDMS
    units in a units struct): the ratings of all three are identical (equal dataclasses)."""
    from nptdms import TdmsFile

    from judderlab.io import read_tdms
    from judderlab.launches.campaign import rate_recording

    tdms = tmp_path / "camp.tdms"
    assert main(["-q", "vehicle-synth", "--launches", "3", "--out", str(tdms)]) == 0
    launch_channels = ["time", "engine_speed", "gearbox_speed", "longitudinal_acceleration", "housing_temperature"]
    record, _ = read_tdms(tdms, columns=launch_channels)
    v5 = write_mat(tmp_path / "camp.mat", record)
    with TdmsFile.open(tdms) as f:  # v7.3 from the TDMS's own channels and unit strings
        group = f.groups()[0]
        channels = {c.name: c[:] for c in group.channels()}
        units = {c.name: c.properties["unit_string"] for c in group.channels()}
    v73 = _write_v73(tmp_path / "camp73.mat", channels, units)
    reference = rate_recording(tdms)
    assert len(reference.launches) == 3 and all(launch.rated for launch in reference.launches)
    for path in (v5, v73):
        assert rate_recording(path).launches == reference.launches, path.name


def test_simulate_out_mat_has_the_csv_columns(tmp_path):
    from judderlab.io import read_csv  # noqa: F401 - the CSV is parsed with numpy below

    csv_path, mat_path = tmp_path / "r.csv", tmp_path / "r.mat"
    assert main(["-q", "simulate", str(MODEL), "--out", str(csv_path)]) == 0
    assert main(["-q", "simulate", str(MODEL), "--out", str(mat_path)]) == 0
    lines = csv_path.read_text().splitlines()
    units_line = next(line for line in lines if line.startswith("# units: "))
    header_index = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    names = lines[header_index].split(",")
    units = units_line[len("# units: "):].split(",")
    data = np.loadtxt(lines[header_index + 1:], delimiter=",", ndmin=2)
    mat = loadmat(mat_path, squeeze_me=True, struct_as_record=False)
    original = {v: getattr(mat["columns"], v) for v in mat["columns"]._fieldnames}
    assert list(original.values()) == names  # the same columns, in the same order
    for k, (variable, name) in enumerate(original.items()):
        np.testing.assert_array_equal(mat[variable], data[:, k], err_msg=name)  # repr() CSV: exact
        assert getattr(mat["units"], variable) == units[k]
    import json

    assert json.loads(mat["metadata"])["model_file"] == str(MODEL)


@pytest.mark.parametrize("fmt", ["mat", "mf4"])
def test_a_script_without_a_main_guard_reads_mat_and_mdf4(tmp_path, record, fmt):
    """The readers' child process (judderlab.io._isolated, shared by MAT and MDF4) must not
    re-run the caller's script (multiprocessing's forkserver imports ``__main__`` by
    default: the script would run twice, the second time failing "before the current
    process has finished its bootstrapping phase"), neither for a script file nor for one
    read from stdin."""
    import subprocess
    import sys

    from judderlab.io import write

    path = write(tmp_path / f"run.{fmt}", record)
    script = tmp_path / "notebook_like.py"
    script.write_text(f"from judderlab.io import read\nprint('n', len(read({str(path)!r})[0]))\n")
    for args, stdin in (([str(script)], None), (["-"], script.read_text())):
        done = subprocess.run([sys.executable, *args], input=stdin, capture_output=True, text=True,
                              cwd=tmp_path, timeout=120)
        assert done.returncode == 0, done.stderr
        assert done.stdout.splitlines() == [f"n {len(record)}"], done.stdout  # printed once: run once


def test_dyno_synth_writes_mat_equal_to_its_csv(tmp_path):
    """``--out rec.mat`` goes through judderlab.io.write by the suffix: the same record, to the bit,
    as the same command's CSV (which is exact by repr; the seed fixes the noise)."""
    material = REPO / "src" / "judderlab" / "friction" / "data" / "gregori2010_F8.toml"
    for suffix in ("csv", "mat"):
        assert main(["-q", "dyno-synth", "--material", str(material), "--condition", "60C", "-n", "1",
                     "--out", str(tmp_path / f"rec.{suffix}")]) == 0
    from_csv, _ = read(tmp_path / "rec.csv")
    from_mat, meta = read(tmp_path / "rec.mat")
    assert from_mat.channels == from_csv.channels and len(from_mat) > 100
    for name in from_csv.channels:
        np.testing.assert_array_equal(getattr(from_mat, name), getattr(from_csv, name), err_msg=name)
    assert meta["units_assumed_si"] == []


def test_v73_condition_as_cell_array_of_strings(tmp_path, record):
    """A cellstr in v7.3: an n×1 cell is an HDF5 dataset of object references (shape (1, n),
    transposed) into the ``#refs#`` group, each a ``char`` dataset, as MATLAB writes it."""
    path = _write_v73(tmp_path / "c73.mat", _base(record),
                      {"time": "s", "motor_speed": "rad/s", "disc_speed": "rad/s", "torque": "N*m"})
    labels = [str(c) for c in record.condition]
    with h5py.File(path, "r+") as h5:
        refs = h5.create_group("#refs#")
        cells = np.empty((1, len(labels)), dtype=h5py.ref_dtype)
        for i, label in enumerate(labels):
            cells[0, i] = _h5_char(refs, f"c{i}", label).ref
        ds = h5.create_dataset("condition", data=cells)
        ds.attrs["MATLAB_class"] = np.bytes_("cell")
    got, _ = read_mat(path, columns=["time", "motor_speed", "disc_speed", "torque", "condition"])
    np.testing.assert_array_equal(got.condition, record.condition)

