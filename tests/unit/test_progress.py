from judderlab.progress import progress_callback


def test_no_bar_off_a_terminal():
    with progress_callback("x", enabled=False) as cb:
        assert cb is None


def test_bar_callback_accepts_updates(capsys):
    with progress_callback("x", enabled=True) as cb:
        cb(1, 4)
        cb(4, 4)
    assert capsys.readouterr().out == ""  # the bar is drawn on standard error only
