"""``--xlsx`` takes an ``.xlsx`` name on every command: ``programme ... --xlsx p.csv`` wrote
an Excel workbook under a .csv name (which opens as neither). Now exit status 2 before any
work, naming the option and the value, nothing written (as ``identify --out`` refuses a
material file not ending in .toml)."""

from __future__ import annotations

import pytest
import typer

from judderlab.cli import app, main

LAW = "linear(mu0=0.43, gradient=-0.0015)"

#: one call per command with --xlsx, the least it needs before its --xlsx check
CALLS = {
    "bench": ["bench", "--law", LAW],
    "launch": ["launch", "--law", LAW],
    "launch-mc": ["launch-mc", "--law", LAW, "-n", "2"],
    "programme": ["programme", "F8", "-n", "60"],
    "rate": ["rate", "rec.csv"],
}


def _commands_with_xlsx() -> list[str]:
    group = typer.main.get_command(app)
    ctx = type(group).context_class(group)  # typer's own click, not necessarily the installed one
    commands = {name: group.get_command(ctx, name) for name in group.list_commands(ctx)}
    assert len(commands) > 10  # the whole application, not an empty group
    return sorted(name for name, cmd in commands.items()
                  if any("--xlsx" in p.opts for p in cmd.params))


def test_every_command_with_xlsx_is_checked_here():
    assert _commands_with_xlsx() == sorted(CALLS)


@pytest.mark.parametrize("name", sorted(CALLS))
@pytest.mark.parametrize("target", ["p.csv", "p", "p.xls", "p.xlsx.csv", "sub/p.csv"])
def test_an_xlsx_name_not_ending_in_xlsx_is_refused(name, target, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "rec.csv").write_text("time,motor_speed,disc_speed,torque\n")
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["-q", *CALLS[name], "--xlsx", target]) == 2
    err = capsys.readouterr().err
    assert f"error: --xlsx: expected an .xlsx file name, got {target!r}" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


def test_the_suffix_is_compared_without_case(tmp_path):
    from judderlab.cli._options import write_xlsx_summary

    pytest.importorskip("openpyxl")
    assert write_xlsx_summary(tmp_path / "P.XLSX", None, overwrite=False, check=True) is None
    path = write_xlsx_summary(tmp_path / "P.XLSX", [{"a": 1.0}], overwrite=False)
    assert path.read_bytes()[:2] == b"PK"  # a zip: the workbook
