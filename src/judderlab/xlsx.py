"""Excel summaries: a results table as an ``.xlsx`` sheet (``--xlsx FILE``).

:func:`write_xlsx` writes one header row - the column names with their unit in brackets
(``R [N*m*s/rad]``, from ``df.attrs["units"]`` or the name's suffix,
:func:`judderlab.frame.unit_of`) - and one row per case below it; the verdict cells are
filled in the colours of the HTML report (green low sensitivity / acceptable, amber
marginal / borderline, red judder-prone / not acceptable, grey not measurable; a bench
case's ``marginal`` column makes its low-sensitivity cell amber, as in the report's
summary: :func:`judderlab.report.sections.verdict_class`), or in the colour class given per row
(``verdict_classes``: the programme's stage table, whose verdict is a count). The header
row is frozen, the columns as wide as their header or values; a missing value (None, NaN,
pandas' NA / NaT) is an empty cell, text is shown safely (:func:`_text`). The file is written atomically
(:func:`judderlab.atomic.write_atomic`) and an existing one is replaced only with
``overwrite``. Needs openpyxl: ``pip install 'judderlab[excel]'``.
"""

from __future__ import annotations

import math
from pathlib import Path

from judderlab.errors import OutputError

__all__ = ["FILL", "header_cells", "write_xlsx"]

# CSS class of a verdict (judderlab.report.html.VERDICT_CLASS) -> fill colour (the report's CSS)
FILL = {"ok": "D9F2DD", "bad": "F8D3D0", "warn": "FBECCB", "na": "E5E7EB"}


def _openpyxl():
    try:
        import openpyxl
    except ImportError:
        raise OutputError("writing .xlsx needs openpyxl: pip install 'judderlab[excel]'", field="--xlsx") from None
    return openpyxl


def _table(data):
    """(columns, rows, units) of a DataFrame or a sequence of records (dicts)."""
    from judderlab.frame import units_of

    if hasattr(data, "columns") and hasattr(data, "itertuples"):  # a pandas DataFrame
        columns = [str(c) for c in data.columns]
        rows = [list(r) for r in data.itertuples(index=False, name=None)]
        # attrs["units"] None or partial (a frame built by hand): the names' units for the rest
        given = getattr(data, "attrs", {}).get("units") or {}
        units = {**units_of(columns), **{str(k): v for k, v in dict(given).items() if v is not None}}
        return columns, rows, units
    records = list(data)
    columns = list(dict.fromkeys(k for rec in records for k in rec))
    rows = [[rec.get(c) for c in columns] for rec in records]
    return columns, rows, units_of(columns)


def header_cells(columns, units) -> list[str]:
    """The header row: ``name [unit]``, or the name alone for a column without a unit."""
    return [f"{c} [{units[c]}]" if units.get(c) else c for c in columns]


MAX_TEXT = 32767  # characters Excel holds in one cell; a longer text makes it "repair" the file


def _cell(value):
    import sys

    pandas = sys.modules.get("pandas")  # not imported: the value cannot be pandas' NA or NaT
    if value is None or (pandas is not None and (value is pandas.NA or value is pandas.NaT)):
        return None  # a missing value is an empty cell, not the text "<NA>" or "NaT"
    if hasattr(value, "item") and getattr(value, "ndim", 1) == 0:  # numpy scalar
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None  # an empty cell: Excel has no NaN
    if isinstance(value, (bool, int, float)):
        return value
    return _text(value if isinstance(value, str) else str(value))


def _text(text: str) -> str:
    """Text as a cell holds it: control characters (which the file format cannot hold) and
    bidi overrides shown as escapes (:func:`judderlab.safetext.terminal_safe`), cut to
    :data:`MAX_TEXT` characters with an ellipsis."""
    from judderlab.safetext import terminal_safe

    text = terminal_safe(text)
    return text if len(text) <= MAX_TEXT else text[:MAX_TEXT - 1] + "\u2026"


def _widths(header, rows, sample: int = 200) -> list[int]:
    """Column widths [characters]: the header's or the widest of the first ``sample`` values
    as Excel shows them (a float in its 11-character general format), 8 to 40."""
    widths = [len(h) for h in header]
    for row in rows[:sample]:
        for k, v in enumerate(row):
            v = _cell(v)
            n = 0 if v is None else min(11, len(repr(v))) if isinstance(v, float) else len(str(v))
            widths[k] = max(widths[k], n)
    return [min(40, max(8, w + 2)) for w in widths]


def write_xlsx(path, data, *, verdict_column: str | None = "verdict", verdict_classes=None,
               sheet: str = "summary", overwrite: bool = False, field: str | None = "--xlsx") -> Path:
    """Write ``data`` (a DataFrame or records) as an Excel sheet: header row with units, one row per record.

    Parameters
    ----------
    path : str or path
        The ``.xlsx`` file.
    data : pandas.DataFrame or sequence of dict
        The table (e.g. ``result.to_frame()`` or ``result.to_records()``).
    verdict_column : str, optional
        The column whose cells are coloured by their verdict (report colours); None or a
        column not in the table: no colours.
    verdict_classes : sequence of str, optional
        The colour class of each row's verdict cell (a :data:`FILL` key, e.g. from
        :func:`judderlab.report.sections.stage_class` for a table whose verdict column
        holds counts, not verdict words); default: the class of the cell's text in
        :data:`~judderlab.report.html.VERDICT_CLASS`.
    sheet : str
        The sheet's name.
    overwrite : bool
        Replace an existing file (refused otherwise: :class:`~judderlab.errors.OutputError`).
    field : str, optional
        The option named in errors.

    Returns
    -------
    Path
        The file written.
    """
    from judderlab.atomic import check_output_target, write_atomic
    from judderlab.report.html import VERDICT_CLASS
    from judderlab.report.sections import verdict_class

    path = Path(path)
    check_output_target(path, overwrite=overwrite, field=field)  # before importing openpyxl
    openpyxl = _openpyxl()
    from openpyxl.styles import Font, PatternFill

    columns, rows, units = _table(data)
    if verdict_classes is not None:
        verdict_classes = list(verdict_classes)
        unknown = sorted({str(c) for c in verdict_classes} - set(FILL))
        if len(verdict_classes) != len(rows) or unknown:
            raise ValueError(f"verdict_classes: expected one of {', '.join(FILL)} per row ({len(rows)} rows), got "
                             f"{len(verdict_classes)} values" + (f" with {', '.join(unknown)}" if unknown else ""))
    book = openpyxl.Workbook()
    ws = book.active
    ws.title = sheet[:31]
    ws.append(header_cells(columns, units))
    for cell in ws[1]:
        cell.font = Font(bold=True)
    col = columns.index(verdict_column) + 1 if verdict_column in columns else None
    flag = columns.index("marginal") if "marginal" in columns else None  # the bench's 0.05 <= R < 0.10
    for r, row in enumerate(rows, start=2):
        ws.append([_cell(v) for v in row])
        for cell in ws[r]:  # text from input files stays text: "=1+2" is a name, not a formula
            if cell.data_type == "f":
                cell.data_type = "s"
        if col is not None:
            if verdict_classes is not None:
                css = verdict_classes[r - 2]
            else:  # the report's rule; a text that is no verdict word stays unfilled
                text = str(row[col - 1] or "")
                marginal = text.endswith(" (marginal)") or (flag is not None and _cell(row[flag]) is True)
                text = text.removesuffix(" (marginal)")
                css = verdict_class({"verdict": text, "marginal": marginal}) if text in VERDICT_CLASS else None
            if css in FILL:
                ws.cell(row=r, column=col).fill = PatternFill("solid", start_color=FILL[css], end_color=FILL[css])
    ws.freeze_panes = "A2"  # the header row stays in view
    for k, width in enumerate(_widths(header_cells(columns, units), rows), start=1):
        ws.column_dimensions[openpyxl.utils.get_column_letter(k)].width = width
    return write_atomic(path, lambda tmp: book.save(tmp), overwrite=overwrite, field=field)
