"""``identify``'s outputs (material file, per-engagement CSV, mu(v) plot) are written as one:
a report that could not be written left the material file and the CSVs of the same run
written beside the old plot (exit status 2 after the whole identification). Now a target
that may not be written stops the command before the run, a failure while writing leaves
every file as it was, and an input or a non-regular file is never touched."""

from __future__ import annotations

import os

import pytest

from judderlab.cli import main
from judderlab.errors import OutputError


@pytest.fixture(scope="module")
def record(tmp_path_factory):
    path = tmp_path_factory.mktemp("rec") / "rec.csv"
    assert main(["-q", "dyno-synth", "--material", "F8", "--condition", "60C", "-n", "3", "--out", str(path)]) == 0
    return path


def _state(folder):
    return {p.name: (p.read_bytes() if p.is_file() else None) for p in folder.iterdir()}


@pytest.fixture
def previous(record, tmp_path):
    """A folder holding the record and a finished identify run of it (m.toml and its reports)."""
    rec = tmp_path / "rec.csv"
    rec.write_bytes(record.read_bytes())
    assert main(["-q", "identify", str(rec), "--out", str(tmp_path / "m.toml")]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.toml", "m_engagements.csv", "m_mu_v.png", "rec.csv"]
    return tmp_path


@pytest.mark.parametrize("kind", ["directory", "fifo"])
def test_a_report_target_that_is_no_regular_file_stops_before_the_run(previous, kind, capsys, monkeypatch):
    plot = previous / "m_mu_v.png"
    plot.unlink()
    plot.mkdir() if kind == "directory" else os.mkfifo(plot)
    before = _state(previous)

    def no_run(*a, **k):
        raise AssertionError("identified before the outputs were checked")

    monkeypatch.setattr("judderlab.identify.pipeline.identify_records", no_run)
    capsys.readouterr()
    assert main(["-q", "identify", str(previous / "rec.csv"), "--out", str(previous / "m.toml"), "--overwrite"]) == 2
    err = capsys.readouterr().err
    assert f"error: --out: {plot} is " in err and "judderlab writes only regular files" in err
    assert _state(previous) == before


def test_a_report_that_fails_to_write_leaves_the_previous_run_whole(previous, capsys, monkeypatch):
    before = _state(previous)

    def full_disk(*a, **k):
        raise OSError(28, "No space left on device")

    # the plot is drawn (by the plot worker) into a temporary folder, then copied to the output's temporary
    monkeypatch.setattr("judderlab.identify.plots._copy_png", full_disk)
    assert main(["-q", "identify", str(previous / "rec.csv"), "--out", str(previous / "m.toml"), "--overwrite",
                 "--seed", "3"]) == 2
    assert "could not be written: no space left on device" in capsys.readouterr().err
    assert _state(previous) == before  # m.toml and the CSV of the failed run not written either


def test_write_reports_checks_every_target_before_writing_any(previous, record):
    from judderlab.identify.pipeline import IdentifyOptions, identify_records, write_reports

    rec = previous / "rec.csv"
    result = identify_records([rec], IdentifyOptions())
    (previous / "m_mu_v.png").unlink()
    (previous / "m_mu_v.png").mkdir()
    before = _state(previous)
    with pytest.raises(OutputError, match="is a directory"):
        write_reports(result, previous / "m.toml", [rec], overwrite=True, extra=[(previous / "m.toml", "x = 1\n")])
    assert _state(previous) == before
    # an input record is never a target, even with overwrite
    with pytest.raises(FileExistsError, match="is an input record"):
        write_reports(result, previous / "m.toml", [rec], overwrite=True, extra=[(rec, "x = 1\n")])
    assert _state(previous) == before


def test_write_reports_writes_the_extra_file_with_the_reports(previous):
    from judderlab.identify.pipeline import IdentifyOptions, identify_records, write_reports

    rec = previous / "rec.csv"
    result = identify_records([rec], IdentifyOptions())
    written = write_reports(result, previous / "n.toml", [rec], overwrite=False, extra=[(previous / "n.toml", "x = 1\n")])
    assert [p.name for p in written] == ["n_engagements.csv", "n_mu_v.png"]
    assert (previous / "n.toml").read_text() == "x = 1\n"
    assert (previous / "n_engagements.csv").read_bytes() == (previous / "m_engagements.csv").read_bytes()
