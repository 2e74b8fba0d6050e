"""--quiet: progress bars and informational messages off, errors still shown, state reset."""

import pytest

from judderlab.cli import main
from judderlab.progress import info, is_quiet, progress_callback, set_quiet


@pytest.fixture
def quiet():
    set_quiet(True)
    yield
    set_quiet(False)


def test_quiet_wins_over_a_forced_bar(quiet, capsys):
    with progress_callback("x", enabled=True) as cb:
        assert cb is None
    info("hello")
    assert capsys.readouterr().err == ""


def test_info_prints_on_stderr_when_not_quiet(capsys):
    assert not is_quiet()
    info("hello")
    captured = capsys.readouterr()
    assert captured.err == "hello\n" and captured.out == ""


def test_errors_still_show_under_quiet(tmp_path, capsys):
    assert main(["--quiet", "report", str(tmp_path), "--out", str(tmp_path / "out")]) == 2
    assert "error: " in capsys.readouterr().err
    assert not is_quiet()
