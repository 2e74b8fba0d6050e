"""``judderlab.atomic.write_files_atomic``: several files written as one output, all or none.

Every failure - a target that may not be written, a writer that raises, a rename that fails
after others succeeded - leaves every target as it was (same bytes, or absent) and no
temporary file behind.
"""

from __future__ import annotations

import os

import pytest

from judderlab import atomic
from judderlab.atomic import write_files_atomic
from judderlab.errors import OutputError


def _text(content: str):
    def write(tmp):
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(content)

    return write


def _state(folder):
    """Every entry of ``folder``: name -> bytes (None for a directory or FIFO)."""
    return {p.name: (p.read_bytes() if p.is_file() and not p.is_symlink() else None) for p in folder.iterdir()}


def test_all_files_are_written(tmp_path):
    (tmp_path / "a.toml").write_text("old")
    paths = write_files_atomic([(tmp_path / "a.toml", _text("A")), (tmp_path / "sub" / "b.csv", _text("B"))])
    assert paths == [tmp_path / "a.toml", tmp_path / "sub" / "b.csv"]
    assert (tmp_path / "a.toml").read_text() == "A" and (tmp_path / "sub" / "b.csv").read_text() == "B"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.toml", "sub"]  # no temporary left


@pytest.mark.parametrize("kind", ["directory", "fifo", "exists"])
def test_a_target_that_may_not_be_written_stops_all_before_any_is(tmp_path, kind):
    if kind != "exists":  # without overwrite, the last target is the one that exists
        (tmp_path / "a.toml").write_text("old a")
    bad = tmp_path / "c.png"
    if kind == "directory":
        bad.mkdir()
    elif kind == "fifo":
        os.mkfifo(bad)
    else:
        bad.write_text("old c")
    before = _state(tmp_path)
    called = []

    def never(tmp):
        called.append(tmp)

    files = [(tmp_path / "a.toml", never), (tmp_path / "b.csv", never), (bad, never)]
    with pytest.raises(OutputError) as info:
        write_files_atomic(files, overwrite=kind != "exists")
    assert info.value.file == str(bad) and info.value.field == "--out"
    assert called == [] and _state(tmp_path) == before


def test_a_writer_that_fails_leaves_every_target_as_it_was(tmp_path):
    (tmp_path / "a.toml").write_text("old a")
    before = _state(tmp_path)

    def broken(tmp):
        raise RuntimeError("plot failed")

    with pytest.raises(RuntimeError, match="plot failed"):
        write_files_atomic([(tmp_path / "a.toml", _text("A")), (tmp_path / "b.csv", _text("B")),
                            (tmp_path / "c.png", broken)])
    assert _state(tmp_path) == before


def test_a_rename_that_fails_puts_back_the_files_already_replaced(tmp_path, monkeypatch):
    (tmp_path / "a.toml").write_text("old a")
    (tmp_path / "c.png").write_text("old c")
    before = _state(tmp_path)
    real = os.replace
    calls = []

    def replace(src, dst):
        calls.append(dst)
        if len(calls) == 3 and str(dst).endswith("c.png"):  # a, b renamed; c fails
            raise OSError(28, "No space left on device", str(dst))
        return real(src, dst)

    monkeypatch.setattr(atomic.os, "replace", replace)
    with pytest.raises(OutputError, match="could not be written: no space left on device") as info:
        write_files_atomic([(tmp_path / "a.toml", _text("A")), (tmp_path / "b.csv", _text("B")),
                            (tmp_path / "c.png", _text("C"))])
    assert info.value.file == str(tmp_path / "c.png")
    monkeypatch.setattr(atomic.os, "replace", real)
    assert _state(tmp_path) == before  # a back to "old a", b removed, c untouched, no temporaries


def test_a_link_to_a_regular_file_is_written_through_and_put_back(tmp_path, monkeypatch):
    (tmp_path / "real.toml").write_text("old")
    (tmp_path / "link.toml").symlink_to("real.toml")

    def broken(tmp):
        raise RuntimeError("no")

    with pytest.raises(RuntimeError):
        write_files_atomic([(tmp_path / "link.toml", _text("new")), (tmp_path / "b.csv", broken)])
    assert (tmp_path / "real.toml").read_text() == "old" and (tmp_path / "link.toml").is_symlink()
    write_files_atomic([(tmp_path / "link.toml", _text("new"))])
    assert (tmp_path / "real.toml").read_text() == "new" and (tmp_path / "link.toml").is_symlink()


def test_a_target_given_twice_is_refused(tmp_path):
    (tmp_path / "real.toml").write_text("old")
    (tmp_path / "link.toml").symlink_to("real.toml")
    with pytest.raises(OutputError, match="is given twice"):
        write_files_atomic([(tmp_path / "real.toml", _text("1")), (tmp_path / "link.toml", _text("2"))])
    assert (tmp_path / "real.toml").read_text() == "old"


def test_a_backup_copy_that_fails_half_way_leaves_no_temporary(tmp_path, monkeypatch):
    # no hard links (another file system): the previous content is copied, and the copy fails on a full disk
    (tmp_path / "a.toml").write_text("old a" * 1000)
    before = _state(tmp_path)

    def link(src, dst):
        raise OSError(18, "Invalid cross-device link")

    def copy2(src, dst):
        with open(dst, "w") as fh:
            fh.write("old")  # part of it written
        raise OSError(28, "No space left on device", str(dst))

    monkeypatch.setattr(atomic.os, "link", link)
    monkeypatch.setattr(atomic.shutil, "copy2", copy2)
    with pytest.raises(OutputError, match="could not be written: no space left on device"):
        write_files_atomic([(tmp_path / "a.toml", _text("A")), (tmp_path / "b.csv", _text("B"))])
    assert _state(tmp_path) == before  # no .a.toml.*.tmp with the partial copy


def test_a_target_that_cannot_be_put_back_is_warned_naming_it(tmp_path, monkeypatch):
    from judderlab.errors import JudderlabWarning

    (tmp_path / "a.toml").write_text("old a")
    real_replace, real_unlink = os.replace, os.unlink
    failed = []

    def replace(src, dst):
        if str(dst).endswith("c.png"):  # a, b renamed; c fails
            failed.append(dst)
            raise OSError(28, "No space left on device", str(dst))
        if failed and str(dst).endswith("a.toml"):  # putting a's previous content back fails too
            raise OSError(5, "Input/output error", str(dst))
        return real_replace(src, dst)

    def unlink(path):
        if str(path).endswith("b.csv"):  # nor can the new b be removed
            raise OSError(13, "Permission denied", str(path))
        return real_unlink(path)

    monkeypatch.setattr(atomic.os, "replace", replace)
    monkeypatch.setattr(atomic.os, "unlink", unlink)
    with pytest.warns(JudderlabWarning) as warned, pytest.raises(OutputError, match="no space left on device"):
        write_files_atomic([(tmp_path / "a.toml", _text("A")), (tmp_path / "b.csv", _text("B")),
                            (tmp_path / "c.png", _text("C"))])
    monkeypatch.setattr(atomic.os, "unlink", real_unlink)
    messages = sorted(str(w.message) for w in warned if issubclass(w.category, JudderlabWarning))
    assert len(messages) == 2
    kept = [p for p in tmp_path.iterdir() if p.name.startswith(".a.toml.")]
    assert len(kept) == 1 and kept[0].read_text() == "old a"  # the previous content, where the warning says
    assert messages[0] == (f"{tmp_path / 'a.toml'}: could not be put back after the failed write (input/output error); "
                           f"its previous content is kept in {kept[0]}")
    assert messages[1].startswith(f"{tmp_path / 'b.csv'}: could not be put back after the failed write (permission")
    assert messages[1].endswith("it holds the new content, it did not exist before")
    assert (tmp_path / "a.toml").read_text() == "A" and (tmp_path / "b.csv").read_text() == "B"
