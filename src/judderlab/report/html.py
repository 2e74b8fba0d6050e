"""HTML assembly: escaping, tables, images as data URIs, the stylesheet, the page.

Every text that reaches the page goes through :func:`esc` (``html.escape`` with quotes);
the page has no ``<script>``, no external stylesheet, font or image: it opens offline.
"""

from __future__ import annotations

import base64
import html

__all__ = ["CSS", "VERDICT_CLASS", "esc", "fmt", "image", "page", "table"]

# verdict text -> CSS class (colour) of a summary row
VERDICT_CLASS = {
    "low judder sensitivity": "ok",
    "judder-prone": "bad",
    "not measurable": "na",
    "acceptable": "ok",
    "borderline": "warn",
    "not acceptable": "bad",
    # the verdicts per material and condition (judderlab.report.verdict)
    "passes": "ok",
    "marginal": "warn",
    "not predictable": "na",
}

CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,Helvetica,Arial,sans-serif;margin:0;
 color:#1d2330;background:#fff;line-height:1.45}
header{background:#1f3b5a;color:#fff;padding:18px 32px}
header h1{margin:0;font-size:1.6em}header p{margin:4px 0 0;opacity:.85}
main{padding:8px 32px 40px;max-width:1400px;box-sizing:border-box}
nav ul{columns:2;list-style:none;padding:0}nav li{margin:2px 0}
section{border-top:1px solid #d5dbe5;margin-top:22px;padding-top:6px}
section.absent h2{color:#6b7280}
h2{font-size:1.25em;margin:10px 0 6px}h3{font-size:1.05em;margin:14px 0 4px}
p.note{background:#f3f5f9;border-left:4px solid #9aa5b8;padding:6px 10px;margin:6px 0}
section.absent p.note{border-left-color:#c08a2b;background:#fbf6ec}
table{border-collapse:collapse;margin:8px 0;font-size:.92em}
th,td{border:1px solid #d5dbe5;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#eef1f6}td.num{text-align:right;font-variant-numeric:tabular-nums}
tr.ok td.verdict{background:#d9f2dd}tr.bad td.verdict{background:#f8d3d0}
tr.warn td.verdict{background:#fbeccb}tr.na td.verdict{background:#e5e7eb}
tr.ok td.margin{color:#1c6b2c}tr.bad td.margin{color:#a3261b}
td.verdict,td.key{white-space:nowrap}td.why{min-width:16em}
img{max-width:100%;height:auto;border:1px solid #e2e6ee;margin:6px 0}
img.figure{width:100%;display:block}
th.term{text-decoration:underline dotted #6b7280;cursor:help}
dl.glossary dt{font-weight:600;margin-top:8px}dl.glossary dd{margin:2px 0 0 1.5em}
p.info{background:#eef6fb;border-left:4px solid #5b8db8;padding:6px 10px;margin:6px 0}
.synthetic{background:#f1ecfb;border-left:4px solid #7c5cc4;padding:6px 10px;margin:6px 0}
code{font-family:ui-monospace,Menlo,Consolas,monospace;font-size:.9em;word-break:break-all}
.legend span{display:inline-block;padding:1px 8px;margin-right:6px;border-radius:3px}
.small{font-size:.85em;color:#4b5563}
"""


def esc(value) -> str:
    """``html.escape(str(value), quote=True)``."""
    return html.escape("" if value is None else str(value), quote=True)


def fmt(value, digits: int = 4, *, signed: bool = False) -> str:
    """A number as text for people: ``digits`` decimals, at most 4 significant digits, never
    ``-0.000`` (:func:`judderlab.numfmt.fixed`); ``n/m`` for None or non-finite values."""
    from judderlab.numfmt import fixed

    return fixed(value, digits, signed=signed)


def table(header, rows, *, row_classes=None, numeric=(), classes=None) -> str:
    """An HTML table; ``rows`` of plain values (escaped here).

    numeric : column indices right-aligned; classes : per column a CSS class name (or
    None) for the cells; row_classes : per row a CSS class name (or None). A column head
    that names a glossary term (:mod:`judderlab.report.glossary`) carries its definition
    as a tooltip (``title``) and a dotted underline.
    """
    from judderlab.report.glossary import definition_for_head

    def head(h):
        tip = definition_for_head(str(h))
        return f'<th title="{esc(tip)}" class="term">{esc(h)}</th>' if tip else f"<th>{esc(h)}</th>"

    out = ["<table><thead><tr>", *(head(h) for h in header), "</tr></thead><tbody>"]
    for r, row in enumerate(rows):
        rc = row_classes[r] if row_classes else None
        out.append(f'<tr class="{esc(rc)}">' if rc else "<tr>")
        for c, cell in enumerate(row):
            names = [n for n in (("num" if c in numeric else None), (classes[c] if classes else None)) if n]
            attr = f' class="{" ".join(names)}"' if names else ""
            out.append(f"<td{attr}>{esc(cell)}</td>")
        out.append("</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def image(png: bytes, alt: str, *, full_width: bool | None = None) -> str:
    """An ``<img>`` with the PNG inline as a base64 data URI.

    ``full_width``: shown at the content width (class ``figure``); None: the report's own
    figures (:class:`judderlab.report.plots.FigurePNG`, drawn at 1.5x their display size
    so their text stays sharp) at the content width, a PNG saved by another command at
    its own pixel size (never stretched beyond it, so it stays sharp too). A figure
    with colour bars (:class:`judderlab.report.plots.FigurePNG`) carries their count
    and labels as ``data-colorbars`` / ``data-colorbar-labels``. A
    :class:`judderlab.report.plots.PendingPNG` (a figure of a report whose figures are
    drawn beside its work) gives its batch's marker (:meth:`~judderlab.report.plots.FigureBatch.resolve`).
    """
    if not isinstance(png, bytes) and hasattr(png, "marker"):  # a PendingPNG: its batch's marker, replaced later
        return png.marker(alt, full_width)
    data = base64.b64encode(png).decode("ascii")
    if full_width is None:
        full_width = hasattr(png, "colorbars")
    cls = ' class="figure"' if full_width else ""
    bars = getattr(png, "colorbars", None)
    if bars:  # a figure the report drew: its colour bars' labels, for the reader's tools and the tests
        cls += f' data-colorbars="{len(bars)}" data-colorbar-labels="{esc(" | ".join(bars))}"'
    return f'<img{cls} alt="{esc(alt)}" src="data:image/png;base64,{data}">'


def page(title: str, subtitle: str, sections) -> str:
    """The whole document: header, table of contents, the sections in order."""
    toc = "".join(
        f'<li><a href="#{esc(s.key)}">{esc(s.title)}</a>{"" if s.status == "present" else " (not computed)"}</li>'
        for s in sections)
    body = []
    for s in sections:
        note = f'<p class="note">{esc(s.note)}</p>' if s.note else ""
        body.append(f'<section id="{esc(s.key)}" class="{esc(s.status)}" data-status="{esc(s.status)}">'
                    f"<h2>{esc(s.title)}</h2>{note}{s.body}</section>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            '<link rel="icon" href="data:,">'  # no favicon request
            f"<title>{esc(title)}</title><style>{CSS}</style></head><body>"
            f"<header><h1>{esc(title)}</h1><p>{esc(subtitle)}</p></header><main>"
            f"<nav><h2>Contents</h2><ul>{toc}</ul></nav>{''.join(body)}</main></body></html>\n")
