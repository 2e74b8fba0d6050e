"""judderlab._codegen: where generated modules go, and that a cache cannot be planted or lost."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from judderlab import _codegen
from judderlab.errors import OutputError


def test_a_cache_folder_the_user_named_and_cannot_be_written_is_an_error(tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    monkeypatch.setenv("JUDDERLAB_CACHE_DIR", str(blocker / "cache"))  # under a file: cannot exist
    with pytest.raises(OutputError, match="JUDDERLAB_CACHE_DIR: .* cannot write generated kernels there"):
        _codegen.cache_dir()


def _no_home_cache(tmp_path, monkeypatch):
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")
    monkeypatch.delenv("JUDDERLAB_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))  # ~/.cache/judderlab cannot be made
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(_codegen.tempfile, "gettempdir", lambda: str(tmp))
    monkeypatch.setattr(_codegen.tempfile, "tempdir", str(tmp))
    return tmp / f"judderlab-{os.getuid()}"


def test_the_fallback_is_a_private_folder_of_the_user(tmp_path, monkeypatch):
    shared = _no_home_cache(tmp_path, monkeypatch)
    folder = _codegen.cache_dir()
    assert folder == shared / "generated"
    assert os.stat(shared).st_mode & 0o777 == 0o700


def test_a_fallback_folder_others_can_write_is_never_used(tmp_path, monkeypatch):
    # another user could have made it first and planted modules or numba caches in it
    shared = _no_home_cache(tmp_path, monkeypatch)
    shared.mkdir()
    os.chmod(shared, 0o777)
    folder = _codegen.cache_dir()
    assert shared not in folder.parents and folder.parent == shared.parent
    assert os.stat(folder).st_mode & 0o777 == 0o700  # a fresh mkdtemp folder of this process


def test_a_module_found_is_marked_used_and_one_pruned_meanwhile_is_written_again(tmp_path, monkeypatch):
    monkeypatch.setenv("JUDDERLAB_CACHE_DIR", str(tmp_path))
    source = f"VALUE = {time.time_ns()}\n"  # a text no earlier test generated (a fresh name)
    first = _codegen.load_generated("touch_test", source)
    path = first.__file__
    marker = _codegen._used_marker(Path(path))
    os.utime(path, (1.0, 1.0))  # as if written and last used in 1970
    if marker.exists():
        os.utime(marker, (1.0, 1.0))
    import sys

    del sys.modules[first.__name__]
    again = _codegen.load_generated("touch_test", source)
    # used now: pruning keeps it; the module itself is not touched (numba's cache of it is
    # keyed by its modification time: a touch would compile its kernels again)
    assert os.stat(path).st_mtime == 1.0 and _codegen._last_used(Path(path)) > 1e9
    del sys.modules[again.__name__]
    os.unlink(path)  # pruned by another process
    third = _codegen.load_generated("touch_test", source)
    assert third.VALUE == first.VALUE and os.path.isfile(path)


def test_pruning_goes_by_last_use_not_by_the_modules_own_time(tmp_path, monkeypatch):
    """A module written long ago but used recently (its marker) is kept; one unused for
    longer than MAX_AGE goes, with its marker."""
    import sys

    monkeypatch.setenv("JUDDERLAB_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(_codegen, "KEEP", 0)
    used, unused = (Path(_codegen.load_generated("prune_test", f"VALUE = {k}{time.time_ns()}\n").__file__)
                    for k in (1, 2))
    for path in (used, unused):
        os.utime(path, (1.0, 1.0))
        _codegen._used_marker(path).touch()
        os.utime(_codegen._used_marker(path), (1.0, 1.0))
    _codegen._used_marker(used).touch()  # used now
    _codegen._prune(used.parent, "prune_test")
    assert used.is_file() and _codegen._used_marker(used).is_file()
    assert not unused.exists() and not _codegen._used_marker(unused).exists()
    for name in [n for n in sys.modules if n.startswith("_jlgen_prune_test_")]:
        del sys.modules[name]
