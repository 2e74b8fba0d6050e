"""``judderlab.xlsx.write_xlsx`` and ``--xlsx`` on bench, rate, launch, launch-mc and programme:
the file opens in openpyxl with one row per case below one header row carrying the units,
the verdict cells filled in the report's colours (report/html.py CSS: ok #d9f2dd, bad
#f8d3d0, warn #fbeccb, na #e5e7eb); an existing file without --overwrite is refused (exit
status 2) and left as it was."""

from __future__ import annotations

import json

import openpyxl
import pytest

from judderlab.cli import main
from judderlab.errors import OutputError
from judderlab.friction.materials import shipped_material_paths
from judderlab.xlsx import write_xlsx

F8 = next(p for p in shipped_material_paths() if p.stem == "gregori2010_F8")
# the report's CSS (report/html.py: tr.ok/bad/warn/na td.verdict), written out independently
COLOURS = {"low judder sensitivity": "D9F2DD", "acceptable": "D9F2DD", "judder-prone": "F8D3D0",
           "not acceptable": "F8D3D0", "borderline": "FBECCB", "marginal": "FBECCB", "not measurable": "E5E7EB"}


def _sheet(path):
    ws = openpyxl.load_workbook(path).active
    header = [c.value for c in ws[1]]
    rows = [[c.value for c in r] for r in ws.iter_rows(min_row=2)]
    return ws, header, rows


def _check_verdict_fills(ws, header):
    col = header.index("verdict") + 1
    flag = header.index("marginal") + 1 if "marginal" in header else None
    seen = 0
    for r in range(2, ws.max_row + 1):
        cell = ws.cell(row=r, column=col)
        # a marginal low-sensitivity bench case is amber, as in the report's summary rows
        marginal = flag is not None and ws.cell(row=r, column=flag).value is True
        want = COLOURS["marginal"] if marginal and cell.value == "low judder sensitivity" else COLOURS[cell.value]
        assert cell.fill.start_color.rgb[-6:] == want, cell.value
        seen += 1
    return seen


def test_write_xlsx_records(tmp_path):
    path = tmp_path / "t.xlsx"
    recs = [{"material": "F8", "R_Nms": 0.12, "verdict": "judder-prone"},
            {"material": "F6", "R_Nms": float("nan"), "verdict": "not measurable"},
            {"material": "F9", "R_Nms": -0.02, "verdict": "low judder sensitivity"}]
    write_xlsx(path, recs)
    ws, header, rows = _sheet(path)
    assert header == ["material", "R_Nms [N*m*s/rad]", "verdict"]
    assert rows == [["F8", 0.12, "judder-prone"], ["F6", None, "not measurable"], ["F9", -0.02,
                                                                                  "low judder sensitivity"]]
    assert _check_verdict_fills(ws, header) == 3
    before = path.read_bytes()
    with pytest.raises(OutputError, match="exists"):
        write_xlsx(path, recs[:1])
    assert path.read_bytes() == before
    write_xlsx(path, recs[:1], overwrite=True)
    assert _sheet(path)[0].max_row == 2
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left


def test_missing_openpyxl_names_the_extra(tmp_path, monkeypatch):
    import builtins

    real = builtins.__import__

    def no_openpyxl(name, *args, **kw):
        if name.startswith("openpyxl"):
            raise ImportError(name)
        return real(name, *args, **kw)

    monkeypatch.setattr(builtins, "__import__", no_openpyxl)
    with pytest.raises(OutputError, match=r"judderlab\[excel\]"):
        write_xlsx(tmp_path / "t.xlsx", [{"a": 1}])
    assert not (tmp_path / "t.xlsx").exists()


def test_bench_xlsx_one_row_per_case_and_refuses_overwrite(tmp_path, capsys):
    path = tmp_path / "bench.xlsx"
    assert main(["bench", str(F8), "--xlsx", str(path), "--json"]) == 0
    records = json.loads(capsys.readouterr().out)
    ws, header, rows = _sheet(path)
    assert len(rows) == len(records)
    assert header[:4] == ["material", "condition", "speed_rpm [rpm]", "R_Nms [N*m*s/rad]"]
    assert [r[header.index("verdict")] for r in rows] == [r["verdict"] for r in records]
    # openpyxl writes a float with 16 significant digits (Excel keeps 15): equal to 1e-15 relative
    assert [r[3] for r in rows] == pytest.approx([r["R_Nms"] for r in records], rel=1e-15)
    assert _check_verdict_fills(ws, header) == len(records)
    before = path.read_bytes()
    assert main(["bench", str(F8), "--xlsx", str(path)]) == 2
    assert "exists" in capsys.readouterr().err
    assert path.read_bytes() == before
    assert main(["bench", str(F8), "--condition", "60C", "--xlsx", str(path), "--overwrite"]) == 0
    assert len(_sheet(path)[2]) == 1


def test_rate_launch_mc_programme_xlsx(tmp_path, capsys):
    # TDMS: the same campaign as CSV takes 10 s to write and rate instead of 2.4 s; the
    # CSV path is rated in tests/integration/test_launches_vehicle_synth.py
    rec = tmp_path / "camp.tdms"
    assert main(["vehicle-synth", "--launches", "4", "--out", str(rec), "--model", "signal"]) == 0
    capsys.readouterr()
    assert main(["rate", str(rec), "--xlsx", str(tmp_path / "rate.xlsx"), "--json"]) == 0
    launches = json.loads(capsys.readouterr().out)
    ws, header, rows = _sheet(tmp_path / "rate.xlsx")
    assert len(rows) == len(launches) and "accel_p2p_ms2 [m/s^2]" in header
    assert _check_verdict_fills(ws, header) == len(launches)

    law = "linear(mu0=0.43, slope=-0.0015)"
    assert main(["launch", "--preset", "c180", "--law", law, "--law", "linear(mu0=0.43, slope=0.013)",
                 "--xlsx", str(tmp_path / "launch.xlsx"), "--json"]) == 0
    launched = json.loads(capsys.readouterr().out)
    ws, header, rows = _sheet(tmp_path / "launch.xlsx")
    assert len(rows) == 2 and "lockup_time_s [s]" in header
    assert [r[header.index("verdict")] for r in rows] == [x["verdict"] for x in launched]
    _check_verdict_fills(ws, header)

    assert main(["launch-mc", "--law", law, "-n", "6", "--xlsx", str(tmp_path / "mc.xlsx"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    ws, header, rows = _sheet(tmp_path / "mc.xlsx")
    assert len(rows) == summary["metadata"]["launches"] == 6 and "amplitude_ms2 [m/s^2]" in header
    _check_verdict_fills(ws, header)

    assert main(["programme", str(F8), "-n", "60", "--xlsx", str(tmp_path / "p.xlsx"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    ws, header, rows = _sheet(tmp_path / "p.xlsx")
    assert len(rows) == len(summary["stages"]) and "R_median_Nms [N*m*s/rad]" in header
    # the stage table has no verdict words: its judder_prone cells take the report's stage
    # colours (sections.programme: red with judder-prone engagements, amber on a substituted
    # law, green otherwise), written out here from the stage records
    col = header.index("judder_prone") + 1
    assert {bool(st["judder_prone"]) for st in summary["stages"]} == {True, False}  # F8 at 60 engagements: both
    for r, st in enumerate(summary["stages"], start=2):
        want = "F8D3D0" if st["judder_prone"] else "FBECCB" if st["clamped"] else "D9F2DD"
        assert ws.cell(row=r, column=col).fill.start_color.rgb[-6:] == want, st["stage"]
        assert ws.cell(row=r, column=col).value == st["judder_prone"]  # the count stays a number
        assert isinstance(rows[r - 2][header.index("R_median_Nms [N*m*s/rad]")], float)
    assert ws.freeze_panes == "A2"
    before = (tmp_path / "p.xlsx").read_bytes()
    assert main(["programme", str(F8), "-n", "60", "--xlsx", str(tmp_path / "p.xlsx")]) == 2
    assert (tmp_path / "p.xlsx").read_bytes() == before


def test_text_that_looks_like_a_formula_stays_text(tmp_path):
    # a material or file name from an input file must not become an Excel formula
    import openpyxl

    from judderlab.xlsx import write_xlsx

    path = write_xlsx(tmp_path / "t.xlsx", [{"material": "=1+2", "R_Nms": 0.1, "verdict": "ok"},
                                            {"material": "=HYPERLINK(\"http://x\")", "R_Nms": 0.2, "verdict": "ok"}])
    ws = openpyxl.load_workbook(path).active
    cells = [ws.cell(row=r, column=1) for r in (2, 3)]
    assert [c.value for c in cells] == ["=1+2", "=HYPERLINK(\"http://x\")"]
    assert [c.data_type for c in cells] == ["s", "s"]


def test_a_marginal_bench_case_is_amber_as_in_the_report(tmp_path):
    recs = [{"R_Nms": 0.07, "verdict": "low judder sensitivity", "marginal": True},
            {"R_Nms": 0.01, "verdict": "low judder sensitivity", "marginal": False},
            {"R_Nms": 0.12, "verdict": "judder-prone", "marginal": False},
            {"R_Nms": 0.08, "verdict": "low judder sensitivity (marginal)"},
            {"R_Nms": None, "verdict": "no such verdict", "marginal": True}]
    import pandas as pd

    for data in (recs, pd.DataFrame.from_records(recs)):  # a bool column of a DataFrame is numpy bool
        ws = openpyxl.load_workbook(write_xlsx(tmp_path / "m.xlsx", data, overwrite=True)).active
        col = [c.value for c in ws[1]].index("verdict") + 1
        fills = [ws.cell(row=r, column=col).fill for r in range(2, 7)]
        assert [f.start_color.rgb[-6:] for f in fills[:4]] == ["FBECCB", "D9F2DD", "F8D3D0", "FBECCB"]
        assert fills[4].fill_type is None  # a text that is no verdict word: no colour


def test_verdict_classes_colour_a_count_column_and_numbers_stay_numbers(tmp_path):
    recs = [{"stage": "a", "judder_prone": 3, "R_median_Nms": 0.12},
            {"stage": "b", "judder_prone": 0, "R_median_Nms": 0.02},
            {"stage": "c", "judder_prone": 0, "R_median_Nms": 0.04}]
    path = write_xlsx(tmp_path / "s.xlsx", recs, verdict_column="judder_prone", verdict_classes=["bad", "ok", "warn"])
    ws, header, rows = _sheet(path)
    assert [ws.cell(row=r, column=2).fill.start_color.rgb[-6:] for r in (2, 3, 4)] == ["F8D3D0", "D9F2DD", "FBECCB"]
    assert [ws.cell(row=r, column=1).fill.fill_type for r in (2, 3, 4)] == [None] * 3  # only the verdict cells
    assert rows == [["a", 3, 0.12], ["b", 0, 0.02], ["c", 0, 0.04]]
    assert [ws.cell(row=2, column=k).data_type for k in (2, 3)] == ["n", "n"]
    assert ws.freeze_panes == "A2"
    with pytest.raises(ValueError, match="one of ok, bad, warn, na per row .3 rows., got 2 values"):
        write_xlsx(tmp_path / "t.xlsx", recs, verdict_column="judder_prone", verdict_classes=["bad", "ok"])
    with pytest.raises(ValueError, match="with red"):
        write_xlsx(tmp_path / "t.xlsx", recs, verdict_column="judder_prone", verdict_classes=["bad", "ok", "red"])
    assert not (tmp_path / "t.xlsx").exists()


def test_column_widths_fit_header_or_values(tmp_path):
    recs = [{"m": "a material with a long name", "R_Nms": 0.123456789012345, "x": 1},
            {"m": "F8", "R_Nms": 0.1, "x": 2}]
    ws = openpyxl.load_workbook(write_xlsx(tmp_path / "w.xlsx", recs, verdict_column=None)).active
    widths = [ws.column_dimensions[k].width for k in "ABC"]
    # value's 27 characters + 2; header "R_Nms [N*m*s/rad]" 17 + 2; a short column the minimum 8
    assert widths == [29, 19, 8]
    ws = openpyxl.load_workbook(write_xlsx(tmp_path / "v.xlsx", [{"m": "x" * 100}], verdict_column=None)).active
    assert ws.column_dimensions["A"].width == 40  # capped


def test_missing_control_and_over_long_text_cells(tmp_path):
    # pandas' NA and NaT are missing values: empty cells, as None and NaN are (they were
    # written as the texts "<NA>" and "NaT"); a control character, which the file format
    # cannot hold (openpyxl raised IllegalCharacterError), is shown as an escape, as in the
    # terminal; a text over Excel's 32,767 characters per cell is cut with an ellipsis
    import pandas as pd

    MAX_TEXT = 32767  # Excel's limit of characters per cell ("Excel specifications and limits")
    frame = pd.DataFrame({"name": pd.array(["a\x1b[2Jb", pd.NA], dtype="string"),
                          "n": pd.array([1, pd.NA], dtype="Int64"),
                          "when": [pd.Timestamp("2026-01-02"), pd.NaT],
                          "note": ["x" * (MAX_TEXT + 10), "ok"], "verdict": ["acceptable", "judder-prone"]})
    ws, header, rows = _sheet(write_xlsx(tmp_path / "n.xlsx", frame))
    assert rows[1][:3] == [None, None, None]
    assert rows[0][:3] == ["a\\x1b[2Jb", 1, "2026-01-02 00:00:00"]
    assert len(rows[0][3]) == MAX_TEXT and rows[0][3].endswith("x\u2026") and rows[1][3] == "ok"
    assert ws.column_dimensions["D"].width == 40  # the width is capped, whatever the text


def test_a_frame_without_units_or_with_some_takes_the_names_units(tmp_path):
    # attrs["units"] None (a frame built by hand) raised TypeError; a unit of None there
    # left the column without the unit its name states
    import pandas as pd

    frame = pd.DataFrame({"R_Nms": [0.1], "speed_rpm": [500.0], "label": ["a"]})
    frame.attrs["units"] = None
    assert _sheet(write_xlsx(tmp_path / "a.xlsx", frame))[1] == ["R_Nms [N*m*s/rad]", "speed_rpm [rpm]", "label"]
    frame.attrs["units"] = {"R_Nms": None, "label": "-"}
    assert _sheet(write_xlsx(tmp_path / "b.xlsx", frame))[1] == ["R_Nms [N*m*s/rad]", "speed_rpm [rpm]", "label [-]"]
