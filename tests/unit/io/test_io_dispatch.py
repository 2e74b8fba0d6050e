"""Format dispatch by suffix, the lazy optional import, and labels that need quoting."""

import sys

import numpy as np
import pytest

import judderlab.io as jio
from judderlab.io import Record


@pytest.mark.parametrize(("name", "fmt"), [("a.csv", "csv"), ("b.TDMS", "tdms"),
                                           ("c.mf4", "mdf4"), ("d.mdf", "mdf4")])
def test_format_of(name, fmt):
    assert jio.format_of(name) == fmt


def test_unknown_suffix():
    with pytest.raises(ValueError, match="run.xlsx: unknown record format '.xlsx'"):
        jio.read("run.xlsx")


@pytest.mark.parametrize("suffix", [".csv", ".tdms"])
def test_read_write_by_suffix(tmp_path, record, assert_same, suffix):
    path = jio.write(tmp_path / f"run{suffix}", record)
    assert_same(jio.read(path)[0], record)
    chunks = list(jio.iter_chunks(path, chunk_seconds=1.0))
    assert sum(len(c) for c, _ in chunks) == len(record)


@pytest.mark.parametrize("suffix", [".csv", ".tdms"])
@pytest.mark.parametrize("labels", [
    ['60 C, new', 'say "hi"', ' padded ', '', 'plain', 'ümlaut'],  # a quoted delimiter
    ['say "hi"', ' padded ', '', 'plain', 'ümlaut', 'x'],         # none: the fast path
])
def test_awkward_labels_round_trip(tmp_path, suffix, labels):
    record = Record(time=np.arange(6.0), motor_speed=np.ones(6), disc_speed=np.ones(6),
                    torque=np.ones(6), condition=labels)
    read, _ = jio.read(jio.write(tmp_path / f"run{suffix}", record))
    assert read.condition.tolist() == labels


def test_mdf4_without_asammdf_gives_install_hint(tmp_path, record, monkeypatch):
    monkeypatch.setitem(sys.modules, "asammdf", None)  # import asammdf now fails
    with pytest.raises(ImportError, match=r"pip install 'judderlab\[mdf\]'"):
        jio.read_mdf4(tmp_path / "run.mf4")
    with pytest.raises(ImportError, match="needs asammdf"):
        jio.write_mdf4(tmp_path / "run.mf4", record)
