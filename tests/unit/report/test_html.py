"""HTML helpers: escaping, tables, data URIs, the page shell (no scripts, nothing remote)."""

import base64
import re

from judderlab.report.html import esc, fmt, image, page, table
from judderlab.report.model import Section


def test_esc_escapes_markup_and_quotes():
    assert esc('<script>alert("x")</script> & \'') == "&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt; &amp; &#x27;"
    assert esc(None) == ""


def test_fmt_marks_missing_values_not_measured():
    assert fmt(None) == "n/m"
    assert fmt(float("nan")) == "n/m"
    assert fmt(0.12345, 3) == "0.123"
    assert fmt(0.5, 2, signed=True) == "+0.50"


def test_table_escapes_every_cell_and_sets_row_classes():
    html = table(["a<b", "n"], [["<i>x</i>", 1.5]], row_classes=["bad"], numeric=(1,))
    assert "<i>" not in html
    assert "&lt;i&gt;x&lt;/i&gt;" in html and "a&lt;b" in html
    assert '<tr class="bad">' in html and '<td class="num">1.5</td>' in html


def test_image_is_an_inline_data_uri():
    png = b"\x89PNG\r\n\x1a\nabc"
    html = image(png, 'a "plot"')
    src = re.search(r'src="data:image/png;base64,([^"]+)"', html).group(1)
    assert base64.b64decode(src) == png
    assert 'alt="a &quot;plot&quot;"' in html


def test_page_has_no_script_and_no_remote_reference():
    sections = [Section.present("summary", "S <1>", "<p>body</p>"),
                Section.absent("vehicle", "V", "not computed: no vehicle file given <x>")]
    html = page("T & t", "sub", sections)
    assert "<script" not in html.lower()
    assert not re.search(r'(src|href)="(https?:)?//', html)
    assert '<section id="vehicle" class="absent" data-status="absent">' in html
    assert "not computed: no vehicle file given &lt;x&gt;" in html
    assert "S &lt;1&gt;" in html and "T &amp; t" in html
    assert "(not computed)" in html  # the table of contents marks absent sections


def test_a_whole_report_is_well_formed_html():
    """Every non-void element closed in order (html.parser), ids unique, one section per key."""
    from html.parser import HTMLParser

    from judderlab.report.model import SECTION_KEYS, ReportData
    from judderlab.report.sections import all_sections

    void = {"meta", "link", "img", "br", "hr", "input"}

    class Check(HTMLParser):
        def __init__(self):
            super().__init__()
            self.stack, self.ids, self.errors = [], [], []

        def handle_starttag(self, tag, attrs):
            d = dict(attrs)
            if "id" in d:
                self.ids.append(d["id"])
            if tag not in void:
                self.stack.append(tag)

        def handle_endtag(self, tag):
            if not self.stack or self.stack.pop() != tag:
                self.errors.append(tag)

    html = page("t", "s", all_sections(ReportData(bench_cases=[{
        "material": "M", "condition": "60C", "speed_rpm": 500.0, "R_Nms": 0.2, "R_lin_Nms": 0.2,
        "verdict": "judder-prone", "margin_Nms": -0.1, "law": "linear(mu0=0.43, gradient=-0.008)"}])))
    p = Check()
    p.feed(html)
    assert p.errors == [] and p.stack == []
    assert [i for i in p.ids if i in SECTION_KEYS] == list(SECTION_KEYS)
    assert len(p.ids) == len(set(p.ids))
